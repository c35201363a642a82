"""Time-synchronous averaging, angular resampling and speed estimation.

The time-synchronous average (TSA) of a gear signal is the mean of the signal over many shaft
revolutions, each resampled onto the same ``points_per_rev`` shaft angles. Components that are not
synchronous with the shaft (other shafts, bearings, noise) average out: uncorrelated noise of
standard deviation sigma leaves sigma / sqrt(N) after N revolutions [1]_, [2]_.

The shaft angle comes from, in order of preference: a tachometer signal (pulses detected with
sub-sample interpolation), known pulse times, a nominal constant speed, or, when none of these is
given, from the signal itself by tracking the phase of the mesh harmonic, whose phase advances by
``2 pi teeth`` per shaft revolution [3]_.

The regular, residual and difference signals follow Lebold et al. (2000) [4]_ and MATLAB's
``tsaregular``/``tsaresidual``/``tsadifference``; they are computed exactly in the order domain,
because the FFT of one averaged revolution has its bins at integer shaft orders.

References
----------
.. [1] P. D. McFadden, "A revised model for the extraction of periodic waveforms by time domain
   averaging", Mechanical Systems and Signal Processing 1(1), 83-95, 1987.
   https://doi.org/10.1016/0888-3270(87)90085-9
.. [2] S. Braun, "The synchronous (time domain) average revisited", Mechanical Systems and Signal
   Processing 25(4), 1087-1102, 2011. https://doi.org/10.1016/j.ymssp.2010.07.016
.. [3] F. Bonnardot, M. El Badaoui, R. B. Randall, J. Daniere, F. Guillet, "Use of the
   acceleration signal of a gearbox in order to perform angular resampling (with limited speed
   fluctuation)", Mechanical Systems and Signal Processing 19(4), 766-785, 2005.
   https://doi.org/10.1016/j.ymssp.2004.05.001
.. [4] M. Lebold, K. McClintic, R. Campbell, C. Byington, K. Maynard, "Review of vibration
   analysis methods for gearbox diagnostics and prognostics", Proc. 54th Meeting of the Society
   for Machinery Failure Prevention Technology, Virginia Beach, 2000, pp. 623-634.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage
from scipy import signal as sps

from ..errors import ParameterError, check_integer, check_range
from ._validate import as_signal, check_fs, check_teeth

__all__ = [
    "TSAResult",
    "SpeedEstimate",
    "detect_pulses",
    "estimate_mesh_frequency",
    "estimate_mesh_order",
    "estimate_shaft_speed",
    "track_shaft_angle",
    "angular_resample",
    "time_synchronous_average",
    "regular_signal",
    "residual_signal",
    "difference_signal",
    "order_amplitudes",
]


# --------------------------------------------------------------------------------------------
# result objects


@dataclass(frozen=True)
class SpeedEstimate:
    """Shaft speed estimated from the signal.

    Attributes
    ----------
    shaft_hz : float
        Mean shaft speed [Hz].
    mesh_hz : float
        Mesh frequency [Hz] (``teeth * shaft_hz``).
    teeth : int
        Number of teeth of the gear on the shaft (the mesh order).
    method : str
        ``"spectrum"`` (peak and sideband search) or ``"mesh-tracking"`` (phase of the mesh
        harmonic).
    time, angle : ndarray or None
        For mesh tracking, the shaft angle [rad] against time [s].
    """

    shaft_hz: float
    mesh_hz: float
    teeth: int
    method: str
    time: np.ndarray | None = field(default=None, repr=False)
    angle: np.ndarray | None = field(default=None, repr=False)


@dataclass(frozen=True)
class TSAResult:
    """A time-synchronous average and the revolutions it was made from.

    Attributes
    ----------
    average : ndarray, shape (points_per_rev,)
        The averaged revolution, sampled at shaft angles ``2 pi i / points_per_rev``.
    revolutions : ndarray, shape (n_revolutions, points_per_rev)
        The angularly resampled revolutions.
    points_per_rev : int
        Samples per revolution.
    shaft_hz : float
        Mean shaft speed over the averaged revolutions [Hz].
    fs : float
        Sampling rate of the original signal [Hz].
    source : str
        Where the shaft angle came from: ``"tacho"``, ``"pulses"``, ``"nominal"`` or
        ``"mesh-tracking"``.
    start_times : ndarray
        Start time of each revolution [s].
    """

    average: np.ndarray
    revolutions: np.ndarray = field(repr=False)
    points_per_rev: int
    shaft_hz: float
    fs: float
    source: str
    start_times: np.ndarray = field(repr=False)

    @property
    def n_revolutions(self) -> int:
        """Number of revolutions averaged."""
        return int(self.revolutions.shape[0])

    @property
    def angle(self) -> np.ndarray:
        """Shaft angle of each point of the average [rad]."""
        return 2 * np.pi * np.arange(self.points_per_rev) / self.points_per_rev

    @property
    def time(self) -> np.ndarray:
        """Time of each point of the average at the mean speed [s]."""
        return self.angle / (2 * np.pi * self.shaft_hz)

    def order_spectrum(self) -> tuple[np.ndarray, np.ndarray]:
        """Orders and peak amplitudes of the averaged revolution (see :func:`order_amplitudes`)."""
        return order_amplitudes(self.average)

    def to_xarray(self) -> Any:
        """The average as an ``xarray.DataArray`` over shaft angle [rad]."""
        import xarray as xr

        return xr.DataArray(
            self.average,
            dims=("angle",),
            coords={"angle": self.angle},
            name="tsa",
            attrs={
                "shaft_hz": self.shaft_hz,
                "n_revolutions": self.n_revolutions,
                "source": self.source,
                "angle_units": "rad",
            },
        )


# --------------------------------------------------------------------------------------------
# pulses and speed


def detect_pulses(
    tacho: Any,
    fs: float,
    *,
    threshold: float | None = None,
    hysteresis: float = 0.1,
    edge: str = "rising",
) -> np.ndarray:
    """Times of the tachometer pulses [s], interpolated between samples.

    Parameters
    ----------
    tacho : array_like
        Tachometer signal (one channel).
    fs : float
        Sampling rate [Hz].
    threshold : float, optional
        Crossing level, in the units of ``tacho``. Default: halfway between the 1st and 99th
        percentiles.
    hysteresis : float
        Fraction of the signal's range the signal must fall back below the threshold before the
        next crossing counts, in [0, 0.5).
    edge : {"rising", "falling"}
        Which edge marks a pulse.

    Returns
    -------
    ndarray
        Pulse times [s], strictly increasing, linearly interpolated at the threshold crossing.
    """
    x = as_signal(tacho, "tacho", 3)
    fs = check_fs(fs)
    hysteresis = check_range("hysteresis", hysteresis, 0.0, 0.5, low_inclusive=True)
    if edge not in ("rising", "falling"):
        raise ParameterError("edge", edge, "'rising' or 'falling'")
    if edge == "falling":
        x = -x
        threshold = None if threshold is None else -float(threshold)
    lo, hi = np.percentile(x, [1, 99])
    if hi - lo <= 0:
        raise ParameterError("tacho", "a constant signal", "a pulse train")
    th = 0.5 * (lo + hi) if threshold is None else float(threshold)
    above = x >= th
    idx = np.flatnonzero(~above[:-1] & above[1:]) + 1  # first sample at or above threshold
    if hysteresis > 0 and idx.size > 1:
        # a crossing counts only if the signal fell below th - h*range since the previous one
        low_mark = x < th - hysteresis * (hi - lo)
        cum_low = np.concatenate(([0], np.cumsum(low_mark)))
        keep = [0]
        for j in range(1, idx.size):
            if cum_low[idx[j]] - cum_low[idx[keep[-1]]] > 0:
                keep.append(j)
        idx = idx[keep]
    x0, x1 = x[idx - 1], x[idx]
    frac = (th - x0) / (x1 - x0)
    return (idx - 1 + frac) / fs


def _welch_amplitude(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    n = x.size
    nperseg = int(min(n, 2 ** math.ceil(math.log2(max(n / 4, 256)))))
    f, p = sps.welch(x - x.mean(), fs, nperseg=nperseg)
    return f, np.sqrt(p)


def _peak_near(f: np.ndarray, a: np.ndarray, fc: float, tol: float) -> float:
    i0 = np.searchsorted(f, fc - tol)
    i1 = np.searchsorted(f, fc + tol, side="right")
    return float(a[i0:i1].max()) if i1 > i0 else 0.0


def estimate_mesh_frequency(
    x: Any,
    fs: float,
    *,
    search_hz: tuple[float, float] | None = None,
    harmonics: int = 3,
) -> float:
    """Mesh frequency [Hz] from the spectrum: the fundamental of the strongest harmonic series.

    Candidates are the ten strongest peaks of the Welch spectrum and their sub-harmonics (1/2, 1/3,
    1/4); each is scored by the mean log level, above the median, of its first ``harmonics``
    harmonics (harmonics beyond Nyquist score zero), so that a harmonic series beats an isolated
    line and a fundamental beats its sub-harmonics.

    Parameters
    ----------
    x : array_like
        Vibration signal.
    fs : float
        Sampling rate [Hz].
    search_hz : (float, float), optional
        Only fundamentals within this band [Hz] are considered.
    harmonics : int
        Number of harmonics scored, >= 1.
    """
    x = as_signal(x)
    fs = check_fs(fs)
    harmonics = check_integer("harmonics", harmonics, 1, 20)
    f, a = _welch_amplitude(x, fs)
    df = f[1] - f[0]
    floor = np.median(a[1:]) + np.finfo(float).tiny
    lo, hi = (20 * df, fs / 2) if search_hz is None else (float(search_hz[0]), float(search_hz[1]))
    if not lo < hi:
        raise ParameterError("search_hz", search_hz, "an increasing pair (low, high) [Hz]")
    peaks, _ = sps.find_peaks(a, distance=5)
    if peaks.size == 0:
        raise ParameterError("signal", "a signal without spectral peaks", "a gear signal")
    top = peaks[np.argsort(a[peaks])[::-1][:10]]
    best_score, best_f = -np.inf, math.nan
    for p in top:
        for h in range(1, 5):
            fc = f[p] / h
            if not lo <= fc <= hi or fc < 20 * df:
                continue
            score = 0.0
            for k in range(1, harmonics + 1):
                if k * fc < fs / 2:
                    score += math.log(max(_peak_near(f, a, k * fc, 2 * df * k), floor) / floor)
            score /= harmonics
            if score > best_score:
                best_score, best_f = score, fc
    if not math.isfinite(best_f):
        if search_hz is None:  # the whole band was searched: the record resolves no mesh line
            raise ParameterError(
                "signal",
                f"{x.size} samples ({x.size / fs:.3g} s)",
                f"a record that resolves a mesh line (frequency steps of {df:.3g} Hz here): a "
                "longer one, or the shaft speed given",
            )
        raise ParameterError("search_hz", search_hz, "a band that contains a spectral peak")
    # refine on the fundamental's peak: parabola through the log levels of three bins
    i = int(np.argmax(a[(f >= best_f - 2 * df) & (f <= best_f + 2 * df)]))
    i += int(np.searchsorted(f, best_f - 2 * df))
    if 0 < i < a.size - 1:
        y0, y1, y2 = np.log(a[i - 1 : i + 2] + floor)
        denom = y0 - 2 * y1 + y2
        delta = 0.5 * (y0 - y2) / denom if denom != 0 else 0.0
        return float(f[i] + np.clip(delta, -0.5, 0.5) * df)
    return float(f[i])


def estimate_mesh_order(
    x: Any,
    fs: float,
    mesh_hz: float,
    *,
    teeth_range: tuple[int, int] = (8, 200),
    sidebands: int = 6,
) -> int:
    """Number of teeth (mesh order) that best explains the sidebands around the mesh harmonics.

    For each integer candidate ``T``, the shaft frequency would be ``mesh_hz / T``; the candidate
    is scored by the mean log level (above the median) of the spectrum at
    ``h mesh_hz +- n mesh_hz / T`` for ``h = 1, 2`` and ``n = 1 .. sidebands``. The mesh
    frequency is an integer order of the shaft that carries the gear, which is what makes the
    search discrete; a multiple ``k T`` meets the true sidebands only at every k-th position and
    scores lower, provided the signal has several sideband families (a local fault gives many;
    with only +- 1 .. 3 families, ``2 T`` can tie). Give several channels of the same gearbox,
    shape (n_samples, n_channels), to sum their scores.

    Parameters
    ----------
    x : array_like
        Vibration signal, one channel or (n_samples, n_channels).
    fs : float
        Sampling rate [Hz].
    mesh_hz : float
        Mesh frequency [Hz], e.g. from :func:`estimate_mesh_frequency`.
    teeth_range : (int, int)
        Candidates, inclusive.
    sidebands : int
        Sideband families scored on each side.
    """
    arr = np.asarray(x, dtype=float)
    columns = [arr] if arr.ndim == 1 else [arr[:, j] for j in range(arr.shape[1])]
    fs = check_fs(fs)
    mesh_hz = check_range("mesh_hz", mesh_hz, 0.0, fs / 2, unit="Hz")
    t_lo = check_integer("teeth_range[0]", teeth_range[0], 1)
    t_hi = check_integer("teeth_range[1]", teeth_range[1], t_lo)
    sidebands = check_integer("sidebands", sidebands, 1, 50)
    total: dict[int, float] = {}
    for col in columns:
        col = as_signal(col, "x")
        if np.ptp(col) == 0:
            raise ParameterError("x", "a constant signal", "a signal with a mesh line to score")
        f, a = _welch_amplitude(col, fs)
        df = f[1] - f[0]
        floor = np.median(a[1:]) + np.finfo(float).tiny
        for t in range(t_lo, t_hi + 1):
            fr = mesh_hz / t
            if fr < 3 * df:
                break
            levels = [
                _peak_near(f, a, h * mesh_hz + n * fr, 1.5 * df)
                for h in (1, 2)
                for n in range(-sidebands, sidebands + 1)
                if n != 0 and 0 < h * mesh_hz + n * fr < fs / 2
            ]
            if levels:
                score = float(np.mean(np.log(np.maximum(levels, floor) / floor)))
                total[t] = total.get(t, 0.0) + score
    if not total:
        raise ParameterError(
            "teeth_range", teeth_range, "candidates whose shaft frequency the spectrum resolves"
        )
    return max(total, key=lambda t: total[t])


def track_shaft_angle(
    x: Any,
    fs: float,
    *,
    teeth: int,
    mesh_hz: float,
    bandwidth_hz: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Shaft angle against time from the phase of the mesh harmonic [3]_.

    The mesh component is isolated by an ideal band-pass filter in the frequency domain (the
    positive-frequency half, so that the result is the analytic signal); its unwrapped phase
    advances by ``2 pi teeth`` per revolution, so the shaft angle is phase / teeth. The first and
    last revolution, where the circular filter rings, are dropped.

    Parameters
    ----------
    x : array_like
        Vibration signal.
    fs : float
        Sampling rate [Hz].
    teeth : int
        Teeth of the gear whose mesh is tracked.
    mesh_hz : float
        Approximate mesh frequency [Hz].
    bandwidth_hz : float, optional
        Full width of the band-pass filter [Hz]; default: the shaft frequency, so that the first
        sidebands at +- f_r fall on the band's edges.

    Returns
    -------
    time : ndarray
        Sample times [s].
    angle : ndarray
        Non-decreasing shaft angle [rad] at those times.
    """
    x = as_signal(x, min_length=16)
    fs = check_fs(fs)
    teeth = check_teeth(teeth)
    mesh_hz = check_range("mesh_hz", mesh_hz, 0.0, fs / 2, unit="Hz")
    shaft = mesh_hz / teeth
    bw = shaft if bandwidth_hz is None else check_range("bandwidth_hz", bandwidth_hz, 0.0, mesh_hz)
    n = x.size
    spec = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(n, 1 / fs)
    band = np.abs(f - mesh_hz) <= bw / 2
    if band.sum() < 1:
        if bandwidth_hz is None:  # the band is one shaft order: the tooth count sets it
            raise ParameterError(
                "teeth",
                teeth,
                f"a tooth count whose shaft speed ({shaft:.3g} Hz from the mesh line at "
                f"{mesh_hz:.5g} Hz) the record resolves ({fs / n:.3g} Hz): at most "
                f"{int(mesh_hz / (fs / n))}",
            )
        raise ParameterError("bandwidth_hz", bw, f"a band wider than the resolution {fs / n:g} Hz")
    full = np.zeros(n, dtype=complex)
    full[: f.size][band] = 2 * spec[band]
    z = np.fft.ifft(full)
    phase = np.unwrap(np.angle(z))
    angle = np.maximum.accumulate(phase / teeth)
    trim = int(round(fs / shaft))
    if n <= 3 * trim:
        raise ParameterError("signal", f"{n / fs:g} s", "at least three shaft revolutions")
    sl = slice(trim, n - trim)
    return np.arange(n)[sl] / fs, angle[sl] - angle[trim]


