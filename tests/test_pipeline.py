"""Simulation and analysis together: the analysis of simulated signals shows the faults.

Regression for the time-synchronous average of simulated accelerations: linear interpolation of
their strong content near fs / 2 averaged into a false sideband at -4 dB (mesh order 23 + 3) of
the healthy pair, the cubic spline alone into -37 dB, as strong as a 1.5 mm crack's; the default
band-limited upsampling keeps every first-harmonic sideband of the healthy pair below -60 dB.
"""

from __future__ import annotations

import numpy as np
import pytest

import gearvib as gv
from gearvib.signal.analysis import analyze_signal

pytestmark = pytest.mark.filterwarnings("ignore::gearvib.errors.FittedRangeWarning")


@pytest.fixture(scope="module")
def responses(pair):
    cases = {
        "healthy": [],
        "crack 1 mm": [gv.RootCrack(depth=1e-3)],
        "crack 2 mm": [gv.RootCrack(depth=2e-3)],
    }
    return {name: gv.simulate(pair, faults=f, duration=1.0) for name, f in cases.items()}


def first_sidebands(resp, name, **kw):
    a = analyze_signal(resp.channel(name), resp.fs, teeth=23, shaft_hz=30.0, **kw)
    sb = a.sidebands
    return sb[(sb.harmonic == 1) & (sb.sideband != 0)].set_index("sideband")["level_db"]


def test_crack_raises_the_sidebands_of_the_transmission_error(responses):
    levels = {name: first_sidebands(r, "dte").loc[[-1, 1]].max() for name, r in responses.items()}
    assert levels["healthy"] < -90  # a healthy pair is periodic in the mesh: no shaft sidebands
    assert levels["healthy"] < levels["crack 1 mm"] < levels["crack 2 mm"]
    assert levels["crack 1 mm"] > -70


def test_simulated_acceleration_has_no_false_sidebands(responses):
    healthy = responses["healthy"]
    assert first_sidebands(healthy, healthy.sensor).max() < -60
    assert first_sidebands(healthy, healthy.sensor, points_per_rev=2048).max() < -60


def test_indicators_of_simulated_accelerations_do_not_depend_on_fs(pair):
    """At 51,200 Hz (1706.7 samples per revolution) the sideband index of the healthy pair was
    as high as the cracked pair's, and the cracked pair's FM4 was 75 there but 20 at 51,300 Hz:
    the TSA's interpolation and the folded transition band spoke, not the gears."""
    crack = [gv.RootCrack(depth=1.5e-3)]
    ind = {}
    for fs in (51_200.0, 51_300.0):
        for name, faults in (("healthy", []), ("cracked", crack)):
            r = gv.simulate(pair, faults=faults, duration=1.0, fs=fs)
            ind[name, fs] = gv.indicators(r.channel("acc_y_p"), fs, teeth=23, shaft_hz=30.0)
    for fs in (51_200.0, 51_300.0):
        si_h, si_c = ind["healthy", fs]["sideband_index"], ind["cracked", fs]["sideband_index"]
        assert si_h < 0.1 * si_c, fs
        # the healthy pair's difference signal is interpolation error: FM4 of it is not given
        healthy = ind["healthy", fs]
        assert np.isnan(healthy["FM4"]) and "numerical floor" in healthy.undefined["FM4"], fs
        assert np.isfinite(ind["cracked", fs]["FM4"]), fs
    fm4 = [ind["cracked", fs]["FM4"] for fs in (51_200.0, 51_300.0)]
    assert fm4[0] == pytest.approx(fm4[1], rel=0.05)


def test_crack_impulse_raises_fm0(responses):
    """The crack's impulse raises the peak-to-peak of the average against the mesh harmonics."""
    fm0 = {
        name: analyze_signal(r.channel("dte"), r.fs, teeth=23, shaft_hz=30.0).indicators["FM0"]
        for name, r in responses.items()
    }
    assert np.isfinite(list(fm0.values())).all()
    assert fm0["healthy"] < fm0["crack 1 mm"] < fm0["crack 2 mm"]
