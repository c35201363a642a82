"""The measurement system's recording (:mod:`gearvib.dynamics.recording`): the fused
anti-aliasing filter against ``scipy.signal.upfirdn``, its specification, and what it leaves in
a simulated recording."""

from __future__ import annotations

import numpy as np
import pytest

import gearvib as gv
from gearvib.dynamics import recording as rec
from gearvib.dynamics import simulate


def test_recording_is_anti_aliased(pair, healthy, amp_at):
    """The stiffness jumps put broadband content above fs / 2 into the accelerations; point
    samples at 51.2 kHz fold harmonic 74 of the 690 Hz mesh frequency to 51200 - 74 x 690 =
    140 Hz, a line 40 times the mesh line in the pinion acceleration of a healthy pair. The
    default recording (interval averages at 4 fs, two half-band stages) keeps it below 1e-3, and leaves
    in-band lines those of a recording at 8 fs (point samples at fs get even the mesh line of
    the acceleration wrong by tens of per cent)."""
    kw = {"mesh": healthy, "duration": 0.2}
    pts = simulate(pair, antialias=False, **kw)
    aa = simulate(pair, **kw)
    fine = simulate(pair, fs=8 * 51_200, **kw)
    assert aa.settling_time == 0.0
    for name in ("acc_y_p", "mesh_force", "dte"):
        ratio_pts = amp_at(pts, name, 140.0) / amp_at(pts, name, 690.0)
        ratio_aa = amp_at(aa, name, 140.0) / amp_at(aa, name, 690.0)
        assert ratio_aa < 1e-3 and ratio_aa < 1e-2 * ratio_pts, name
        for k in (1, 2, 3):
            assert amp_at(aa, name, k * 690.0) == pytest.approx(
                amp_at(fine, name, k * 690.0), rel=0.01
            ), name
    assert abs(amp_at(pts, "acc_y_p", 690.0) / amp_at(aa, "acc_y_p", 690.0) - 1) > 0.2
    assert np.max(np.abs(aa.dte - pts.dte)) < 0.05 * np.ptp(pts.dte)


@pytest.fixture(scope="module")
def fine_recording(pair, healthy):
    return simulate(pair, mesh=healthy, duration=1.0, fs=8 * 51_200)


