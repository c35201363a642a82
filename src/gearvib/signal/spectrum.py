"""Spectra for gear diagnosis: windowed FFT, Welch PSD, order, envelope spectra, sideband table.

Amplitude spectra are single-sided and scaled to the peak amplitude: a sinusoid
``A cos(2 pi f t)`` that falls on a bin shows ``A`` (the window's coherent gain is divided out).
Use ``window="flattop"`` when the amplitude of lines between bins matters.

References
----------
.. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley, 2nd ed., 2021, ch. 3
   (spectra, envelope analysis) and 5 (gear diagnostics). https://doi.org/10.1002/9781119477631
.. [2] P. D. Welch, "The use of fast Fourier transform for the estimation of power spectra",
   IEEE Trans. Audio Electroacoustics 15(2), 70-73, 1967. https://doi.org/10.1109/TAU.1967.1161901
.. [3] M. Lebold et al., "Review of vibration analysis methods for gearbox diagnostics and
   prognostics", Proc. 54th MFPT Meeting, 2000, pp. 623-634.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
import pandas as pd
from scipy import fft as sfft
from scipy import signal as sps

from ..errors import ParameterError, check_integer, check_range
from ._validate import as_signal, check_fs, check_teeth
from .tsa import TSAResult, order_amplitudes

__all__ = [
    "amplitude_spectrum",
    "welch_psd",
    "order_spectrum",
    "band_envelope",
    "envelope_spectrum",
    "sideband_table",
    "tsa_sideband_table",
]


def _window(name: str, n: int) -> np.ndarray:
    try:
        return _cached_window(name, n)
    except (ValueError, TypeError):
        allowed = "a scipy.signal window name ('hann', 'flattop', ...)"
        raise ParameterError("window", name, allowed) from None


@functools.lru_cache(maxsize=8)
def _cached_window(name: str, n: int) -> np.ndarray:
    """The window, computed once per name and length (the channels of a record share it);
    read-only, as it is shared."""
    w = sps.get_window(name, n, fftbins=True)
    w.setflags(write=False)
    return w


def amplitude_spectrum(
    x: Any, fs: float, *, window: str = "hann", nfft: int | None = None, detrend: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided peak-amplitude spectrum of a windowed signal.

    ``A(f_k) = c |sum_n w_n x_n exp(-2 pi i k n / N)| / sum_n w_n`` with ``c = 2`` except at DC
    and Nyquist (``c = 1``), so that a sinusoid on a bin reads its amplitude [1]_.

    Parameters
    ----------
    x : array_like
        Signal.
    fs : float
        Sampling rate [Hz].
    window : str
        Window name for :func:`scipy.signal.get_window` ("boxcar" for none).
    nfft : int, optional
        FFT length (zero padding); default the signal length.
    detrend : bool
        Remove the mean first.

    Returns
    -------
    frequency : ndarray
        [Hz].
    amplitude : ndarray
        Peak amplitude, in the signal's unit.
    """
    x = as_signal(x)
    fs = check_fs(fs)
    n = x.size
    nfft = n if nfft is None else check_integer("nfft", nfft, n)
    w = _window(window, n)
    xx = x - x.mean() if detrend else x
    amp = np.abs(sfft.rfft(xx * w, n=nfft)) / w.sum()
    amp[1:] *= 2
    if nfft % 2 == 0:
        amp[-1] /= 2
    return np.fft.rfftfreq(nfft, 1 / fs), amp


