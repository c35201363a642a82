"""Shaft speed from a tachometer or from the vibration itself: pulses, the mesh frequency among
its harmonics, the tooth count, and the shaft angle tracked from the mesh phase.

Finding the mesh fundamental
    A gear spectrum has the mesh line ``f_m``, its harmonics ``k f_m`` (often stronger than the
    fundamental: on a housing, where a structural resonance amplifies one of them), shaft-order
    sidebands ``k f_m +- n f_r`` and, on many rigs, lines at half the mesh frequency. The
    highest peak is therefore not the mesh frequency. :func:`mesh_candidates` scores every
    candidate fundamental ``f`` by its whole harmonic family: each slot ``k f`` up to 0.45 fs
    scores its prominence above the local spectral floor less 10 dB, between -10 and +60, so a
    line present counts and a slot empty costs. Multiples of the fundamental lose the
    harmonics they skip; sub-harmonics pay for their empty slots. When the tooth count is
    known, the candidate also implies a shaft speed ``f / teeth``: it must be the strongest
    line within a little more than one such shaft order of itself (a mesh line stands above
    its first sidebands), and
    its sideband slots ``k f +- n f / teeth`` (n = 1 .. 3, around its first three harmonics
    that are present) are scored the same way as the harmonics: a half-mesh candidate implies
    half the shaft speed, and half of its sideband slots fall at half shaft orders, where a
    gearbox has no lines; a low shaft order taken for the mesh implies a shaft speed whose
    sidebands are nowhere. :func:`estimate_mesh_frequency` takes the best candidate and refines it from the
    harmonics it found; a runner-up within :data:`AMBIGUITY_SCORE` of it makes the choice
    ambiguous, and it says so.

Tracking
    :func:`track_shaft_angle` follows the phase of one mesh harmonic (band-pass of one shaft
    order around it), which advances by ``2 pi k teeth`` per revolution [1]_;
    :func:`estimate_shaft_speed` picks the most prominent of the first five harmonics.

References
----------
.. [1] F. Bonnardot, M. El Badaoui, R. B. Randall, J. Daniere, F. Guillet, "Use of the
   acceleration signal of a gearbox in order to perform angular resampling (with limited speed
   fluctuation)", Mechanical Systems and Signal Processing 19(4), 766-785, 2005.
   https://doi.org/10.1016/j.ymssp.2004.05.001
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import fft as sfft
from scipy import ndimage
from scipy import signal as sps

from ..errors import ParameterError, check_integer, check_range
from ._validate import as_signal, check_fs, check_teeth

__all__ = [
    "SpeedEstimate",
    "detect_pulses",
    "mesh_candidates",
    "estimate_mesh_frequency",
    "estimate_mesh_order",
    "track_shaft_angle",
    "estimate_shaft_speed",
    "AMBIGUITY_SCORE",
]

#: A spectral line counts in a harmonic or sideband slot when it stands this far above the
#: local floor [dB]; a slot scores its prominence less this, clipped to [-LINE_DB, CAP_DB].
LINE_DB = 10.0
#: Most a single slot adds to a candidate's score [dB]: a family of lines beats one huge line.
CAP_DB = 60.0
#: Width of the running median that gives the local floor [spectral bins].
FLOOR_BINS = 101
#: Upper end of the band searched for harmonics, as a fraction of the sampling rate (above it
#: lies an acquisition system's anti-aliasing transition band).
TOP = 0.45
#: The best candidate must beat the runner-up by this much (the score of about one line),
#: else the mesh fundamental is ambiguous and a hint is asked for.
AMBIGUITY_SCORE = 10.0
#: A hint (mesh_hz, or teeth * shaft_hz) places the fundamental within this relative distance.
HINT_TOLERANCE = 0.1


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
        ``"spectrum"`` (the mesh line's frequency) or ``"mesh-tracking"`` (phase of a mesh
        harmonic).
    time, angle : ndarray or None
        For mesh tracking, the shaft angle [rad] against time [s].
    harmonic : int
        The mesh harmonic that was tracked (1: the fundamental).
    reference : str or None
        The channel the speed was found on, when the caller names it (a reference channel
        whose speed serves the others of the record).
    """

    shaft_hz: float
    mesh_hz: float
    teeth: int
    method: str
    time: np.ndarray | None = field(default=None, repr=False)
    angle: np.ndarray | None = field(default=None, repr=False)
    harmonic: int = 1
    reference: str | None = None

    def revolution_hz(self) -> np.ndarray:
        """Speed of each complete revolution of the tracked angle [Hz] (empty without one)."""
        if self.time is None or self.angle is None:
            return np.zeros(0)
        turns = np.arange(math.floor(self.angle[-1] / (2 * np.pi)) + 1) * 2 * np.pi
        starts = np.interp(turns, self.angle, self.time)
        return 1.0 / np.diff(starts) if starts.size > 1 else np.zeros(0)

    def fixed_speed_retention(self, order: float, shaft_hz: float) -> float:
        """Fraction of a shaft-synchronous component of ``order`` that an average at the
        constant speed ``shaft_hz`` keeps, given the tracked angle (1: all of it).

        Revolution ``r`` of a fixed-speed average starts at ``t_0 + r / shaft_hz``; where the
        shaft really is then differs from ``2 pi r`` by ``delta_r``, and the order's phasors
        average to ``|mean exp(i order delta_r)|``.

        Parameters
        ----------
        order : float
            Shaft order of the component (``teeth`` for the first mesh harmonic).
        shaft_hz : float
            The constant speed of the average [Hz].

        Returns
        -------
        float
            The retention in [0, 1]; NaN without a tracked angle.
        """
        if self.time is None or self.angle is None:
            return math.nan
        shaft_hz = check_range("shaft_hz", shaft_hz, 0.0, unit="Hz")
        t0, t1 = float(self.time[0]), float(self.time[-1])
        n = int(math.floor((t1 - t0) * shaft_hz))
        if n < 1:
            return math.nan
        tr = t0 + (np.arange(n) + 0.5) / shaft_hz
        delta = np.interp(tr, self.time, self.angle) - 2 * np.pi * shaft_hz * (tr - t0)
        return float(abs(np.mean(np.exp(1j * order * delta))))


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