@pytest.mark.parametrize(("oversample", "floor"), [(4, 5e-4), (8, 6e-5)])
def test_recording_is_clean_up_to_0_45_fs(pair, healthy, fine_recording, oversample, floor):
    """Like a measurement system's decimation filter: over one second of the healthy pair (690
    mesh periods, 51,200 samples: every line falls on a bin) the lines that are not mesh
    harmonics, folded from above fs / 2, stay below ``floor`` of the largest harmonic up to
    0.45 fs in every acceleration (measured 3.5e-4 and 3.6e-5; interval averages instead of
    triangles left 2.9e-3 and 6.3e-4, and the single-stage filter before them 2.5e-2), and the
    mesh harmonics up to 0.43 fs match a recording at 8 fs within 0.2 %."""
    r = simulate(pair, mesh=healthy, duration=1.0, oversample=oversample)
    f = np.arange(r.time.size // 2 + 1)  # 1 Hz bins
    harmonic = f % 690 == 0
    band = f < 0.45 * r.fs
    for j, dof in enumerate(r.dofs):
        amp = np.abs(np.fft.rfft(r.acceleration[:, j]))
        top = amp[harmonic].max()
        assert amp[band & ~harmonic].max() < floor * top, dof
        ref = np.abs(np.fft.rfft(fine_recording.acceleration[:, j]))[: f.size] / 8
        big = harmonic & (f < 0.43 * r.fs) & (amp > 1e-2 * top)
        ratio = amp[big] / ref[big]
        assert np.all(np.abs(ratio - 1) < 2e-3), (dof, ratio.min(), ratio.max())


@pytest.mark.parametrize("oversample", [4, 8])
def test_fused_filter_equals_triangle_averages_then_upfirdn_stages(oversample):
    from scipy.signal import upfirdn

    rng = np.random.default_rng(3)
    n, m = 5, 40
    dth = 1.0 / (oversample * 51_200.0)
    half = rec.filter_half_length(oversample)
    pts = (m - 1) * oversample + 2 * half + 3
    buf = rng.standard_normal((pts + 7, 2 * n))
    lo = 3
    p = buf[lo : lo + pts]
    q, v = p[:, :n], p[:, n:]
    # interval averages of q, then the triangle (the interval average taken twice)
    box_q = 0.5 * (q[1:] + q[:-1]) - dth / 12 * (v[1:] - v[:-1])
    acc = (q[2:] - 2 * q[1:-1] + q[:-2]) / dth**2
    x = np.hstack([q[1:-1] + dth**2 / 12 * acc, (box_q[1:] - box_q[:-1]) / dth, acc])
    stages = rec.halfband_stages(oversample)
    assert len(stages) == int(np.log2(oversample))
    for h in stages:
        # full-overlap rows of each stage: y[i] = sum_j h[j] x[2 i + j] (h symmetric)
        y = upfirdn(h, x, up=1, down=2, axis=0)[(h.size - 1) // 2 :]
        x = y[: (x.shape[0] - h.size) // 2 + 1]
    eq = rec.equaliser(oversample)
    ref = np.stack([np.convolve(x[:, c], eq, mode="valid") for c in range(x.shape[1])], axis=1)
    ref = ref[:m]
    out = np.full((m + 2, 3 * n), np.nan)
    rec.decimate(buf, lo, m, n, dth, stages, eq, out, 1)
    assert np.all(np.isnan(out[0])) and np.all(np.isnan(out[-1]))
    err = np.abs(out[1:-1] - ref).max(axis=0) / np.abs(ref).max(axis=0)
    assert err.max() < 1e-12, err


@pytest.mark.parametrize("oversample", rec.OVERSAMPLE_CHOICES)
def test_recording_is_flat_to_0_45_fs_and_stops_from_0_55_fs(oversample):
    """Triangle averages, half-band stages and equaliser together: flat within FLATNESS up to
    0.45 fs, 100 dB down from 0.55 fs; the equaliser is what makes it flat."""
    f = np.linspace(0.0, 0.45, 901)
    gain = rec.recording_response(oversample, f)
    assert np.abs(gain - 1).max() < rec.FLATNESS
    raw = rec.recording_response(oversample, f, equalised=False)
    assert np.abs(raw - 1).max() > 5 * rec.FLATNESS  # the triangle's droop, corrected
    stop = rec.recording_response(oversample, np.linspace(0.55, 3.0, 2000))
    assert 20 * np.log10(np.abs(stop).max()) < -rec.STOPBAND_DB


@pytest.mark.parametrize("oversample", rec.OVERSAMPLE_CHOICES)
def test_halfband_stages_meet_their_specification(oversample):
    """The last stage (at 2 fs) is flat to 0.45 fs and stops 0.55 fs; each earlier one (at
    R fs) keeps 0 .. 0.55 fs flat and stops what would fold onto it, (R/2 - 0.55) fs up."""
    from scipy.signal import freqz

    stages = rec.halfband_stages(oversample)
    rates = [oversample // 2**i for i in range(len(stages))]
    assert rates[-1] == 2
    for h, rate in zip(stages, rates, strict=True):
        passband, stopband = (0.45, 0.55) if rate == 2 else (0.55, rate / 2 - 0.55)
        f, resp = freqz(h, worN=1 << 14, fs=rate)  # frequencies in units of fs
        gain = np.abs(resp)
        assert np.all(np.abs(gain[f <= passband] - 1) < 1e-4)
        assert 20 * np.log10(gain[f >= stopband].max()) < -rec.STOPBAND_DB + 1
        c = (h.size - 1) // 2
        even = np.abs(np.arange(h.size) - c) % 2 == 0
        even[c] = False
        assert np.all(h[even] == 0) and h[c] != 0


def test_oversample_is_checked(pair, healthy):
    for bad in (3, 2, 64, True, "8"):
        with pytest.raises(gv.ParameterError, match="oversample"):
            gv.simulate(pair, mesh=healthy, duration=0.04, oversample=bad)
