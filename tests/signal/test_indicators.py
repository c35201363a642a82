"""Indicators against analytic values of constructed signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearvib as gv

Z, P = 23, 1024
TH = 2 * np.pi * np.arange(P) / P


def test_sine_and_gaussian_statistics():
    x = 3.0 * np.sin(2 * np.pi * 7 * np.arange(4096) / 4096)
    assert gv.signal.kurtosis(x) == pytest.approx(1.5, rel=1e-9)
    assert gv.signal.skewness(x) == pytest.approx(0.0, abs=1e-9)
    assert gv.signal.rms(x) == pytest.approx(3 / math.sqrt(2))
    assert gv.signal.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-6)
    assert gv.signal.peak_to_peak(x) == pytest.approx(6.0, rel=1e-6)
    assert gv.signal.m6a(x) == pytest.approx(2.5, rel=1e-9)  # (5/16) / (1/2)^3
    assert gv.signal.m8a(x) == pytest.approx(35 / 8, rel=1e-9)  # (35/128) / (1/2)^4
    g = np.random.default_rng(0).normal(size=1_000_000)
    assert gv.signal.kurtosis(g) == pytest.approx(3.0, abs=0.02)  # sd of the estimate ~ 0.005
    assert gv.signal.m6a(g) == pytest.approx(15.0, rel=0.03)
    assert gv.signal.skewness(g) == pytest.approx(0.0, abs=0.01)


def test_fm0_hand_values():
    assert gv.signal.fm0(np.cos(Z * TH), Z) == pytest.approx(2.0, rel=1e-9)
    # cos u + 0.25 cos 2u: max 1.25 at u = 0, min -0.75 at u = pi -> PP = 2, sum = 1.25
    tsa = np.cos(Z * TH) + 0.25 * np.cos(2 * Z * TH)
    assert gv.signal.fm0(tsa, Z) == pytest.approx(2.0 / 1.25, rel=1e-9)
    assert gv.signal.fm0(tsa, Z, harmonics=1) == pytest.approx(2.0, rel=1e-9)
    # a shaft order raises the peak-to-peak value but not the denominator: Z odd, so
    # cos(Z u) + 0.5 cos u reaches +1.5 at u = 0 and -1.5 at u = pi (both on the grid)
    assert gv.signal.fm0(np.cos(Z * TH) + 0.5 * np.cos(TH), Z) == pytest.approx(3.0, rel=1e-9)


@pytest.mark.parametrize("a, b", [(0.2, 0.0), (0.2, 0.2), (0.3, 0.1)])
def test_fm4_hand_values(a, b):
    # shaft orders, mesh harmonics and first sidebands are removed; orders 5 and 9 stay
    tsa = (
        np.cos(Z * TH)
        + 0.4 * np.cos(2 * Z * TH)
        + 0.5 * np.cos(TH)
        + 0.1 * np.cos((Z + 1) * TH)
        + a * np.cos(5 * TH)
        + b * np.cos(9 * TH + 0.7)
    )
    d = gv.signal.difference_signal(tsa, Z)
    # E[(a c1 + b c2)^4] = 3/8 (a^4 + b^4) + 6 a^2 b^2 / 4, variance (a^2 + b^2) / 2
    expected = (3 / 8 * (a**4 + b**4) + 1.5 * a**2 * b**2) / ((a**2 + b**2) / 2) ** 2
    assert gv.signal.fm4(d) == pytest.approx(expected, rel=1e-9)
    ci = gv.signal.indicators_from_tsa(tsa, Z)
    assert ci["FM4"] == pytest.approx(expected, rel=1e-9)


def test_energy_ratio_slf_nb4():
    m = 0.3
    tsa = np.cos(Z * TH) * (1 + m * np.cos(TH)) + 0.1 * np.cos(5 * TH)
    d = gv.signal.difference_signal(tsa, Z)
    y = gv.signal.regular_signal(tsa, Z)
    assert gv.signal.energy_ratio(d, y) == pytest.approx(
        0.1, rel=1e-9
    )  # rms 0.1/sqrt2 over 1/sqrt2
    sd = math.sqrt(0.5 + 2 * (m / 2) ** 2 / 2 + 0.01 / 2)
    assert gv.signal.sideband_level_factor(tsa, Z) == pytest.approx(m / sd, rel=1e-9)
    assert gv.signal.sideband_index(tsa, Z) == pytest.approx(m / 2, rel=1e-9)
    env = gv.signal.nb4_envelope(tsa, Z)  # the band Z +- Z/2 holds the AM carrier only
    np.testing.assert_allclose(env, 1 + m * np.cos(TH), atol=1e-9)
    assert gv.signal.nb4(env) == pytest.approx(1.5, rel=1e-9)


def test_na4_history_and_star():
    rng = np.random.default_rng(5)
    r = rng.normal(size=P)
    c = r - r.mean()
    m4 = np.mean(c**4)
    v = np.mean(c**2)
    assert gv.signal.na4(r) == pytest.approx(m4 / v**2, rel=1e-12)
    prev = [0.5, 0.25]
    assert gv.signal.na4(r, prev) == pytest.approx(m4 / ((v + 0.75) / 3) ** 2, rel=1e-12)
    assert gv.signal.na4_star(r, 0.5) == pytest.approx(m4 / 0.25, rel=1e-12)
    records = [rng.normal(scale=s, size=P) for s in (1.0, 1.5, 3.0)]
    series = gv.signal.na4_series(records)
    var = [np.var(x) for x in records]
    assert series[2] == pytest.approx(gv.signal.na4(records[2], var[:2]), rel=1e-12)
    # growing damage (rising variance) keeps NA4 above the plain kurtosis
    assert series[2] > gv.signal.kurtosis(records[2])
    with pytest.raises(gv.ParameterError, match="baseline_variance"):
        gv.signal.na4_star(r, 0.0)
    # in the full set: NA4* follows NA4's run-averaged variance until a baseline is locked
    tsa = np.cos(Z * TH) + 0.1 * r
    res_var = float(np.var(gv.signal.residual_signal(tsa, Z)))
    ci = gv.signal.indicators_from_tsa(tsa, Z, residual_variances=prev)
    assert ci["NA4*"] == pytest.approx(ci["NA4"], rel=1e-12)
    assert ci["NA4"] < gv.signal.kurtosis(
        gv.signal.residual_signal(tsa, Z)
    )  # history variance is larger
    locked = gv.signal.indicators_from_tsa(
        tsa, Z, residual_variances=prev, baseline_variance=res_var
    )
    assert locked["NA4*"] == pytest.approx(
        gv.signal.kurtosis(gv.signal.residual_signal(tsa, Z)), rel=1e-12
    )


def test_energy_operator_of_white_noise_is_nine():
    # psi = a^2 - b c for iid N(0,1): variance 3, fourth central moment 81 -> kurtosis 9
    g = np.random.default_rng(2).normal(size=1_000_000)
    assert gv.signal.energy_operator(g) == pytest.approx(9.0, rel=0.03)
    # a pure sine has a constant energy: no kurtosis (NaN), a spike raises it strongly
    s = np.cos(7 * TH)
    assert math.isnan(gv.signal.energy_operator(s))
    s2 = s.copy()
    s2[100] += 0.5
    assert gv.signal.energy_operator(s2) > 50


def test_indicators_mapping_and_errors():
    fs, fr = 25600.0, 25.0
    t = np.arange(int(4 * fs) + 1) / fs
    rng = np.random.default_rng(0)
    x = np.cos(2 * np.pi * Z * fr * t) + 0.01 * rng.normal(size=t.size)
    ci = gv.indicators(x, fs, teeth=Z, shaft_hz=fr)
    assert tuple(ci) == gv.signal.INDICATOR_NAMES
    assert all(isinstance(v, float) for v in ci.values())
    assert ci["FM0"] == pytest.approx(2.0, rel=0.02)
    assert ci["kurtosis"] == pytest.approx(1.5, rel=0.01)
    # the difference signal is the averaged noise: near Gaussian
    assert ci["FM4"] == pytest.approx(3.0, abs=0.5)
    with pytest.raises(gv.ParameterError) as info:
        gv.indicators(x, fs, teeth=0, shaft_hz=fr)
    assert info.value.name == "teeth"
    with pytest.raises(gv.ParameterError) as info:
        gv.indicators(x, -1.0, teeth=Z, shaft_hz=fr)
    assert info.value.name == "fs"


def test_residual_indicators_at_the_numerical_floor_are_not_given():
    """A noise-free average of mesh harmonics only: its residual is rounding (far below
    NUMERICAL_FLOOR of the regular signal), and FM4, M6A, M8A, NA4, NA4* and the energy ratio
    of it are undefined with that reason; noise at 1 % of the mesh makes them meaningful."""
    p, z = 1024, 23
    th = 2 * np.pi * np.arange(p) / p
    clean = np.cos(z * th) + 0.3 * np.cos(2 * z * th) + 1e-9 * np.cos(5 * th + 0.2)
    ci = gv.signal.indicators_from_tsa(clean, z)
    for name in ("FM4", "M6A", "M8A", "NA4", "NA4*", "energy_ratio"):
        assert np.isnan(ci[name]), name
        assert "numerical floor" in ci.undefined[name], name
    assert np.isfinite(ci["kurtosis"]) and np.isfinite(ci["FM0"])  # the average itself is fine
    noisy = clean + 0.01 * np.random.default_rng(0).normal(size=p)
    ci = gv.signal.indicators_from_tsa(noisy, z)
    assert all(np.isfinite(ci[k]) for k in ("FM4", "NA4", "energy_ratio"))
    assert gv.signal.NUMERICAL_FLOOR == pytest.approx(1e-3)
