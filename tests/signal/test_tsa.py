"""Time-synchronous averaging: speed sources, noise reduction, order-domain filtering."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearvib as gv
from gearvib.signal.tsa import EDGE

FS, FR, Z = 20480.0, 25.0, 23


def gear_signal(duration=4.0, noise=0.0, seed=0, speed=FR, chirp=0.0):
    t = np.arange(int(duration * FS) + 1) / FS
    theta = 2 * np.pi * (speed * t + 0.5 * chirp * t**2)  # shaft angle [rad]
    x = np.cos(Z * theta) * (1 + 0.3 * np.cos(theta)) + 0.4 * np.cos(2 * Z * theta + 0.5)
    x += 0.2 * np.cos(7 * theta)
    rng = np.random.default_rng(seed)
    return t, theta, x + noise * rng.normal(size=t.size)


def test_nominal_speed_recovers_waveform():
    _, _, x = gear_signal()
    tsa = gv.time_synchronous_average(x, FS, shaft_hz=FR, points_per_rev=1024)
    # 100 revolutions less those within EDGE samples of either end (819.2 samples each)
    lost = 2 * math.ceil(EDGE / (FS / FR))
    assert tsa.source == "nominal" and tsa.n_revolutions == 100 - lost
    every = gv.time_synchronous_average(x, FS, shaft_hz=FR, points_per_rev=1024, upsample=1)
    assert every.n_revolutions == 100
    th = tsa.angle
    expected = (
        np.cos(Z * th) * (1 + 0.3 * np.cos(th))
        + 0.4 * np.cos(2 * Z * th + 0.5)
        + 0.2 * np.cos(7 * th)
    )
    # linear interpolation between samples loses (pi f / fs)^2 / 8 of the 2nd mesh harmonic
    np.testing.assert_allclose(tsa.average, expected, atol=1e-2)
    cubic = gv.time_synchronous_average(
        x, FS, shaft_hz=FR, points_per_rev=1024, interpolation="cubic"
    )
    np.testing.assert_allclose(cubic.average, expected, atol=5e-4)


def test_noise_falls_as_sqrt_of_revolutions():
    rng = np.random.default_rng(3)
    noise = rng.normal(size=int(16.0 * FS))
    for n_rev in (16, 64, 256):
        n = int(n_rev / FR * FS) + 2
        tsa = gv.time_synchronous_average(noise[:n], FS, shaft_hz=FR, points_per_rev=256)
        kept = n_rev - 2 * math.ceil(EDGE / (FS / FR))
        assert tsa.n_revolutions == kept
        # the interpolated noise's own level, per point, times 1/sqrt(N)
        expected = np.std(tsa.revolutions) / np.sqrt(kept)
        assert np.std(tsa.average) == pytest.approx(expected, rel=0.15)


def test_tacho_and_pulses_follow_a_speed_ramp():
    _, theta, x = gear_signal(chirp=2.0)  # 25 -> 33 Hz over 4 s
    # one pulse per revolution at theta = 2 pi k: a square-ish tacho signal
    tacho = (np.mod(theta, 2 * np.pi) < 0.5).astype(float)
    tsa = gv.time_synchronous_average(x, FS, tacho=tacho, points_per_rev=1024)
    assert tsa.source == "tacho"
    orders, amp = tsa.order_spectrum()
    assert amp[Z] == pytest.approx(1.0, rel=0.01)
    assert amp[Z - 1] == pytest.approx(0.15, rel=0.03)
    assert amp[2 * Z] == pytest.approx(0.4, rel=0.03)  # linear angle between pulses
    # nominal averaging of the same ramp smears the mesh order
    smeared = gv.time_synchronous_average(x, FS, shaft_hz=29.0, points_per_rev=1024)
    assert smeared.order_spectrum()[1][Z] < 0.5
    # pulse times, 4 per revolution
    t_rev = np.linspace(0, theta[-1] / (2 * np.pi), 4 * int(theta[-1] / (2 * np.pi)) + 1)
    # invert theta(t): 2 pi (f t + c t^2 / 2) = 2 pi r
    c = 2.0
    times = (-FR + np.sqrt(FR**2 + 2 * c * t_rev)) / c
    tsa_p = gv.time_synchronous_average(
        x, FS, pulse_times=times, pulses_per_rev=4, points_per_rev=1024
    )
    assert tsa_p.order_spectrum()[1][Z] == pytest.approx(1.0, rel=0.005)


def test_detect_pulses_subsample():
    t = np.arange(4096) / FS
    true = np.array([0.01234, 0.05678, 0.1111])
    x = np.zeros_like(t)
    for p in true:
        x += np.clip((t - p) * FS / 4 + 0.5, 0, 1) * (t < p + 0.005)  # 4-sample edges
    found = gv.signal.detect_pulses(x, FS)
    np.testing.assert_allclose(found, true, atol=1e-6)


def test_mesh_tracking_without_any_speed():
    # limited speed fluctuation (Bonnardot et al. 2005): 25 -> 25.4 Hz, the mesh line moves by
    # less than the tracking band (+- f_r / 2)
    _, _, x = gear_signal(duration=4.0, noise=0.2, chirp=0.1)
    est = gv.signal.estimate_shaft_speed(x, FS, teeth=Z)
    assert est.method == "mesh-tracking"
    assert est.shaft_hz == pytest.approx(25.2, rel=0.002)
    tsa = gv.time_synchronous_average(x, FS, teeth=Z, points_per_rev=1024)
    assert tsa.source == "mesh-tracking"
    amp = tsa.order_spectrum()[1]
    assert amp[Z] == pytest.approx(1.0, rel=0.03)
    assert amp[7] == pytest.approx(0.2, rel=0.1)


def test_mesh_frequency_and_order_estimates():
    _, theta, x = gear_signal(noise=0.3)
    # a local fault: a once-per-revolution load drop modulates the mesh, giving many sideband
    # families (the sideband search needs several, as a real fault gives)
    bump = np.exp(-0.5 * (np.angle(np.exp(1j * theta)) / 0.15) ** 2)
    x = x - 0.3 * np.cos(Z * theta) * bump
    fm = gv.signal.estimate_mesh_frequency(x, FS)
    assert fm == pytest.approx(Z * FR, rel=2e-3)
    assert gv.signal.estimate_mesh_order(x, FS, fm) == Z


def test_regular_residual_difference_definitions():
    p = 512
    th = 2 * np.pi * np.arange(p) / p
    parts = {
        "mean": 0.3 + 0 * th,
        "shaft": 0.5 * np.cos(th) + 0.2 * np.cos(3 * th),
        "mesh": np.cos(Z * th) + 0.5 * np.sin(2 * Z * th),
        "side1": 0.1 * np.cos((Z - 1) * th) + 0.1 * np.cos((2 * Z + 1) * th),
        "side2": 0.07 * np.cos((Z + 2) * th),
        "other": 0.05 * np.cos(11 * th),
    }
    avg = sum(parts.values())
    np.testing.assert_allclose(gv.signal.regular_signal(avg, Z), parts["mesh"], atol=1e-12)
    np.testing.assert_allclose(
        gv.signal.residual_signal(avg, Z),
        parts["side1"] + parts["side2"] + parts["other"],
        atol=1e-12,
    )
    np.testing.assert_allclose(
        gv.signal.difference_signal(avg, Z), parts["side2"] + parts["other"], atol=1e-12
    )
    np.testing.assert_allclose(
        gv.signal.difference_signal(avg, Z, sidebands=2), parts["other"], atol=1e-12
    )


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(shaft_hz=-3.0), "shaft_hz"),
        (dict(shaft_hz=FR, points_per_rev=2), "points_per_rev"),
        (dict(shaft_hz=FR, pulse_times=[0.0, 0.04]), "pulse_times/shaft_hz"),
        (dict(), "teeth"),
        (dict(pulse_times=[0.3, 0.2, 0.1]), "pulse_times"),
        (dict(shaft_hz=FR, pulses_per_rev=0), "pulses_per_rev"),
    ],
)
def test_bad_parameters(kwargs, name):
    _, _, x = gear_signal(duration=0.5)
    with pytest.raises(gv.ParameterError) as info:
        gv.time_synchronous_average(x, FS, **kwargs)
    assert info.value.name == name


def test_band_limited_upsampling_removes_false_sidebands_of_a_simulated_acceleration(pair):
    """The healthy reference pair's pinion acceleration at 51.2 kHz (1706.7 samples per
    revolution): the interpolation error of its strong high mesh harmonics, changing from tooth
    to tooth, averaged into sidebands around the first mesh harmonic (65 dB below the largest)
    as strong as a 1.5 mm crack's. With the default 4x band-limited upsampling they fall 30 dB
    below the crack's, which stay where they are."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        healthy = gv.simulate(pair, duration=2.0)
        cracked = gv.simulate(pair, duration=2.0, faults=[gv.RootCrack(depth=1.5e-3)])

    def sidebands_db(r, **kw):
        tsa = gv.time_synchronous_average(r.channel("acc_y_p"), r.fs, shaft_hz=30.0, **kw)
        a = np.abs(np.fft.rfft(tsa.average))
        return 20 * np.log10(max(a[23 + s] for s in (-3, -2, -1, 1, 2, 3)) / a[23])

    crack = sidebands_db(cracked)
    assert crack == pytest.approx(-48.0, abs=1.5)
    assert sidebands_db(healthy) < crack - 25
    assert sidebands_db(healthy, upsample=1) > crack - 8  # without it: no margin at all
