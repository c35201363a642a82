"""Spectra: amplitude scaling, Welch, order and envelope spectra, the sideband table."""

from __future__ import annotations

import numpy as np
import pytest

import gearvib as gv

FS = 10240.0


def test_amplitude_spectrum_reads_sine_amplitude():
    t = np.arange(10240) / FS
    x = 2.5 * np.cos(2 * np.pi * 400 * t) + 0.7 * np.sin(2 * np.pi * 1230 * t)
    for window in ("hann", "boxcar", "flattop"):
        f, a = gv.signal.amplitude_spectrum(x, FS, window=window)
        assert a[np.argmin(abs(f - 400))] == pytest.approx(2.5, rel=1e-6)
        assert a[np.argmin(abs(f - 1230))] == pytest.approx(0.7, rel=1e-6)
    # off-bin: the flat-top window still reads the amplitude within 0.1 %
    y = 1.3 * np.cos(2 * np.pi * 400.5 * t)
    f, a = gv.signal.amplitude_spectrum(y, FS, window="flattop")
    assert a.max() == pytest.approx(1.3, rel=2e-3)


def test_welch_power_of_sine_and_noise():
    rng = np.random.default_rng(0)
    t = np.arange(2**16) / FS
    x = np.sqrt(2) * np.cos(2 * np.pi * 640 * t) + rng.normal(scale=0.5, size=t.size)
    f, p = gv.signal.welch_psd(x, FS, nperseg=2048, scaling="spectrum")
    assert p[np.argmin(abs(f - 640))] == pytest.approx(1.0, rel=0.05)  # A^2 / 2
    f, d = gv.signal.welch_psd(x, FS, nperseg=2048)
    band = (f > 1000) & (f < 4000)
    assert np.mean(d[band]) == pytest.approx(0.25 / (FS / 2), rel=0.05)  # sigma^2 / (fs/2)
    with pytest.raises(gv.ParameterError, match="overlap"):
        gv.signal.welch_psd(x, FS, overlap=1.2)


def test_am_carrier_gives_exact_sidebands():
    fr, z, m, a = 20.0, 17, 0.4, 1.5
    t = np.arange(int(5 * FS) + 1) / FS
    x = a * (1 + m * np.cos(2 * np.pi * fr * t)) * np.cos(2 * np.pi * z * fr * t)
    tsa = gv.time_synchronous_average(x, FS, shaft_hz=fr, points_per_rev=512)
    table = gv.signal.tsa_sideband_table(tsa, z, harmonics=1, sidebands=2)
    row = table.set_index("sideband")
    assert row.loc[0, "amplitude"] == pytest.approx(a, rel=1e-3)
    assert row.loc[-1, "amplitude"] == pytest.approx(a * m / 2, rel=1e-3)
    assert row.loc[1, "amplitude"] == pytest.approx(a * m / 2, rel=1e-3)
    assert row.loc[1, "level_db"] == pytest.approx(20 * np.log10(m / 2), abs=0.02)
    assert row.loc[2, "amplitude"] < 1e-4
    assert row.loc[1, "frequency_hz"] == pytest.approx((z + 1) * fr)
    assert "re the amplitude at k x carrier" in table.attrs["relative_to"]
    # on the raw spectrum, in Hz, dB re 1 unit
    f, amp = gv.signal.amplitude_spectrum(x[:-1], FS, window="boxcar")
    t2 = gv.signal.sideband_table(
        f, amp, carrier=z * fr, spacing=fr, harmonics=1, sidebands=1, relative_to=1.0, unit="Hz"
    )
    lv = t2.set_index("sideband")["level_db"]
    assert lv.loc[1] == pytest.approx(20 * np.log10(a * m / 2), abs=0.01)
    assert t2.attrs["relative_to"] == "dB re 1 (signal unit)"


def test_order_spectrum_resolution_and_average():
    fr = 25.0
    t = np.arange(int(8 * FS) + 1) / FS
    x = np.cos(2 * np.pi * 10 * fr * t) + 0.5 * np.cos(2 * np.pi * 13.5 * fr * t)
    tsa = gv.time_synchronous_average(x, FS, shaft_hz=fr, points_per_rev=256)
    o, a = gv.signal.order_spectrum(tsa)  # all revolutions: half orders visible
    assert a[np.argmin(abs(o - 13.5))] == pytest.approx(0.5, rel=0.01)
    o2, a2 = gv.signal.order_spectrum(
        tsa, average=True
    )  # the TSA: the asynchronous 13.5 averages out
    assert a2[10] == pytest.approx(1.0, rel=3e-3)  # linear-interpolation loss ~ 0.2 %
    assert a2[13] < 0.05 and a2[14] < 0.05


def test_envelope_spectrum_finds_modulation():
    fc, fm = 2000.0, 37.0
    t = np.arange(2**15) / FS
    x = (1 + 0.5 * np.cos(2 * np.pi * fm * t)) * np.cos(2 * np.pi * fc * t)
    f, a = gv.signal.envelope_spectrum(x, FS, center_hz=fc, bandwidth_hz=400.0, window="flattop")
    assert f[np.argmax(a[f > 5]) + np.count_nonzero(f <= 5)] == pytest.approx(fm, abs=FS / 2**15)
    assert a[f > 5].max() == pytest.approx(0.5, rel=0.01)
    with pytest.raises(gv.ParameterError, match="band"):
        gv.signal.envelope_spectrum(x, FS)


def test_a_decimated_envelope_spectrum_is_the_same_envelope():
    """The envelope computed at four times the band's width: the same modulation lines."""
    t = np.arange(int(2 * FS)) / FS
    fc = 3000.0
    x = (1 + 0.5 * np.cos(2 * np.pi * 37.0 * t)) * np.cos(2 * np.pi * fc * t)
    full = gv.signal.envelope_spectrum(x, FS, band=(fc - 200, fc + 200))
    dec = gv.signal.envelope_spectrum(x, FS, band=(fc - 200, fc + 200), decimate=True)
    assert dec[0][-1] < full[0][-1] / 5  # a short spectrum, on the same frequency steps
    assert dec[0][1] == pytest.approx(full[0][1])
    for f, a in (full, dec):
        assert a[np.argmin(np.abs(f - 37.0))] == pytest.approx(0.5, rel=0.02)
    keep = full[0] <= dec[0][-1]
    np.testing.assert_allclose(np.interp(full[0][keep], *dec), full[1][keep], atol=2e-3)