def estimate_shaft_speed(
    x: Any,
    fs: float,
    *,
    teeth: int | None = None,
    shaft_hz: float | None = None,
    search_hz: tuple[float, float] | None = None,
    track: bool = True,
    teeth_range: tuple[int, int] = (8, 200),
) -> SpeedEstimate:
    """Shaft speed from the signal itself, by finding and tracking the mesh frequency.

    Parameters
    ----------
    x : array_like
        Vibration signal.
    fs : float
        Sampling rate [Hz].
    teeth : int, optional
        Teeth of the gear on the shaft; estimated by :func:`estimate_mesh_order` when omitted.
    shaft_hz : float, optional
        Approximate shaft speed [Hz]: the mesh is then sought within +- 10 % of
        ``teeth * shaft_hz``.
    search_hz : (float, float), optional
        Band for the mesh fundamental [Hz] (ignored when ``shaft_hz`` is given with ``teeth``).
    track : bool
        Also track the shaft angle from the mesh phase (:func:`track_shaft_angle`).
    teeth_range : (int, int)
        Candidates for the tooth count when ``teeth`` is omitted.
    """
    x = as_signal(x)
    fs = check_fs(fs)
    if teeth is not None:
        teeth = check_teeth(teeth)
    if shaft_hz is not None and teeth is not None:
        guess = teeth * check_range("shaft_hz", shaft_hz, 0.0, fs / 2, unit="Hz")
        search_hz = (0.9 * guess, min(1.1 * guess, fs / 2))
    mesh_hz = estimate_mesh_frequency(x, fs, search_hz=search_hz)
    if teeth is None:
        teeth = estimate_mesh_order(x, fs, mesh_hz, teeth_range=teeth_range)
    if not track:
        return SpeedEstimate(mesh_hz / teeth, mesh_hz, teeth, "spectrum")
    t, ang = track_shaft_angle(x, fs, teeth=teeth, mesh_hz=mesh_hz)
    shaft = float((ang[-1] - ang[0]) / (t[-1] - t[0]) / (2 * np.pi))
    return SpeedEstimate(shaft, shaft * teeth, teeth, "mesh-tracking", t, ang)


