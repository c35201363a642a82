"""The SpectraQuest gearbox recordings (healthy vs broken tooth), when present.

The data have no documented sampling rate or tooth counts (see the folder's README), so the
analysis runs with ``fs = 1`` (frequencies in cycles per sample) and finds the mesh frequency,
the mesh order and the shaft speed from the signals themselves. Skips when the folder is absent.
Credit: Gearbox Fault Diagnosis Data, OpenEI/NREL submission 623 (Pandya and Parey), CC BY 4.0.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

import gearvib as gv

FOLDER = "gfd_spectraquest_broken_tooth"


def data_dir() -> Path | None:
    """``$GEARVIB_DATA/<FOLDER>`` (or ``$GEARVIB_DATA`` itself) when the variable is set, else
    ``../shared/data/<FOLDER>`` beside the repository; a set ``GEARVIB_DATA`` is the only place
    looked at."""
    env = os.environ.get("GEARVIB_DATA")
    if env:
        candidates = [Path(env) / FOLDER, Path(env)]
    else:
        candidates = [Path(__file__).resolve().parents[2].parent / "shared" / "data" / FOLDER]
    for c in candidates:
        if (c / "h30hz0.csv.gz").is_file():
            return c
    return None


DATA = data_dir()
pytestmark = pytest.mark.skipif(DATA is None, reason=f"{FOLDER} not found (set GEARVIB_DATA)")
FAST = ("h30hz0", "b30hz0", "h30hz90", "b30hz90")
ALL = tuple(f"{c}30hz{load}" for c in "hb" for load in range(0, 100, 10))


def analyse(name: str) -> dict:
    sig = gv.read_signal(DATA / f"{name}.csv.gz", fs=1.0)
    assert sig.channels == ("a1", "a2", "a3", "a4")
    x = sig.channel("a3")
    fm = gv.signal.estimate_mesh_frequency(x, sig.fs)
    teeth = gv.signal.estimate_mesh_order(sig.select(["a3", "a4"]).data, sig.fs, fm)
    result = gv.analyze_signal(x, sig.fs, teeth=teeth)  # speed tracked from the mesh phase
    return {"fm": fm, "teeth": teeth, "result": result}


def check(found: dict) -> None:
    res = found["result"]
    teeth = found["teeth"]
    assert 8 <= teeth <= 200
    assert res.tsa.source == "mesh-tracking"
    assert res.mesh_hz == pytest.approx(found["fm"], rel=2e-3)
    assert res.tsa.n_revolutions > 100
    orders, amp = res.orders, res.order_spectrum
    # the strongest component above the low shaft orders is a mesh harmonic
    high = orders > 4
    strongest = orders[high][np.argmax(amp[high])]
    assert strongest % teeth == 0
    # first-order sidebands of the mesh stand well above the order spectrum's median level
    floor = np.median(amp[high])
    table = res.sidebands
    first = table[(table["harmonic"] == 1) & (table["sideband"].abs() <= 3)]
    assert (first["amplitude"] > 3 * floor).sum() >= 4
    assert set(res.indicators) == set(gv.signal.INDICATOR_NAMES)
    assert all(math.isfinite(v) for v in res.indicators.values())


@pytest.fixture(scope="module")
def fast_results() -> dict:
    return {name: analyse(name) for name in FAST}


@pytest.mark.parametrize("name", FAST)
def test_mesh_order_sidebands_and_indicators(fast_results, name):
    check(fast_results[name])


def test_same_mesh_order_in_healthy_and_broken(fast_results):
    teeth = {r["teeth"] for r in fast_results.values()}
    assert len(teeth) == 1
    # speed falls slightly with load, in both conditions
    for c in "hb":
        assert (
            fast_results[f"{c}30hz90"]["result"].shaft_hz
            < fast_results[f"{c}30hz0"]["result"].shaft_hz
        )


@pytest.mark.slow
def test_all_twenty_files():
    found = {name: analyse(name) for name in ALL}
    for f in found.values():
        check(f)
    assert len({f["teeth"] for f in found.values()}) == 1
