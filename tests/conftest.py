"""Shared test configuration: ``--runslow`` enables tests marked ``slow``; headless figures; the
``pair`` fixture (the reference pair), its ``healthy`` mesh stiffness and the ``cli`` fixture
(the command line in-process).

Measured data are found by ``tests/signal/test_real_data.py`` (``GEARVIB_DATA``, see there)."""

from __future__ import annotations

import pytest


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="run slow tests")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def pair():
    """The reference pair, :func:`gearvib.examples.reference_pair` (frozen: shared by all tests)."""
    import gearvib as gv

    return gv.examples.reference_pair()


@pytest.fixture(scope="session")
def healthy(pair):
    """The reference pair's healthy mesh stiffness (one revolution, 64 points per mesh period)."""
    import warnings

    import gearvib as gv

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        return gv.mesh_stiffness(pair)


@pytest.fixture(scope="session")
def grounded(pair, healthy):
    """The reference model with torsional springs to the ground on both shafts (50 and
    200 N m/rad, undamped): a custom model with no rigid-body mode, whose slowest mode decays
    at about 7e-5 1/s."""
    import dataclasses

    from gearvib.dynamics import build_model

    base = build_model(pair, healthy)
    k = base.stiffness.copy()
    for dof, kt in (("theta_p", 50.0), ("theta_g", 200.0)):
        i = base.dofs.index(dof)
        k[i, i] += kt
    return dataclasses.replace(base, stiffness=k, rigid_mode=None)


@pytest.fixture(scope="session")
def faults_from_golden():
    """Turn a golden file's fault descriptions, ``[{"type": "RootCrack", <fields>}, ...]`` (as
    ``tests/data/make_golden.py`` writes them), back into the fault objects."""
    from gearvib.stiffness.faults import FAULT_TYPES

    classes = {cls.__name__: cls for cls in FAULT_TYPES.values()}

    def rebuild(descriptions):
        return [
            classes[d["type"]](**{k: v for k, v in d.items() if k != "type"}) for d in descriptions
        ]

    return rebuild


@pytest.fixture(autouse=True)
def _headless_matplotlib(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


@pytest.fixture
def cli(capsys):
    """Run the ``gearvib`` command line in-process: ``cli("stiffness", "--json")`` returns
    ``(exit status, stdout, stderr)``."""
    from gearvib.cli import main

    def run(*args):
        try:
            main([str(a) for a in args])
            code = 0
        except SystemExit as exc:
            code = exc.code
        out = capsys.readouterr()
        return code, out.out, out.err

    return run