# --------------------------------------------------------------------------------------------
# resampling and averaging


#: Band-limited upsampling before the angular resampling's interpolation, and the samples at
#: each end of the signal whose revolutions are then left out.
UPSAMPLE, EDGE = 4, 1024
#: Band kept by the upsampling, as a fraction of the sampling rate: above 0.45 fs lies the
#: transition band of a measurement system's anti-aliasing filter, where content from above
#: fs / 2 has folded (not synchronous with the shaft, it leaks into the average as 1/N).
BAND = 0.45


def _upsample(x: np.ndarray, factor: int, band: float = BAND) -> np.ndarray:
    """``x`` at ``factor`` times its rate by zero-padding its FFT (band-limited and periodic:
    exact on the samples, ringing only near the ends, where the wrap joins them), without its
    content above ``band`` times the sampling rate."""
    from scipy import fft as sfft

    n = x.size
    spec = sfft.rfft(x)
    spec[np.arange(spec.size) > band * n] = 0.0
    big = np.zeros(n * factor // 2 + 1, dtype=complex)
    big[: spec.size] = spec
    if n % 2 == 0:  # the Nyquist bin of an even length stands for +fs/2 and -fs/2
        big[n // 2] *= 0.5
    return sfft.irfft(big, n * factor) * factor


def _default_points(fs: float, shaft_hz: float) -> int:
    return int(2 ** math.ceil(math.log2(max(fs / shaft_hz, 16))))


#: Largest spread (standard deviation / mean) of a tacho's pulse intervals: a real tacho at a
#: speed that wanders by a few per cent stays far below; noise crossing the threshold does not.
MAX_PULSE_SPREAD = 0.25

#: Largest memory the angular resampling may take [bytes]; a larger request is refused up front
#: with the memory it would need.
MAX_RESAMPLE_BYTES = 4 * 2**30
#: Arrays of n_revolutions x points_per_rev floats the resampling holds at once.
_RESAMPLE_ARRAYS = 4


def angular_resample(
    x: Any,
    fs: float,
    knot_times: Any,
    knot_angles: Any,
    points_per_rev: int,
    *,
    interpolation: str = "cubic",
    upsample: int = UPSAMPLE,
    edge: int = EDGE,
) -> tuple[np.ndarray, np.ndarray]:
    """Resample a signal onto a fixed number of points per shaft revolution.

    The shaft angle between the knots is interpolated linearly in time (constant speed between
    pulses, as in MATLAB's ``tsa``); the signal is then interpolated at the times of the target
    angles, all revolutions at once.

    Parameters
    ----------
    x : array_like
        Signal sampled at ``fs``.
    fs : float
        Sampling rate [Hz].
    knot_times : array_like
        Increasing times [s] at which the shaft angle is known.
    knot_angles : array_like
        Non-decreasing shaft angles [rad] at the knots.
    points_per_rev : int
        Samples per revolution of the output, >= 4.
    interpolation : {"cubic", "linear"}
        Interpolation of the signal between its (upsampled) samples: cubic B-spline (the
        default) or linear. A signal with strong content towards fs / 2 (a gear acceleration)
        is interpolated with an error that depends on where the target falls between samples;
        when the samples per revolution are not an integer, that error changes from tooth to
        tooth and averages into false sidebands. For the healthy reference pair's pinion
        acceleration at 51.2 kHz (1706.7 samples per revolution; its first mesh harmonic 65 dB
        below its largest), over 1 s, the sidebands around the first mesh harmonic reach -4 dB
        of it with linear interpolation, -37 dB with the cubic spline alone, and -72 dB with the
        cubic spline after the default 4x band-limited upsampling, which keeps 0 .. 0.45 fs
        (-78 dB over 2 s); a 1.5 mm crack's are at -48 dB.
    upsample : int
        Band-limited upsampling before the interpolation (zero-padded FFT, keeping
        0 .. 0.45 fs: above it lies a measurement system's transition band, where content from
        beyond fs / 2 has folded), in [1, 64] (default 4; 1: none, and the whole band).
    edge : int
        With ``upsample`` > 1, revolutions within ``edge`` samples of either end of the signal
        are left out (default 1024), where the FFT's periodic wrap rings; all are kept if none
        would remain.

    Returns
    -------
    revolutions : ndarray, shape (n_revolutions, points_per_rev)
        Every complete revolution covered by the knots and the signal.
    start_times : ndarray, shape (n_revolutions,)
        Start time of each revolution [s].
    """
    x = as_signal(x)
    fs = check_fs(fs)
    p = check_integer("points_per_rev", points_per_rev, 4)
    up = check_integer("upsample", upsample, 1, 64)
    edge = check_integer("edge", edge, 0)
    if interpolation not in ("linear", "cubic"):
        raise ParameterError("interpolation", interpolation, "'linear' or 'cubic'")
    tk = np.asarray(knot_times, dtype=float)
    ak = np.asarray(knot_angles, dtype=float)
    if tk.ndim != 1 or tk.shape != ak.shape or tk.size < 2:
        allowed = "two or more knots, as many as knot_angles"
        raise ParameterError("knot_times", f"shape {tk.shape}", allowed)
    if np.any(np.diff(tk) <= 0) or np.any(np.diff(ak) < 0):
        raise ParameterError("knot_times", "non-monotonic knots", "increasing times and angles")
    t_end = (x.size - 1) / fs
    two_pi = 2 * np.pi

    def revolutions(margin: float) -> tuple[int, int]:
        # the knots' angle range within the signal's duration (less a margin at each end)
        a_start = float(np.interp(max(tk[0], margin), tk, ak))
        a_stop = float(np.interp(min(tk[-1], t_end - margin), tk, ak))
        # a revolution is complete when its last point, 1/p short of the next one, is covered
        return math.ceil(a_start / two_pi - 1e-9), math.floor(a_stop / two_pi + 1.0 / p + 1e-9)

    r0, r1 = revolutions(edge / fs if up > 1 else 0.0)
    if r1 - r0 < 1:
        r0, r1 = revolutions(0.0)
    n_rev = r1 - r0
    if n_rev < 1:
        raise ParameterError("signal", f"{x.size / fs:g} s", "at least one complete revolution")
    need = _RESAMPLE_ARRAYS * 8 * n_rev * p
    if need > MAX_RESAMPLE_BYTES:
        most = MAX_RESAMPLE_BYTES // (_RESAMPLE_ARRAYS * 8 * n_rev)
        raise ParameterError(
            "points_per_rev",
            p,
            f"at most {most} for {n_rev} revolutions: {p} would need {need / 2**30:.3g} GiB "
            f"(the limit is {MAX_RESAMPLE_BYTES / 2**30:g} GiB)",
        )
    target = two_pi * (r0 + np.arange(n_rev * p) / p)
    times = np.interp(target, ak, tk)
    if up > 1:
        x = _upsample(x, up)
    pos = np.clip(times * fs * up, 0.0, x.size - 1)
    if interpolation == "linear":
        values = np.interp(pos, np.arange(x.size, dtype=float), x)
    else:
        values = ndimage.map_coordinates(x, pos[np.newaxis, :], order=3, mode="nearest")
    return values.reshape(n_rev, p), times[::p]


def time_synchronous_average(
    x: Any,
    fs: float,
    *,
    shaft_hz: float | None = None,
    pulse_times: Any = None,
    tacho: Any = None,
    pulses_per_rev: int = 1,
    teeth: int | None = None,
    points_per_rev: int | None = None,
    interpolation: str = "cubic",
    upsample: int = UPSAMPLE,
    tacho_threshold: float | None = None,
    track_speed: bool = False,
) -> TSAResult:
    """Time-synchronous average of a gear vibration signal [1]_, [2]_.

    Give exactly one source of the shaft angle, or none (then the speed is found from the mesh
    frequency, which needs ``teeth``):

    - ``tacho``: a tachometer signal sampled with ``x``; pulses by :func:`detect_pulses`;
    - ``pulse_times``: pulse times [s];
    - ``shaft_hz``: a constant nominal speed [Hz] (with ``track_speed=True`` only a guess that
      guides the mesh tracking).

    Parameters
    ----------
    x : array_like
        Vibration signal.
    fs : float
        Sampling rate [Hz].
    shaft_hz : float, optional
        Shaft speed [Hz].
    pulse_times : array_like, optional
        Tachometer pulse times [s], strictly increasing.
    tacho : array_like, optional
        Tachometer signal, same length as ``x``.
    pulses_per_rev : int
        Tachometer pulses per shaft revolution.
    teeth : int, optional
        Tooth count of the gear on the shaft, needed for mesh tracking.
    points_per_rev : int, optional
        Samples per averaged revolution; default the power of two at or above ``fs / shaft_hz``,
        so that no bandwidth is lost.
    interpolation : {"cubic", "linear"}
        Interpolation of the signal at the resampling times (see :func:`angular_resample`).
    upsample : int
        Band-limited upsampling before it (see :func:`angular_resample`; default 4).
    tacho_threshold : float, optional
        Threshold for the pulse detection, in the units of ``tacho`` (see
        :func:`detect_pulses`; default: halfway between its 1st and 99th percentiles).
    track_speed : bool
        Estimate the speed from the mesh phase even when ``shaft_hz`` is given.

    Returns
    -------
    TSAResult
    """
    x = as_signal(x, min_length=8)
    fs = check_fs(fs)
    ppr = check_integer("pulses_per_rev", pulses_per_rev, 1)
    given = [name for name, v in (("tacho", tacho), ("pulse_times", pulse_times)) if v is not None]
    if shaft_hz is not None and not track_speed:
        given.append("shaft_hz")
    if len(given) > 1:
        raise ParameterError(
            "/".join(given), "several speed sources", "one of tacho, pulse_times, shaft_hz"
        )
    if tacho is not None:
        tach = as_signal(tacho, "tacho", 3)
        if tach.size != x.size:
            raise ParameterError("tacho", f"{tach.size} samples", f"{x.size} samples, like signal")
        pulse_times = detect_pulses(tach, fs, threshold=tacho_threshold)
        source = "tacho"
        gaps = np.diff(pulse_times)
        if gaps.size >= 4:
            spread = float(np.std(gaps) / np.mean(gaps))
            if spread > MAX_PULSE_SPREAD:
                raise ParameterError(
                    "tacho",
                    f"{pulse_times.size} crossings whose intervals vary by {spread:.0%}",
                    "a pulse train of a tachometer (its intervals within "
                    f"{MAX_PULSE_SPREAD:.0%} of each other; is it the right channel?)",
                )
    elif pulse_times is not None:
        source = "pulses"
    elif shaft_hz is not None and not track_speed:
        source = "nominal"
    else:
        source = "mesh-tracking"

    if pulse_times is not None:
        try:
            tk = np.asarray(pulse_times, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ParameterError("pulse_times", pulse_times, "pulse times [s], numbers") from None
        if not np.all(np.isfinite(tk)):
            raise ParameterError("pulse_times", "NaN or inf", "finite pulse times [s]")
        if tk.size < ppr + 1:
            raise ParameterError(
                "pulse_times", f"{tk.size} pulses", f"at least {ppr + 1} (one revolution)"
            )
        if np.any(np.diff(tk) <= 0) or not np.all(np.isfinite(tk)):
            raise ParameterError("pulse_times", "non-increasing times", "strictly increasing [s]")
        # angle zero at the first pulse
        ak = 2 * np.pi * np.arange(tk.size) / ppr
        speed = (tk.size - 1) / ppr / (tk[-1] - tk[0])
    elif source == "nominal":
        speed = check_range("shaft_hz", shaft_hz, 0.0, fs / 2, unit="Hz")
        tk = np.array([0.0, (x.size - 1) / fs])
        ak = 2 * np.pi * speed * tk
    else:
        if teeth is None:
            raise ParameterError(
                "teeth",
                None,
                "a tooth count (needed to find the speed when no tacho, "
                "pulse_times or shaft_hz is given)",
            )
        est = estimate_shaft_speed(x, fs, teeth=teeth, shaft_hz=shaft_hz)
        assert est.time is not None and est.angle is not None
        tk, ak, speed = est.time, est.angle, est.shaft_hz
    if points_per_rev is None:
        points_per_rev = _default_points(fs, speed)
    revs, starts = angular_resample(
        x, fs, tk, ak, points_per_rev, interpolation=interpolation, upsample=upsample
    )
    if source != "nominal" and starts.size > 1:
        period = float(np.mean(np.diff(starts)))
        speed = 1.0 / period if period > 0 else speed
    return TSAResult(
        average=revs.mean(axis=0),
        revolutions=revs,
        points_per_rev=int(points_per_rev),
        shaft_hz=float(speed),
        fs=fs,
        source=source,
        start_times=starts,
    )


# --------------------------------------------------------------------------------------------
# order-domain filtering of the average


def _average_of(tsa: TSAResult | Any) -> np.ndarray:
    if isinstance(tsa, TSAResult):
        return tsa.average
    return as_signal(tsa, "tsa", 4)


def order_amplitudes(tsa: TSAResult | Any) -> tuple[np.ndarray, np.ndarray]:
    """Orders and peak amplitudes of one averaged revolution.

    With ``P`` points per revolution, bin ``k`` of the FFT is shaft order ``k`` exactly; a
    component ``A cos(k theta + phi)`` has amplitude ``A``: ``A_k = 2 |X_k| / P`` for
    ``0 < k < P/2`` and ``|X_0| / P`` for the mean.

    Parameters
    ----------
    tsa : TSAResult or array_like
        The averaged revolution, ``P`` points.

    Returns
    -------
    orders : ndarray
        Shaft orders 0 .. P // 2.
    amplitudes : ndarray
        Peak amplitude at each order, in the units of the average.
    """
    a = _average_of(tsa)
    spec = np.abs(np.fft.rfft(a)) / a.size
    spec[1:] *= 2
    if a.size % 2 == 0:
        spec[-1] /= 2
    return np.arange(spec.size, dtype=float), spec


def _orders_mask(
    n_bins: int, teeth: int, *, mesh: bool, shaft_harmonics: int, sidebands: int, dc: bool
) -> np.ndarray:
    mask = np.zeros(n_bins, dtype=bool)
    if dc:
        mask[0] = True
    if shaft_harmonics:
        mask[1 : min(shaft_harmonics, n_bins - 1) + 1] = True
    k = np.arange(teeth, n_bins, teeth)
    if mesh:
        mask[k] = True
    for n in range(1, sidebands + 1):
        for s in (k - n, k + n):
            s = s[(s > 0) & (s < n_bins)]
            mask[s] = True
    return mask


def _keep_or_remove(a: np.ndarray, mask: np.ndarray, keep: bool) -> np.ndarray:
    spec = np.fft.rfft(a)
    spec = np.where(mask, spec, 0) if keep else np.where(mask, 0, spec)
    return np.fft.irfft(spec, n=a.size)


def regular_signal(tsa: TSAResult | Any, teeth: int, *, sidebands: int = 0) -> np.ndarray:
    """Regular signal: the mesh harmonics ``k * teeth`` (k >= 1) of the average, nothing else.

    As MATLAB's ``tsaregular`` with ``orderList = teeth``: the averaged revolution filtered to keep
    only the mesh order and its harmonics; ``sidebands > 0`` also keeps the sidebands
    ``k * teeth +- n``, n = 1 .. sidebands, i.e. the "regular meshing components" of Lebold et
    al. (2000) [4]_.

    Parameters
    ----------
    tsa : TSAResult or array_like
        The averaged revolution.
    teeth : int
        Mesh order (teeth of the gear on the averaged shaft).
    sidebands : int
        Sideband families kept with each harmonic.
    """
    a = _average_of(tsa)
    teeth = check_teeth(teeth)
    sidebands = check_integer("sidebands", sidebands, 0)
    mask = _orders_mask(
        a.size // 2 + 1, teeth, mesh=True, shaft_harmonics=0, sidebands=sidebands, dc=False
    )
    return _keep_or_remove(a, mask, keep=True)


def residual_signal(tsa: TSAResult | Any, teeth: int, *, shaft_harmonics: int = 3) -> np.ndarray:
    """Residual signal: the average without its mean, shaft orders and mesh harmonics.

    Lebold et al. (2000) [4]_: "the synchronous averaged signal with the shaft frequency and its
    harmonics and the primary meshing frequency and its harmonics removed" (MATLAB
    ``tsaresidual``). Removed orders: 0, 1 .. ``shaft_harmonics``, and ``k * teeth``.

    Parameters
    ----------
    tsa : TSAResult or array_like
        The averaged revolution.
    teeth : int
        Mesh order.
    shaft_harmonics : int
        Number of shaft orders removed (1, 2, .. shaft_harmonics); 0 removes none.
    """
    a = _average_of(tsa)
    teeth = check_teeth(teeth)
    shaft_harmonics = check_integer("shaft_harmonics", shaft_harmonics, 0)
    mask = _orders_mask(
        a.size // 2 + 1, teeth, mesh=True, shaft_harmonics=shaft_harmonics, sidebands=0, dc=True
    )
    return _keep_or_remove(a, mask, keep=False)


def difference_signal(
    tsa: TSAResult | Any, teeth: int, *, shaft_harmonics: int = 3, sidebands: int = 1
) -> np.ndarray:
    """Difference signal: the residual without the first-order sidebands of the mesh harmonics.

    Lebold et al. (2000) [4]_ and Zakrajsek (1993): the average with the "regular meshing
    components" (shaft orders, mesh harmonics and their first-order sidebands) removed; MATLAB's
    ``tsadifference`` with ``NumSidebands = 1``. Removed orders: 0, 1 .. ``shaft_harmonics``,
    ``k * teeth`` and ``k * teeth +- n`` for n = 1 .. ``sidebands``.

    Parameters
    ----------
    tsa : TSAResult or array_like
        The averaged revolution.
    teeth : int
        Mesh order (teeth of the gear on the averaged shaft).
    shaft_harmonics : int
        Number of shaft orders removed (1, 2, .. shaft_harmonics); 0 removes none.
    sidebands : int
        Sideband families removed on each side of every mesh harmonic.
    """
    a = _average_of(tsa)
    teeth = check_teeth(teeth)
    shaft_harmonics = check_integer("shaft_harmonics", shaft_harmonics, 0)
    sidebands = check_integer("sidebands", sidebands, 0)
    mask = _orders_mask(
        a.size // 2 + 1,
        teeth,
        mesh=True,
        shaft_harmonics=shaft_harmonics,
        sidebands=sidebands,
        dc=True,
    )
    return _keep_or_remove(a, mask, keep=False)