def welch_psd(
    x: Any,
    fs: float,
    *,
    nperseg: int | None = None,
    window: str = "hann",
    overlap: float = 0.5,
    scaling: str = "density",
) -> tuple[np.ndarray, np.ndarray]:
    """Welch-averaged power spectrum [2]_ (a thin, checked wrapper of :func:`scipy.signal.welch`).

    Parameters
    ----------
    x : array_like
        Signal.
    fs : float
        Sampling rate [Hz].
    nperseg : int, optional
        Segment length; default the power of two nearest ``len(x) / 8``, at least 256.
    window : str
        Window name.
    overlap : float
        Fraction of a segment shared with the next, in [0, 1).
    scaling : {"density", "spectrum"}
        PSD [unit^2/Hz] or power spectrum [unit^2] (a sine of amplitude A shows A^2/2).

    Returns
    -------
    frequency : ndarray
        [Hz].
    power : ndarray
    """
    x = as_signal(x)
    fs = check_fs(fs)
    if nperseg is None:
        nperseg = int(min(x.size, 2 ** max(8, round(math.log2(max(x.size / 8, 1))))))
    nperseg = check_integer("nperseg", nperseg, 8, x.size)
    overlap = check_range("overlap", overlap, 0.0, 1.0, low_inclusive=True)
    if scaling not in ("density", "spectrum"):
        raise ParameterError("scaling", scaling, "'density' or 'spectrum'")
    _window(window, nperseg)
    return sps.welch(
        x, fs, window=window, nperseg=nperseg, noverlap=int(overlap * nperseg), scaling=scaling
    )


