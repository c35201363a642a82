"""Finding the mesh fundamental among its harmonics, tracking the speed around a nominal one, and
saying when the nominal speed is not the signal's."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearvib as gv
from gearvib.signal import SpeedWarning

FS, Z = 25600.0, 23


def family(amplitudes, *, teeth=Z, shaft_hz=33.3, duration=4.0, half=0.0, seed=0):
    """Mesh harmonics of the given amplitudes, modulated once per revolution as by a local
    fault (sideband families +-1 .. +-3 at a tenth to a fiftieth of each harmonic), optional
    half-mesh lines (``half``: their amplitude; with an even tooth count they are the shaft
    order teeth / 2 and its odd multiples, modulated the same way) and noise."""
    t = np.arange(int(duration * FS)) / FS
    theta = 2 * np.pi * shaft_hz * t
    modulation = 1 + 0.2 * np.cos(theta + 0.3) + 0.08 * np.cos(2 * theta) + 0.04 * np.cos(3 * theta)
    x = np.zeros_like(t)
    for k, a in enumerate(amplitudes, 1):
        x += a * np.cos(k * teeth * theta + 0.4 * k) * modulation
    if half:
        for k in (1, 3, 5):
            x += half * np.cos(k * teeth * theta / 2 + 1.1) * modulation
    rng = np.random.default_rng(seed)
    return x + 0.05 * rng.normal(size=t.size), teeth * shaft_hz


@pytest.mark.parametrize(
    "amplitudes, half",
    [
        ((1.0, 0.5, 0.3), 0.0),  # the fundamental dominates
        ((0.2, 1.0, 0.3), 0.0),  # harmonic 2
        ((0.2, 0.3, 1.0, 0.2), 0.0),  # harmonic 3
        ((0.1, 0.2, 0.2, 0.3, 1.0, 0.2), 0.0),  # harmonic 5
        ((1.0, 0.5, 0.3), 0.6),  # strong half-mesh lines
        ((0.3, 1.0, 0.3), 0.5),  # harmonic 2 and half-mesh lines
    ],
)
def test_the_fundamental_is_found_among_harmonics_and_sub_harmonics(amplitudes, half):
    z = 24 if half else Z  # half-mesh lines are a shaft order of an even tooth count
    x, fm = family(amplitudes, half=half, teeth=z)
    assert gv.signal.estimate_mesh_frequency(x, FS, teeth=z) == pytest.approx(fm, rel=1e-4)
    table = gv.signal.mesh_candidates(x, FS, teeth=z)
    assert table.frequency_hz.iloc[0] == pytest.approx(fm, rel=1e-3)
    # the highest peak is not always the fundamental: the scoring, not the peak, decides
    est = gv.signal.estimate_shaft_speed(x, FS, teeth=z)
    assert est.shaft_hz == pytest.approx(33.3, rel=1e-4)
    strongest = int(np.argmax(amplitudes)) + 1
    assert est.harmonic in range(1, 6)
    if strongest <= 5:
        assert est.harmonic == strongest  # tracked on the most prominent harmonic


def test_a_shaft_hint_finds_the_line_in_its_band():
    """A nominal speed searches the lines within 10 % of teeth x speed (the strongest line of
    the spectrum, a high harmonic, is elsewhere)."""
    x, fm = family((0.05, 0.1, 0.1, 0.3, 1.0))
    est = gv.signal.estimate_shaft_speed(x, FS, teeth=Z, shaft_hz=33.333)
    assert est.mesh_hz == pytest.approx(fm, rel=1e-4)
    with pytest.raises(gv.ParameterError, match="mesh_hz"):
        gv.signal.estimate_mesh_frequency(x, FS, teeth=Z, hint_hz=500.0)  # nothing near 500 Hz


def test_two_explanations_of_equal_weight_are_an_error():
    """Two unrelated gear meshes of equal strength, each with the first sidebands of a shaft
    that would carry 23 teeth: which is the one of ``teeth``?"""
    t = np.arange(int(4 * FS)) / FS
    x = sum(
        np.cos(2 * np.pi * f * t) * (1 + 0.3 * np.cos(2 * np.pi * f / Z * t))
        for f in (700.0, 1130.0)
    )
    x += 0.01 * np.random.default_rng(1).normal(size=t.size)
    with pytest.raises(gv.ParameterError, match="mesh_hz.*explain the spectrum about equally"):
        gv.signal.estimate_mesh_frequency(x, FS, teeth=Z)
    hinted = gv.signal.estimate_mesh_frequency(x, FS, teeth=Z, hint_hz=1100.0)
    assert hinted == pytest.approx(1130.0, rel=1e-4)


def drifting(duration_revs=300, drift=5e-4, shaft_hz=33.3, seed=2):
    """A gear signal whose speed rises linearly by ``drift`` (relative) over the record, and
    its true mean speed; mesh harmonics 1.0 and 0.5."""
    duration = duration_revs / shaft_hz
    t = np.arange(int(duration * FS)) / FS
    theta = 2 * np.pi * shaft_hz * (t + 0.5 * drift * t**2 / duration)
    x = np.cos(Z * theta) + 0.5 * np.cos(2 * Z * theta + 0.7) + 0.1 * np.cos(theta)
    x += 0.2 * np.random.default_rng(seed).normal(size=t.size)
    mean = theta[-1] / (2 * np.pi * t[-1])
    return x, mean


def test_a_drifting_speed_is_tracked_around_the_nominal_one():
    """0.05 % of drift over 300 revolutions: tracked around the nominal speed, the averaged
    mesh harmonics are within 1 % of the truth; at the fixed nominal speed they are not, and
    that is said."""
    x, mean = drifting()
    nominal = 33.3
    with pytest.warns(SpeedWarning):  # tracked: the nominal speed is off, and it is said
        tracked = gv.analyze_signal(x, FS, teeth=Z, shaft_hz=nominal)
    amp = tracked.order_spectrum
    assert amp[Z] == pytest.approx(1.0, rel=0.01)
    assert amp[2 * Z] == pytest.approx(0.5, rel=0.01)
    sp = tracked.speed
    assert sp["source"] == "mesh-tracking" and sp["nominal_hz"] == nominal
    assert sp["tracked_hz"] == pytest.approx(mean, rel=2e-5)
    assert sp["deviation"] == pytest.approx(mean / nominal - 1, abs=2e-5)
    # the drift, and a little jitter of the revolution-to-revolution tracking
    assert 5e-4 <= sp["revolution_hz_max"] / sp["revolution_hz_min"] - 1 < 2.5e-3
    assert sp["mesh_coherence"][0] > 0.99
    assert sp["fixed_speed_retention"] < 0.5
    with pytest.warns(SpeedWarning, match="fixed nominal speed"):
        fixed = gv.analyze_signal(x, FS, teeth=Z, shaft_hz=nominal, track_speed=False)
    assert fixed.tsa.source == "nominal"
    assert fixed.order_spectrum[Z] < 0.6  # what the warning is about
    assert fixed.speed["mesh_coherence"][0] < 0.6
    assert any("keeps" in w for w in fixed.warnings)


def test_a_right_nominal_speed_gives_no_warning(recwarn):
    x, mean = drifting(drift=0.0)
    result = gv.analyze_signal(x, FS, teeth=Z, shaft_hz=mean)
    assert not [w for w in recwarn if issubclass(w.category, SpeedWarning)]
    assert result.warnings == ()
    assert result.speed["fixed_speed_retention"] > 0.99


def test_fixed_speed_retention_is_the_phasor_average():
    """A speed off by delta over N revolutions keeps |sinc|-like fractions of an order m: for a
    constant error the phasors turn uniformly, and the mean is sin(N a / 2) / (N sin(a / 2))."""
    fr, n = 30.0, 200
    t = np.linspace(0, n / fr, 20001)
    eps = 1e-4
    est = gv.signal.SpeedEstimate(
        fr * (1 + eps), 0.0, Z, "mesh-tracking", t, 2 * np.pi * fr * (1 + eps) * t
    )
    a = Z * 2 * np.pi * eps
    expected = abs(math.sin(n * a / 2) / (n * math.sin(a / 2)))
    assert est.fixed_speed_retention(Z, fr) == pytest.approx(expected, rel=0.02)
    assert est.fixed_speed_retention(Z, fr * (1 + eps)) == pytest.approx(1.0, abs=1e-9)


def test_a_reference_speed_serves_another_channel():
    x, mean = drifting()
    other = np.roll(x, 0) * 0.5 + 0.3 * np.random.default_rng(9).normal(size=x.size)
    est = gv.signal.estimate_shaft_speed(x, FS, teeth=Z, shaft_hz=33.3)
    result = gv.analyze_signal(other, FS, teeth=Z, speed=est)
    assert result.tsa.source == "mesh-tracking"
    assert result.order_spectrum[Z] == pytest.approx(0.5, rel=0.02)
    with pytest.raises(gv.ParameterError, match="speed"):
        gv.time_synchronous_average(x, FS, speed=est, shaft_hz=33.3)


@pytest.fixture(scope="module")
def housing_response():
    return gv.simulate(
        speed_rpm=2000.0,
        duration=1.0,
        fs=FS,
        parameters=gv.DynamicParameters(housing=gv.Housing()),
    )


@pytest.mark.parametrize("channel", ["acc_y_h", "acc_x_h", "acc_y_p", "acc_y_g"])
def test_the_speed_of_simulated_housing_and_bearing_accelerations(housing_response, channel):
    """gearvib's own signals, where a high mesh harmonic is the strongest line: the speed is
    found from the signal alone (the tooth count, no hint)."""
    x = housing_response.channel(channel)
    f, a = gv.signal.amplitude_spectrum(x, FS)
    fm = 23 * 2000.0 / 60
    harmonics = [a[np.argmin(np.abs(f - k * fm))] for k in range(1, 12)]
    if channel == "acc_y_h":
        assert int(np.argmax(harmonics)) + 1 >= 5  # not the fundamental
    est = gv.signal.estimate_shaft_speed(x, FS, teeth=23)
    assert est.shaft_hz == pytest.approx(2000.0 / 60, rel=1e-4)


def test_spectrum_figures_reach_the_strongest_line(housing_response):
    x = housing_response.channel("acc_y_h")
    result = gv.analyze_signal(x, FS, teeth=23)
    fm = result.mesh_hz
    f, a = result.frequency, result.spectrum
    strongest = f[np.argmax(a * (f > 100))]
    top = gv.plotting.signal.default_fmax(result)
    assert top > strongest > 4 * fm  # three harmonics (the old range) would have cut it off
    fig = result.plot("spectrum", fmax=2000.0, mate_teeth=84)
    assert fig.axes[0].get_xlim()[1] <= 2100.0
    assert "mating gear" in fig.axes[2].get_title()


@pytest.mark.parametrize("fs", [10_000.0, 20_000.0, 25_600.0, 51_200.0])
@pytest.mark.parametrize("duration", [1.0, 2.0, 10.0])
@pytest.mark.parametrize("fault", [0.0, 0.3])
def test_healthy_and_faulty_synthetic_signals_without_a_hint(fs, duration, fault):
    """Few sidebands (a healthy gear): a multiple of the mesh, with fewer harmonics and so
    fewer empty sideband slots, once won (60 Hz reported for a 30 Hz shaft)."""
    x = gv.signal.synthetic_gear_signal(
        fs=fs, duration=duration, teeth=23, shaft_hz=30.0, fault=fault
    )
    est = gv.signal.estimate_shaft_speed(x, fs, teeth=23)
    assert est.shaft_hz == pytest.approx(30.0, rel=1e-3)
