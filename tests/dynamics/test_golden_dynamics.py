"""Golden-master regression of the reference pair's simulated response.

0.1 s of ``gearvib.simulate`` at 1800 rpm and 20 N m with the default recording, healthy and
with the 1.5 mm root crack of the study (*Modeling and Fault Analysis of Spur Gear Dynamics*):
the first 1024 samples of the DTE, the mesh force and the pinion's y acceleration, and the first
12 mesh harmonics of that acceleration. The cases (faults, duration, samples and harmonics kept)
are described in the file itself. Any change beyond rounding (1e-7 of each channel's range)
fails here. Regenerate (only for an intended change, explained in the commit) with
``python tests/data/make_golden.py``.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import gearvib as gv

GOLDEN = Path(__file__).parents[1] / "data" / "golden_reference_dynamics.json"


@pytest.fixture(scope="module")
def golden():
    return json.loads(GOLDEN.read_text())


@pytest.mark.parametrize("label", ["healthy", "crack 1.5 mm 45 deg"])
def test_reference_response_unchanged(golden, pair, faults_from_golden, label):
    n, harmonics = golden["samples"], golden["mesh_harmonics"]
    case = golden["cases"][label]
    faults = faults_from_golden(case["faults"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        r = gv.simulate(pair, faults=faults, duration=golden["duration"])
    assert r.settling_time == pytest.approx(case["settling_time"], rel=1e-12)
    acc = r.channel("acc_y_p")
    for name, now in (("dte", r.dte), ("mesh_force", r.mesh_force), ("acc_y_p", acc)):
        was = np.asarray(case[name])
        np.testing.assert_allclose(now[:n], was, rtol=0, atol=1e-7 * np.ptp(was), err_msg=name)
    assert np.sqrt(np.mean(acc**2)) == pytest.approx(case["acc_y_p_rms"], rel=1e-7)
    assert np.ptp(r.dte) == pytest.approx(case["dte_ptp"], rel=1e-7)
    spec = np.abs(np.fft.rfft(acc)) / acc.size
    now_h = spec[69 * np.arange(1, harmonics + 1)]
    was_h = np.asarray(case["acc_y_p_mesh_harmonics"])
    np.testing.assert_allclose(now_h, was_h, rtol=0, atol=1e-7 * was_h.max())


def test_the_cases_are_the_studys(golden, faults_from_golden):
    """The crack case is the study's 1.5 mm root crack at 45 deg on pinion tooth 0."""
    assert faults_from_golden(golden["cases"]["healthy"]["faults"]) == []
    (crack,) = faults_from_golden(golden["cases"]["crack 1.5 mm 45 deg"]["faults"])
    assert crack == gv.RootCrack(depth=1.5e-3, angle=np.deg2rad(45))