def order_spectrum(
    revolutions: TSAResult | Any, *, window: str = "hann", average: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Order spectrum of angularly resampled data.

    With ``average=True`` (or a 1-D averaged revolution), the spectrum of the TSA: integer orders,
    exact amplitudes of synchronous components (:func:`gearvib.signal.order_amplitudes`). Otherwise
    the windowed amplitude spectrum of all revolutions end to end, with a resolution of
    ``1 / n_revolutions`` orders, which also shows the non-synchronous components.

    Parameters
    ----------
    revolutions : TSAResult or array_like
        A :class:`TSAResult`, a 2-D array (n_revolutions, points_per_rev) or one revolution.
    window : str
        Window for the multi-revolution spectrum.
    average : bool
        Return the spectrum of the average instead.

    Returns
    -------
    orders : ndarray
        [shaft orders].
    amplitude : ndarray
        Peak amplitude.
    """
    if isinstance(revolutions, TSAResult):
        if average:
            return order_amplitudes(revolutions)
        revs = revolutions.revolutions
    else:
        revs = np.asarray(revolutions, dtype=float)
        if revs.ndim == 1 or average:
            return order_amplitudes(revs if revs.ndim == 1 else revs.mean(axis=0))
    if revs.ndim != 2:
        allowed = "an array (n_revolutions, points_per_rev)"
        raise ParameterError("revolutions", f"shape {revs.shape}", allowed)
    p = revs.shape[1]
    # sampling "rate" p per revolution: frequency axis in orders
    return amplitude_spectrum(revs.ravel(), float(p), window=window)


def band_envelope(x: Any, fs: float, band: tuple[float, float]) -> np.ndarray:
    """Envelope of the signal band-passed to ``band`` [Hz]: |analytic signal| [1]_.

    The band-pass filter is ideal (frequency-domain, zero phase) and keeps only positive
    frequencies (times 2), so the inverse FFT is directly the analytic signal of the band, whose
    modulus is the Hilbert envelope. The signal is treated as periodic (exact for a TSA).

    Parameters
    ----------
    x : array_like
        Signal (one channel).
    fs : float
        Sampling rate [Hz] (the points per revolution for a TSA, then ``band`` is in orders).
    band : (float, float)
        Low and high edges of the pass band [Hz], within [0, fs / 2].

    Returns
    -------
    ndarray
        The envelope, of the length of ``x``, in the signal's unit.
    """
    x = as_signal(x)
    fs = check_fs(fs)
    lo = check_range("band[0]", band[0], 0.0, fs / 2, low_inclusive=True, unit="Hz")
    hi = check_range("band[1]", band[1], lo, fs / 2, high_inclusive=True, unit="Hz")
    n = x.size
    f = np.fft.rfftfreq(n, 1 / fs)
    keep = (f >= lo) & (f <= hi)
    if not keep.any():
        raise ParameterError("band", band, f"a band wider than the resolution {fs / n:g} Hz")
    spec = sfft.rfft(x)
    full = np.zeros(n, dtype=complex)
    full[: f.size][keep] = 2 * spec[keep]
    if keep[0]:
        full[0] = spec[0]
    return np.abs(sfft.ifft(full))


def envelope_spectrum(
    x: Any,
    fs: float,
    *,
    band: tuple[float, float] | None = None,
    center_hz: float | None = None,
    bandwidth_hz: float | None = None,
    window: str = "hann",
    decimate: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of the envelope of a band around a mesh harmonic [1]_.

    Give ``band = (low, high)`` [Hz] or ``center_hz`` (e.g. a mesh harmonic) with
    ``bandwidth_hz`` (full width). The envelope's mean is removed before the spectrum.

    Parameters
    ----------
    x : array_like
        Signal (one channel).
    fs : float
        Sampling rate [Hz].
    band : (float, float), optional
        Low and high edges of the pass band [Hz].
    center_hz : float, optional
        Centre of the band [Hz], with ``bandwidth_hz`` (when ``band`` is not given).
    bandwidth_hz : float, optional
        Full width of the band about ``center_hz`` [Hz].
    window : str
        Window name for the envelope's spectrum (see :func:`amplitude_spectrum`).
    decimate : bool
        Compute the envelope at a reduced rate: the band's bins, shifted to zero frequency,
        inverse-transformed at four times the band's width (the modulus of an analytic
        signal does not change with a frequency shift, and the shorter transform samples the
        same envelope exactly); the spectrum then reaches twice the band's width, where the
        envelope's content is, at a fraction of the cost for a long record.

    Returns
    -------
    frequency : ndarray
        [Hz].
    amplitude : ndarray
        Peak amplitude of the envelope's components.
    """
    fs = check_fs(fs)
    if band is None:
        if center_hz is None or bandwidth_hz is None:
            raise ParameterError("band", None, "band=(low, high) or center_hz with bandwidth_hz")
        c = check_range("center_hz", center_hz, 0.0, fs / 2, unit="Hz")
        bw = check_range("bandwidth_hz", bandwidth_hz, 0.0, fs, unit="Hz")
        band = (max(c - bw / 2, 0.0), min(c + bw / 2, fs / 2))
    if not decimate:
        env = band_envelope(x, fs, band)
        return amplitude_spectrum(env, fs, window=window, detrend=True)
    x = as_signal(x)
    lo = check_range("band[0]", band[0], 0.0, fs / 2, low_inclusive=True, unit="Hz")
    hi = check_range("band[1]", band[1], lo, fs / 2, high_inclusive=True, unit="Hz")
    n = x.size
    idx = np.flatnonzero((np.fft.rfftfreq(n, 1 / fs) >= lo) & (np.fft.rfftfreq(n, 1 / fs) <= hi))
    if idx.size == 0:
        raise ParameterError("band", band, f"a band wider than the resolution {fs / n:g} Hz")
    m = min(sfft.next_fast_len(max(4 * idx.size, 64)), n)
    shifted = np.zeros(m, dtype=complex)
    shifted[: idx.size] = 2 * sfft.rfft(x)[idx]
    env = np.abs(sfft.ifft(shifted)) * (m / n)
    return amplitude_spectrum(env, fs * m / n, window=window, detrend=True)


def sideband_table(
    axis: Any,
    amplitude: Any,
    *,
    carrier: float,
    spacing: float,
    harmonics: int = 3,
    sidebands: int = 3,
    tolerance: float | None = None,
    relative_to: str | float = "carrier",
    unit: str = "order",
) -> pd.DataFrame:
    """Amplitudes at ``k * carrier +- n * spacing``, linear and in dB, with what 0 dB is stated.

    Parameters
    ----------
    axis, amplitude : array_like
        A peak-amplitude spectrum (orders or Hz, as ``unit``).
    carrier : float
        Fundamental mesh frequency (order = teeth, or f_m [Hz]).
    spacing : float
        Sideband spacing: the shaft order 1, or f_r [Hz].
    harmonics : int
        Mesh harmonics k = 1 .. harmonics (those below the axis' end).
    sidebands : int
        Sidebands n = 1 .. sidebands each side.
    tolerance : float, optional
        Half-width around each nominal position where the largest amplitude is taken; default
        half a bin (the nearest bin).
    relative_to : "carrier" or float
        ``"carrier"``: dB re the amplitude at the same harmonic k f_m (the carrier reads 0 dB);
        a number: dB re that absolute amplitude, in the units of the signal (e.g. 1.0 for dB re
        1 signal unit).
    unit : str
        Name of the axis unit, for the table's columns and attributes.

    Returns
    -------
    pandas.DataFrame
        Columns ``harmonic, sideband, position, amplitude, level_db, relative_to``;
        ``df.attrs["relative_to"]`` states in words what the levels are relative to.
    """
    ax = np.asarray(axis, dtype=float)
    amp = np.asarray(amplitude, dtype=float)
    if ax.ndim != 1 or ax.shape != amp.shape or ax.size < 2:
        raise ParameterError("amplitude", f"shape {amp.shape}", f"same shape as axis {ax.shape}")
    carrier = check_range("carrier", carrier, 0.0)
    spacing = check_range("spacing", spacing, 0.0)
    harmonics = check_integer("harmonics", harmonics, 1)
    sidebands = check_integer("sidebands", sidebands, 0)
    step = float(np.median(np.diff(ax)))
    tol = 0.5 * step if tolerance is None else check_range("tolerance", tolerance, 0.0)
    if isinstance(relative_to, str):
        if relative_to != "carrier":
            raise ParameterError("relative_to", relative_to, "'carrier' or a positive number")
        relative_text = f"dB re the amplitude at k x carrier ({unit})"
        zero_db = None
    else:
        zero_db = check_range("relative_to", relative_to, 0.0)
        relative_text = f"dB re {zero_db:g} (signal unit)"

    def at(pos: float) -> float:
        i0 = int(np.searchsorted(ax, pos - tol - 1e-12 * abs(pos)))
        i1 = int(np.searchsorted(ax, pos + tol + 1e-12 * abs(pos), side="right"))
        if i1 <= i0:
            i = int(np.argmin(np.abs(ax - pos)))
            return float(amp[i])
        return float(amp[i0:i1].max())

    rows = []
    for k in range(1, harmonics + 1):
        if k * carrier + 0.5 * step > ax[-1]:
            break
        a_c = at(k * carrier)
        base = a_c if zero_db is None else zero_db
        for n in range(-sidebands, sidebands + 1):
            pos = k * carrier + n * spacing
            if pos < ax[0] or pos > ax[-1]:
                continue
            a = at(pos)
            level = 20 * math.log10(a / base) if a > 0 and base > 0 else -math.inf
            rows.append((k, n, pos, a, level, relative_text))
    df = pd.DataFrame(
        rows, columns=["harmonic", "sideband", "position", "amplitude", "level_db", "relative_to"]
    )
    df.attrs["relative_to"] = relative_text
    df.attrs["unit"] = unit
    return df


def tsa_sideband_table(
    tsa: TSAResult | Any,
    teeth: int,
    *,
    harmonics: int = 3,
    sidebands: int = 3,
    relative_to: str | float = "carrier",
    shaft_hz: float | None = None,
) -> pd.DataFrame:
    """Sideband table from the order spectrum of a TSA: exact bins at ``k teeth +- n`` orders.

    Adds a ``frequency_hz`` column when the shaft speed is known (from the :class:`TSAResult` or
    ``shaft_hz``).

    Parameters
    ----------
    tsa : TSAResult or array_like
        The averaged revolution.
    teeth : int
        Mesh order (teeth of the gear on the averaged shaft).
    harmonics : int
        Mesh harmonics k = 1 .. harmonics.
    sidebands : int
        Sidebands n = 1 .. sidebands each side.
    relative_to : "carrier" or float
        What 0 dB is, as for :func:`sideband_table`: ``"carrier"`` or an absolute amplitude, in
        the units of the signal.
    shaft_hz : float, optional
        Shaft speed [Hz] for the ``frequency_hz`` column; default the :class:`TSAResult`'s (no
        column for a bare array).

    Returns
    -------
    pandas.DataFrame
        The table of :func:`sideband_table`, positions in orders.
    """
    teeth = check_teeth(teeth)
    orders, amp = order_amplitudes(tsa)
    df = sideband_table(
        orders,
        amp,
        carrier=teeth,
        spacing=1.0,
        harmonics=harmonics,
        sidebands=sidebands,
        relative_to=relative_to,
        unit="order",
    )
    fr = tsa.shaft_hz if isinstance(tsa, TSAResult) and shaft_hz is None else shaft_hz
    if fr is not None:
        df.insert(3, "frequency_hz", df["position"] * fr)
    return df
