"""Small sweeps for the database tests: a few short cases of the reference pair."""

from __future__ import annotations

import pytest

pytest.importorskip("zarr")
pytest.importorskip("pyarrow")

SMALL = {
    "name": "small",
    "seed": 7,
    "record": {"duration": "0.2s", "fs": "25600Hz", "points_per_mesh": 32},
    "operating": {"speed": ["1800rpm"], "torque": ["20N*m"], "noise_snr": ["30dB"]},
    "measurement": {"sensors": ["pinion-y", "gear-x"]},
    "faults": [
        {"type": "healthy"},
        {"type": "crack", "values": ["1mm", "2mm"], "angle": "45deg"},
        {"type": "pitting", "values": ["10%"]},
    ],
}


@pytest.fixture
def small_tables():
    """The tables of ``small_spec`` (a copy)."""
    import copy

    return copy.deepcopy(SMALL)


@pytest.fixture(scope="session")
def small_spec():
    """Four cases of 0.2 s (healthy, cracks of 1 and 2 mm, 10 % pitting) with noise."""
    from gearvib.database import parse_spec

    return parse_spec(SMALL, source="small")


@pytest.fixture(scope="session")
def small_db(small_spec, tmp_path_factory):
    """``small_spec`` run on one process: the reference every other run is compared with."""
    from gearvib.database import run

    out = tmp_path_factory.mktemp("db") / "small"
    run(small_spec, out, workers=1)
    return out


@pytest.fixture
def sixteen(small_tables, tmp_path):
    """``small_spec`` four times (16 cases), and its database run on one process."""
    from gearvib.database import parse_spec, run

    small_tables["sampling"] = {"repeats": 4}
    spec = parse_spec(small_tables, source="small")
    assert len(spec) == 16
    ref = tmp_path / "ref"
    run(spec, ref, workers=1)
    return spec, ref
