"""Golden-master regression of the reference pair's mesh stiffness.

The faulty cases are described in the file itself. Regenerate (only for an intended change,
explained in the commit) with ``python tests/data/make_golden.py``.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import gearvib as gv

GOLDEN = Path(__file__).parents[1] / "data" / "golden_reference_mesh_stiffness.json"


@pytest.fixture(scope="module")
def golden():
    return json.loads(GOLDEN.read_text())


def test_reference_mesh_stiffness_unchanged(golden, pair):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        ms = gv.mesh_stiffness(pair, points_per_mesh=64)
    for key, value in golden["summary"].items():
        assert ms.summary()[key] == pytest.approx(value, rel=1e-10), key
    np.testing.assert_allclose(
        ms.stiffness[:128], golden["stiffness_first_two_mesh_periods"], rtol=1e-10
    )


def test_reference_single_pair_terms_unchanged(golden, pair):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        k, parts = gv.stiffness.pair_stiffness(pair, np.array(golden["single_pair_s"]), terms=True)
    np.testing.assert_allclose(k, golden["single_pair_stiffness"], rtol=1e-10)
    for key, value in golden["single_pair_terms"].items():
        np.testing.assert_allclose(parts[key], value, rtol=1e-10, err_msg=key)


def test_reference_faulty_cases_unchanged(golden, pair, faults_from_golden):
    cases = golden["faulty_cases"]
    assert set(golden["faulty_first_three_mesh_periods"]) == set(cases)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        for label, described in cases.items():
            faults = faults_from_golden(described)
            ms = gv.mesh_stiffness(pair, faults=faults, points_per_mesh=64)
            np.testing.assert_allclose(
                ms.stiffness[: 3 * 64],
                golden["faulty_first_three_mesh_periods"][label],
                rtol=1e-10,
                err_msg=label,
            )
