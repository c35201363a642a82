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


def test_every_channel_of_every_file_gives_the_same_speed():
    """The speed tracked on each accelerometer (the tooth count, 32, found above from a3 and
    a4; the mesh line sought near the one found on the file's clearest channel): the four
    channels of a file agree within 0.1 %. From each channel alone, without any hint, the
    answer is the right one or an error that asks for a hint, never a wrong speed (channel a1,
    whose half-mesh lines once made the strongest-series search take half the mesh frequency
    for four of ten loads, included)."""
    alone, refused = 0, []
    for name in ALL:
        sig = gv.read_signal(DATA / f"{name}.csv.gz", fs_default=1.0)
        assert sig.metadata["fs_source"] == "default"  # the files give no rate
        ranked = [
            (gv.signal.mesh_candidates(sig.channel(c), sig.fs, teeth=32).iloc[0], c)
            for c in sig.channels
        ]
        best = max(ranked, key=lambda r: r[0].score)[0].frequency_hz
        speeds = [
            gv.signal.estimate_shaft_speed(sig.channel(c), sig.fs, teeth=32, mesh_hz=best).shaft_hz
            for c in sig.channels
        ]
        assert max(speeds) / min(speeds) - 1 < 1e-3, (name, speeds)
        # the mesh of a 32-tooth gear at the rig's speed (cycles per sample: rate unknown)
        assert 0.0735 < 32 * np.mean(speeds) < 0.0745, name
        for c in sig.channels:
            try:
                own = gv.signal.estimate_shaft_speed(sig.channel(c), sig.fs, teeth=32).shaft_hz
            except gv.ParameterError as exc:
                assert "mesh_hz" in str(exc)
                refused.append(f"{name}:{c}")
                continue
            alone += 1
            assert own == pytest.approx(np.mean(speeds), rel=1e-3), (name, c)
    assert alone >= 78, refused  # 80 of 80 today (an ambiguous channel may ask for a hint)


def test_cli_analyses_all_channels_with_one_tracked_speed(cli, tmp_path):
    import json

    path = DATA / "b30hz0.csv.gz"
    code, out, err = cli(
        "analyze", str(path), "--teeth", "32", "--channel", "all", "--json", "-o", str(tmp_path)
    )
    assert code == 0, err
    rows = json.loads(out)
    assert [r["channel"] for r in rows] == ["a1", "a2", "a3", "a4"]
    assert len({r["shaft_hz"] for r in rows}) == 1  # one reference speed serves all
    assert rows[0]["speed"]["reference"] in ("a1", "a2", "a3", "a4")
    assert all(r["fs"] is None for r in rows)  # frequencies in cycles per sample
    table = (tmp_path / "indicators.csv").read_text().splitlines()
    assert len(table) == 5 and table[0].startswith("record,channel")
    assert (tmp_path / "b30hz0_a1_spectrum.png").is_file()
