"""Table 3 of the study (simulated indicators for progressive faults), trend by trend.

Table 3 of the study (*Modeling and Fault Analysis of Spur Gear Dynamics*, section 4.3) lists,
for root cracks of 0.5, 1.5 and 3.0 mm and pitting of 5, 15 and 30 % of the flank area, the RMS
increase over the healthy pair, the kurtosis and the "dominant sideband amplitude" of its
simulated vibration:

============  ========  ========  =========  ==========
fault         severity  RMS [%]   kurtosis   sideband
============  ========  ========  =========  ==========
root crack    0.5 mm    +15       4.2        -35 dB
root crack    1.5 mm    +45       7.8        -28 dB
root crack    3.0 mm    +120      15.3       -22 dB
pitting       5 %       +8        3.5        -40 dB
pitting       15 %      +22       4.1        -36 dB
pitting       30 %      +55       5.5        -31 dB
============  ========  ========  =========  ==========

The study does not say which channel, which processing or which sideband definition it used.
Here: one second of the pinion's y acceleration at 1800 rpm and 20 N m (default recording),
the largest sideband at 1-3 shaft orders around mesh harmonics 1-10 against the largest mesh
harmonic. What gearvib reproduces is every trend of the table: each indicator grows with the
severity of each fault type. Its numbers are not reproduced and are not asserted: the RMS grows
by 0.03 / 0.25 / 2.1 % for the cracks and 0.4 / 0.9 / 3.9 % for the pitting (a tooth's stiffness
loss acts over its contact interval, one mesh cycle in 23, which cannot raise the RMS of the whole revolution by
15-120 %); the kurtosis of this acceleration is already 7.8 for the healthy pair (its stiffness
jumps are impulsive) and grows to 8.8; the sidebands are -56 / -38 / -24 dB for the cracks (the
severe crack within 2 dB of the table) and -39 / -33 / -24 dB for the pitting.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gearvib as gv

CRACKS = {0.5: -35.0, 1.5: -28.0, 3.0: -22.0}
PITTING = {0.05: -40.0, 0.15: -36.0, 0.30: -31.0}


def _indicators(x: np.ndarray, fs: float) -> dict:
    xc = x - x.mean()
    return {
        "rms": float(np.sqrt(np.mean(x**2))),
        "kurtosis": float(np.mean(xc**4) / np.mean(xc**2) ** 2),
        "sideband_db": gv.signal.dominant_sideband_level(x, fs, shaft_hz=30.0, teeth=23),
    }


@pytest.fixture(scope="module")
def table(pair):
    cases = {"healthy": []}
    for depth in CRACKS:
        cases[f"crack {depth}"] = [gv.RootCrack(depth=depth * 1e-3, angle=math.radians(45))]
    for frac in PITTING:
        cases[f"pitting {frac}"] = [gv.Pitting(area_fraction=frac, seed=1)]
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        for name, faults in cases.items():
            r = gv.simulate(pair, faults=faults, duration=1.0)
            out[name] = _indicators(r.channel("acc_y_p"), r.fs)
    return out


@pytest.mark.parametrize(
    "family", [[f"crack {d}" for d in CRACKS], [f"pitting {p}" for p in PITTING]]
)
def test_every_indicator_grows_with_the_severity(table, family):
    rows = [table["healthy"]] + [table[name] for name in family]
    rms = [r["rms"] for r in rows]
    side = [r["sideband_db"] for r in rows]
    kurt = [r["kurtosis"] for r in rows]
    assert all(b > a for a, b in zip(rms, rms[1:], strict=False)), rms
    assert all(b > a for a, b in zip(side, side[1:], strict=False)), side
    assert all(b >= a - 1e-3 for a, b in zip(kurt, kurt[1:], strict=False)), kurt
    assert kurt[-1] > kurt[0] + 0.5  # the severe case is clearly more impulsive


def test_sidebands_of_the_severe_cases_are_of_the_tables_order(table):
    """The severe crack's and the heavier pitting's sidebands lie within 10 dB of Table 3's
    (-22, -36 and -31 dB); the milder cracks' are weaker than the table's, as noted above."""
    assert table["crack 3.0"]["sideband_db"] == pytest.approx(CRACKS[3.0], abs=10)
    for frac in (0.15, 0.30):
        assert table[f"pitting {frac}"]["sideband_db"] == pytest.approx(PITTING[frac], abs=10)
    # the healthy pair has no shaft-order sidebands to speak of
    assert table["healthy"]["sideband_db"] < -80