def _welch_amplitude(
    x: np.ndarray, fs: float, resolution_hz: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Welch amplitude spectrum: segments of a quarter of the record (a power of two), or
    long enough for ``resolution_hz`` steps, at most the whole record."""
    nperseg = _welch_segment(x.size, fs, resolution_hz)
    f, p = sps.welch(x - x.mean(), fs, nperseg=nperseg)
    return f, np.sqrt(p)


def _welch_segment(n: int, fs: float, resolution_hz: float | None) -> int:
    want = max(n / 4, 256) if resolution_hz is None else max(n / 4, 256, fs / resolution_hz)
    return int(min(n, 2 ** math.ceil(math.log2(want))))


def _welch_step(n: int, fs: float, resolution_hz: float | None) -> float:
    """The frequency step of :func:`_welch_amplitude` for a record of ``n`` samples."""
    return fs / _welch_segment(n, fs, resolution_hz)


def _peak_near(f: np.ndarray, a: np.ndarray, fc: float, tol: float) -> float:
    i0 = np.searchsorted(f, fc - tol)
    i1 = np.searchsorted(f, fc + tol, side="right")
    return float(a[i0:i1].max()) if i1 > i0 else 0.0


class _Lines:
    """A Welch spectrum as prominence above its local floor [dB], with running maxima."""

    def __init__(self, x: np.ndarray, fs: float, resolution_hz: float | None = None):
        self.fs = fs
        self.f, a = _welch_amplitude(x, fs, resolution_hz)
        self.df = float(self.f[1] - self.f[0])
        level = 20 * np.log10(a + np.finfo(float).tiny)
        size = min(FLOOR_BINS, level.size - (level.size % 2 == 0))
        floor = ndimage.median_filter(level, size=max(size, 1), mode="nearest")
        self.prominence = level - floor
        self.prominence[:2] = 0.0  # the mean and its leakage are not lines
        self._max: dict[int, np.ndarray] = {}
        self.top = TOP * fs

    def around(self, freqs: np.ndarray, tol: int) -> np.ndarray:
        """Largest prominence within +- ``tol`` bins of each frequency (NaN outside the band)."""
        if tol not in self._max:
            self._max[tol] = ndimage.maximum_filter1d(self.prominence, 2 * tol + 1)
        idx = np.rint(np.asarray(freqs, dtype=float) / self.df).astype(int)
        ok = (idx > 1) & (idx < self.prominence.size) & (np.asarray(freqs) <= self.top)
        out = np.full(idx.shape, np.nan)
        out[ok] = self._max[tol][idx[ok]]
        return out

    def strongest_near(self, freq: float, width: float) -> bool:
        """Whether the line at ``freq`` is the most prominent within ``1.1 width`` of it."""
        i = int(round(freq / self.df))
        w = max(int(1.1 * width / self.df), 1)
        lo, hi = max(i - w, 0), min(i + w + 1, self.prominence.size)
        own = self.prominence[max(i - 3, 0) : i + 4].max()
        return bool(own >= self.prominence[lo:hi].max())

    def refine(self, freq: float, tol: int = 3) -> float:
        """The line's frequency near ``freq``: the largest bin within ``tol``, refined by a
        parabola through the levels of it and its neighbours."""
        i0 = max(int(round(freq / self.df)) - tol, 2)
        i1 = min(int(round(freq / self.df)) + tol + 1, self.prominence.size)
        if i1 <= i0:
            return float(freq)
        i = i0 + int(np.argmax(self.prominence[i0:i1]))
        if 0 < i < self.prominence.size - 1:
            y0, y1, y2 = self.prominence[i - 1 : i + 2]
            denom = y0 - 2 * y1 + y2
            delta = 0.5 * (y0 - y2) / denom if denom < 0 else 0.0
            return float((i + np.clip(delta, -0.5, 0.5)) * self.df)
        return float(i * self.df)


def _slot_scores(levels: np.ndarray) -> np.ndarray:
    v = levels[np.isfinite(levels)]
    return np.clip(v - LINE_DB, -LINE_DB, CAP_DB)


def _score(lines: _Lines, fc: float, teeth: int | None, harmonics: int | None) -> tuple:
    """(total, family, sidebands, harmonics found) of the candidate fundamental ``fc``.

    Only the slots up to the family's last line count (a harmonic series ends somewhere; the
    empty slots within it are what a sub-harmonic pays), and the sidebands only around the
    first three harmonics that are present."""
    n_slots = int(lines.top // fc)
    if harmonics is not None:
        n_slots = min(n_slots, harmonics)
    k = np.arange(1, max(n_slots, 1) + 1, dtype=float)
    fam_levels = lines.around(k * fc, 3)
    present = np.flatnonzero(fam_levels >= LINE_DB)
    if present.size == 0:
        return -np.inf, -np.inf, 0.0, 0
    fam_levels = fam_levels[: present[-1] + 1]
    family = float(_slot_scores(fam_levels).sum())
    comb = 0.0
    if teeth is not None:
        fr = fc / teeth
        n = np.array([-3, -2, -1, 1, 2, 3], dtype=float)
        used = present[:3]
        freqs = (k[used, None] * fc + n[None, :] * fr).ravel()
        # empty slots cost as if around three harmonics: a multiple of the mesh, with fewer
        # harmonics present, pays as much for missing sidebands as the fundamental does
        slots = _slot_scores(lines.around(freqs, 1))
        # a multiple of the mesh has fewer harmonics present, so fewer sideband slots: its
        # empty ones cost as if around three harmonics (a flat extra, not noise scaled up)
        empty = int(np.sum(slots < 0))
        comb = float(slots.sum() - LINE_DB * empty * (3 / used.size - 1))
    return family + comb, family, comb, int(present.size)


def _candidates(
    lines: _Lines,
    teeth: int | None,
    band: tuple[float, float] | None,
) -> list[float]:
    """Frequencies to score: lines in the band, or the strongest lines with their multiples
    and sub-multiples."""
    prom = lines.prominence
    peaks, _ = sps.find_peaks(prom, height=LINE_DB, distance=3)
    lowest = (20 if band is None else 5) * lines.df  # clear of the mean's leakage
    if teeth is not None:
        lowest = max(lowest, 3 * lines.df * teeth)  # the implied shaft speed is resolved
    f = peaks * lines.df
    if band is not None:
        inside = peaks[(f >= band[0]) & (f <= band[1]) & (f >= lowest)]
        top = inside[np.argsort(prom[inside])[::-1][:10]]
        found = [lines.refine(i * lines.df) for i in top]
        if teeth is None:
            return found
        return [fc for fc in found if lines.strongest_near(fc, fc / teeth)]
    top = peaks[np.argsort(prom[peaks])[::-1][:15]]
    out: list[float] = []
    for i in top:
        for m in (1, 2, 3):
            for h in range(1, 7):
                if m > 1 and h % m == 0:
                    continue  # the same as a smaller fraction
                fc = i * lines.df * m / h
                if not lowest <= fc <= lines.top:
                    continue
                if lines.around(np.array([fc]), 3)[0] < LINE_DB:
                    continue  # a fundamental is a line of the spectrum
                fc = lines.refine(fc)
                if teeth is not None and not lines.strongest_near(fc, fc / teeth):
                    continue  # a sideband, not the line it modulates
                if all(abs(fc - o) > 3 * lines.df for o in out):
                    out.append(fc)
    return out


def _band(
    fs: float,
    hint_hz: float | None,
    search_hz: tuple[float, float] | None,
) -> tuple[float, float] | None:
    if hint_hz is not None:
        hint = check_range("mesh_hz", hint_hz, 0.0, TOP * fs, unit="Hz")
        return (1 - HINT_TOLERANCE) * hint, min((1 + HINT_TOLERANCE) * hint, TOP * fs)
    if search_hz is None:
        return None
    try:
        lo, hi = (float(v) for v in search_hz)
    except (TypeError, ValueError):
        raise ParameterError("search_hz", search_hz, "a pair (low, high) [Hz]") from None
    if not 0 <= lo < hi:
        raise ParameterError("search_hz", search_hz, "an increasing pair (low, high) [Hz]")
    return lo, hi


def _strongest_series(
    x: np.ndarray, fs: float, search_hz: tuple[float, float] | None, harmonics: int
) -> float:
    """Without a tooth count: the fundamental of the strongest series. Candidates are the ten
    strongest peaks of the Welch spectrum and their sub-harmonics (1/2, 1/3, 1/4); each is
    scored by the mean log level, above the median, of its first ``harmonics`` harmonics."""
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


def mesh_candidates(
    x: Any,
    fs: float,
    *,
    teeth: int | None = None,
    hint_hz: float | None = None,
    search_hz: tuple[float, float] | None = None,
    harmonics: int | None = None,
) -> Any:
    """Candidate mesh fundamentals, scored by their harmonic family (and, with ``teeth``,
    their shaft sidebands); see the module's notes.

    Parameters
    ----------
    x : array_like
        Vibration signal.
    fs : float
        Sampling rate [Hz].
    teeth : int, optional
        Teeth of the gear: adds the sideband score (the candidate's implied shaft speed).
    hint_hz : float, optional
        Approximate mesh frequency [Hz]: only lines within 10 % of it are candidates.
    search_hz : (float, float), optional
        Only lines in this band [Hz] are candidates (ignored with ``hint_hz``).
    harmonics : int, optional
        Harmonic slots scored per candidate; default all up to 0.45 fs.

    Returns
    -------
    pandas.DataFrame
        Columns ``frequency_hz``, ``score``, ``family``, ``sidebands`` and ``harmonics_found``,
        best first; empty when no line stands out where candidates were sought.
    """
    import pandas as pd

    x = as_signal(x, min_length=16)
    fs = check_fs(fs)
    if teeth is not None:
        teeth = check_teeth(teeth)
    if harmonics is not None:
        harmonics = check_integer("harmonics", harmonics, 1)
    band = _band(fs, hint_hz, search_hz)
    if np.ptp(x) == 0:
        raise ParameterError("signal", "a constant signal", "a gear signal with a mesh line")
    # with a tooth count and a band, steps of an eighth of the lowest shaft speed in it
    resolution = None if teeth is None or band is None else band[0] / teeth / 8
    lines = _Lines(x, fs, resolution)
    rows = []
    for fc in _candidates(lines, teeth, band):
        total, family, comb, found = _score(lines, fc, teeth, harmonics)
        if found:
            rows.append((fc, total, family, comb, found))
    table = pd.DataFrame(
        rows, columns=["frequency_hz", "score", "family", "sidebands", "harmonics_found"]
    )
    table = table.sort_values("score", ascending=False, ignore_index=True)
    table.attrs.update(resolution_hz=lines.df, band=band)
    table.attrs["_lines"] = lines
    return table


def estimate_mesh_frequency(
    x: Any,
    fs: float,
    *,
    teeth: int | None = None,
    hint_hz: float | None = None,
    search_hz: tuple[float, float] | None = None,
    harmonics: int | None = None,
) -> float:
    """Mesh frequency [Hz]: the fundamental of the best harmonic family (:func:`mesh_candidates`).

    The best candidate is refined from the harmonics it found (their frequencies summed over
    the sum of their numbers, which weighs the sharper high harmonics).

    Parameters
    ----------
    x : array_like
        Vibration signal.
    fs : float
        Sampling rate [Hz].
    teeth : int, optional
        Teeth of the gear on the shaft; lets the shaft sidebands tell a fundamental from its
        sub-harmonic (half-mesh lines).
    hint_hz : float, optional
        Approximate mesh frequency [Hz] (within 10 %).
    search_hz : (float, float), optional
        Band for the fundamental [Hz] (ignored with ``hint_hz``).
    harmonics : int, optional
        Harmonic slots scored per candidate; default all up to 0.45 fs.

    Raises
    ------
    ParameterError
        No line where the fundamental was sought, a record too short to resolve one, or, with
        ``teeth``, two candidates that score within :data:`AMBIGUITY_SCORE` of each other
        (named ``mesh_hz``: give the hint).

    Notes
    -----
    Without ``teeth`` (and without ``hint_hz``) the mesh is the strongest series: the
    fundamental whose first ``harmonics`` (default 3) harmonics have the highest mean level
    above the median among the ten strongest peaks and their sub-harmonics 1/2 .. 1/4. Which
    shaft order is the mesh, and whether a line is the fundamental or its sub-harmonic, can
    only be told from the sidebands of a known tooth count: give it where it is known.
    """
    return _mesh_frequency(x, fs, teeth, hint_hz, search_hz, harmonics)[0]


def _mesh_frequency(
    x: Any,
    fs: float,
    teeth: int | None,
    hint_hz: float | None,
    search_hz: tuple[float, float] | None,
    harmonics: int | None,
) -> tuple[float, _Lines | None]:
    """:func:`estimate_mesh_frequency`, and the line spectrum it scored (None without one)."""
    x = as_signal(x, min_length=16)
    if teeth is None and hint_hz is None:
        fs = check_fs(fs)
        n_harm = 3 if harmonics is None else check_integer("harmonics", harmonics, 1, 20)
        if search_hz is not None:
            search_hz = _band(fs, None, search_hz)
        return _strongest_series(x, fs, search_hz, n_harm), None
    table = mesh_candidates(
        x, fs, teeth=teeth, hint_hz=hint_hz, search_hz=search_hz, harmonics=harmonics
    )
    lines: _Lines = table.attrs["_lines"]
    band = table.attrs["band"]
    if table.empty:
        top = band[1] if band is not None else lines.top
        most = int(top / (3 * lines.df))
        # no gear of a usual tooth count is resolved: the record is too short
        if lines.top / (3 * lines.df) < 8:
            raise ParameterError(
                "signal",
                f"{x.size} samples ({x.size / fs:.3g} s)",
                f"a record that resolves a mesh line and its shaft sidebands ({lines.df:.3g} Hz "
                "steps here): a longer one",
            )
        if teeth is not None and 3 * lines.df * teeth > top:
            raise ParameterError(
                "teeth",
                teeth,
                f"a tooth count whose shaft speed the record resolves ({lines.df:.3g} Hz "
                f"steps; a mesh line below {top:.5g} Hz): at most {most}",
            )
        if band is None:
            raise ParameterError(
                "signal",
                f"{lines.f.size * 2 - 2} samples per spectrum ({lines.df:.3g} Hz steps)",
                "a record with a spectral line standing out of its floor (a longer record, "
                "or the mesh frequency or shaft speed given)",
            )
        name = "mesh_hz" if hint_hz is not None else "search_hz"
        value = hint_hz if hint_hz is not None else search_hz
        raise ParameterError(
            name,
            value,
            f"a band that holds a spectral line: none stands {LINE_DB:g} dB above the floor in "
            f"{band[0]:.5g} .. {band[1]:.5g} Hz",
        )
    best = table.iloc[0]
    if len(table) > 1 and teeth is not None:
        fr = best.frequency_hz / teeth
        distinct = table[(table.frequency_hz - best.frequency_hz).abs() > max(3 * lines.df, fr / 2)]
        # a multiple of the best is no rival: the best is a line and explains all its lines
        ratio = distinct.frequency_hz / best.frequency_hz
        multiple = (ratio.round() >= 2) & (
            (ratio - ratio.round()).abs() * best.frequency_hz < fr / 4
        )
        distinct = distinct[~multiple]
        if not distinct.empty and best.score - distinct.iloc[0].score < AMBIGUITY_SCORE:
            other = distinct.iloc[0]
            raise ParameterError(
                "mesh_hz",
                None,
                f"a hint (the mesh frequency or the shaft speed): {best.frequency_hz:.6g} Hz "
                f"(score {best.score:.0f}) and {other.frequency_hz:.6g} Hz "
                f"(score {other.score:.0f}) explain the spectrum about equally well",
            )
    fc = float(best.frequency_hz)
    k = np.arange(1, int(lines.top // fc) + 1)[:20]
    present = k[lines.around(k * fc, 3) >= LINE_DB]
    if present.size:
        freqs = np.array([lines.refine(j * fc) for j in present])
        fc = float(freqs.sum() / present.sum())
    return fc, lines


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
    harmonic: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Shaft angle against time from the phase of a mesh harmonic [1]_.

    The harmonic is isolated by an ideal band-pass filter in the frequency domain (the
    positive-frequency half, so that the result is the analytic signal); its unwrapped phase
    advances by ``2 pi harmonic teeth`` per revolution, so the shaft angle is that phase over
    ``harmonic teeth``. The first and last revolution, where the circular filter rings, are
    dropped.

    Parameters
    ----------
    x : array_like
        Vibration signal.
    fs : float
        Sampling rate [Hz].
    teeth : int
        Teeth of the gear whose mesh is tracked.
    mesh_hz : float
        Approximate mesh frequency [Hz] (the fundamental).
    bandwidth_hz : float, optional
        Full width of the band-pass filter [Hz]; default: the shaft frequency, so that the
        first sidebands at +- f_r fall on the band's edges.
    harmonic : int
        The mesh harmonic tracked (1: the fundamental); a strong higher harmonic gives a
        cleaner phase when the fundamental is weak.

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
    harmonic = check_integer("harmonic", harmonic, 1)
    mesh_hz = check_range("mesh_hz", mesh_hz, 0.0, fs / 2, unit="Hz")
    centre = harmonic * mesh_hz
    if centre >= fs / 2:
        raise ParameterError("harmonic", harmonic, f"at most {int((fs / 2) // mesh_hz)} (Nyquist)")
    shaft = mesh_hz / teeth
    bw = shaft if bandwidth_hz is None else check_range("bandwidth_hz", bandwidth_hz, 0.0, mesh_hz)
    n = x.size
    spec = sfft.rfft(x - x.mean())
    f = np.fft.rfftfreq(n, 1 / fs)
    band = np.abs(f - centre) <= bw / 2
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
    z = sfft.ifft(full)
    phase = np.unwrap(np.angle(z))
    angle = np.maximum.accumulate(phase / (teeth * harmonic))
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
    mesh_hz: float | None = None,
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
        Approximate (nominal) shaft speed [Hz]: with ``teeth``, the mesh fundamental is sought
        within 10 % of ``teeth * shaft_hz``.
    mesh_hz : float, optional
        Approximate mesh frequency [Hz] (within 10 %); takes precedence over ``shaft_hz``.
    search_hz : (float, float), optional
        Band for the mesh fundamental [Hz] (ignored with a hint).
    track : bool
        Also track the shaft angle from the phase of the most prominent of the first five mesh
        harmonics (:func:`track_shaft_angle`).
    teeth_range : (int, int)
        Candidates for the tooth count when ``teeth`` is omitted.

    Returns
    -------
    SpeedEstimate
        The mean speed, the mesh frequency and, when tracked, the shaft angle over time.
    """
    x = as_signal(x)
    fs = check_fs(fs)
    if teeth is not None:
        teeth = check_teeth(teeth)
    hint = None
    if mesh_hz is not None:
        hint = check_range("mesh_hz", mesh_hz, 0.0, TOP * fs, unit="Hz")
    elif shaft_hz is not None and teeth is not None:
        hint = teeth * check_range("shaft_hz", shaft_hz, 0.0, fs / 2, unit="Hz")
        if hint > TOP * fs:
            raise ParameterError(
                "teeth",
                teeth,
                f"a tooth count whose mesh frequency at {shaft_hz:g} Hz ({hint:.5g} Hz) lies "
                f"below {TOP:g} fs = {TOP * fs:.5g} Hz: at most {int(TOP * fs / shaft_hz)}",
            )
    fm, scored = _mesh_frequency(x, fs, teeth, hint, search_hz, None)
    if teeth is None:
        teeth = estimate_mesh_order(x, fs, fm, teeth_range=teeth_range)
    if not track:
        return SpeedEstimate(fm / teeth, fm, teeth, "spectrum")
    fr = fm / teeth
    # the spectrum at steps of an eighth of the shaft speed: the one just scored when its
    # steps are those (a hint's band gives them), else computed
    lines = scored
    if lines is None or lines.df != _welch_step(x.size, fs, fr / 8):
        lines = _Lines(x, fs, fr / 8)
    k = np.arange(1, 6)
    k = k[k * fm + fr / 2 < fs / 2]
    levels = np.nan_to_num(lines.around(k * fm, 3), nan=-np.inf)
    harmonic = int(k[int(np.argmax(levels))])
    t, ang = track_shaft_angle(x, fs, teeth=teeth, mesh_hz=fm, harmonic=harmonic)
    shaft = float((ang[-1] - ang[0]) / (t[-1] - t[0]) / (2 * np.pi))
    return SpeedEstimate(shaft, shaft * teeth, teeth, "mesh-tracking", t, ang, harmonic)
