"""One call for the whole analysis of a gear signal: TSA, filtered signals, spectra, sidebands
and indicators (the chain the CLI and the benchmark run)."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ..errors import GearvibError, ParameterError, check_integer, check_range
from ._validate import as_signal, check_fs, check_teeth
from .indicators import indicators_from_tsa, nb4_envelope
from .spectrum import amplitude_spectrum, envelope_spectrum, tsa_sideband_table
from .speed import SpeedEstimate, estimate_shaft_speed
from .tsa import (
    TSAResult,
    difference_signal,
    order_amplitudes,
    regular_signal,
    residual_signal,
    time_synchronous_average,
)

__all__ = [
    "GearAnalysis",
    "analyze_signal",
    "synthetic_gear_signal",
    "SpeedWarning",
    "speed_check",
    "mesh_coherence",
    "RETENTION_WARNING",
]

#: A fixed-speed average that would keep less than this fraction of the first mesh harmonic
#: (or a tracked speed this far from the nominal one, relatively: 1 %) is warned about.
RETENTION_WARNING = 0.9
DEVIATION_WARNING = 0.01


class SpeedWarning(UserWarning):
    """The speed the analysis was given and the speed the signal shows disagree."""


def mesh_coherence(tsa: TSAResult, teeth: int, harmonics: int = 3) -> list[float]:
    """Phase coherence of the first mesh harmonics over the averaged revolutions.

    For order ``m = k teeth``, ``|mean_r X_r(m)| / mean_r |X_r(m)|`` with ``X_r`` the order
    component of revolution ``r``: 1 when every revolution holds the harmonic in the same phase
    (the average keeps all of it), lower when the angle drifts between revolutions (a wrong
    speed smears it out) or when noise rivals it.

    Parameters
    ----------
    tsa : TSAResult
        The average and its revolutions.
    teeth : int
        Mesh order.
    harmonics : int
        Mesh harmonics evaluated (those below half the points per revolution).

    Returns
    -------
    list of float
        One coherence in [0, 1] per harmonic.
    """
    teeth = check_teeth(teeth)
    p = tsa.points_per_rev
    orders = [k * teeth for k in range(1, harmonics + 1) if k * teeth < p // 2]
    if not orders:
        return []
    j = np.arange(p)
    basis = np.exp(-2j * np.pi * np.outer(j, orders) / p)
    x = tsa.revolutions @ basis
    mean_abs = np.mean(np.abs(x), axis=0)
    out = np.abs(np.mean(x, axis=0)) / np.where(mean_abs > 0, mean_abs, np.inf)
    return [float(v) for v in out]


def speed_check(
    tsa: TSAResult,
    teeth: int,
    *,
    nominal_hz: float | None = None,
    tracked: SpeedEstimate | None = None,
) -> tuple[dict[str, Any], list[str]]:
    """What the averaging's speed was, how steady, and how much of the mesh it kept.

    Parameters
    ----------
    tsa : TSAResult
        The average.
    teeth : int
        Mesh order.
    nominal_hz : float, optional
        The nominal speed the user gave [Hz].
    tracked : SpeedEstimate, optional
        The tracked shaft angle (to tell what a fixed-speed average at ``nominal_hz`` keeps).

    Returns
    -------
    report : dict
        ``source``, ``shaft_hz``, ``nominal_hz``, ``tracked_hz``, ``deviation`` (tracked /
        nominal - 1), ``revolution_hz_min`` / ``_max``, ``spread`` (standard deviation of the
        revolution speeds over their mean), ``mesh_coherence`` (of the average, per harmonic:
        :func:`mesh_coherence`), ``fixed_speed_retention`` (of the first mesh harmonic, had the
        average run at the nominal speed), ``harmonic_tracked`` and ``reference`` (the channel
        the speed was tracked on).
    warnings : list of str
        Disagreements between the nominal and the tracked speed, in words.
    """
    report: dict[str, Any] = {
        "source": tsa.source,
        "shaft_hz": tsa.shaft_hz,
        "nominal_hz": nominal_hz,
        "tracked_hz": None,
        "deviation": None,
        "revolution_hz_min": None,
        "revolution_hz_max": None,
        "spread": None,
        "mesh_coherence": mesh_coherence(tsa, teeth),
        "fixed_speed_retention": None,
        "harmonic_tracked": None,
        "reference": None,
    }
    if tsa.start_times.size > 2 and tsa.source != "nominal":
        rev = 1.0 / np.diff(tsa.start_times)
        report.update(
            revolution_hz_min=float(rev.min()),
            revolution_hz_max=float(rev.max()),
            spread=float(np.std(rev) / np.mean(rev)),
        )
    notes: list[str] = []
    if tracked is not None:
        report.update(
            tracked_hz=tracked.shaft_hz,
            harmonic_tracked=tracked.harmonic,
            reference=tracked.reference,
        )
        if report["spread"] is None:
            rev = tracked.revolution_hz()
            if rev.size > 1:
                report.update(
                    revolution_hz_min=float(rev.min()),
                    revolution_hz_max=float(rev.max()),
                    spread=float(np.std(rev) / np.mean(rev)),
                )
    if nominal_hz is not None and tracked is not None:
        dev = tracked.shaft_hz / nominal_hz - 1
        kept = tracked.fixed_speed_retention(teeth, nominal_hz)
        report.update(deviation=dev, fixed_speed_retention=kept)
        lost = math.isfinite(kept) and kept < RETENTION_WARNING
        if lost or abs(dev) > DEVIATION_WARNING:
            where = f" on {tracked.reference}" if tracked.reference else ""
            if tsa.source == "nominal":
                what = (
                    f"the average at the fixed nominal speed {nominal_hz:.6g} Hz keeps "
                    f"{kept:.0%} of the first mesh harmonic: the signal{where} runs at "
                    f"{tracked.shaft_hz:.6g} Hz ({dev:+.3%}); track the speed instead"
                )
            else:
                what = (
                    f"the nominal speed {nominal_hz:.6g} Hz is not the signal's: tracked "
                    f"{tracked.shaft_hz:.6g} Hz{where} ({dev:+.3%}); an average at the nominal "
                    f"speed would keep {kept:.0%} of the first mesh harmonic"
                )
            notes.append(what)
    return report, notes


@dataclass(frozen=True)
class GearAnalysis:
    """Everything :func:`analyze_signal` computed.

    Attributes
    ----------
    signal : ndarray
        The analysed signal.
    fs : float
        Sampling rate [Hz].
    teeth : int
        Mesh order.
    tsa : TSAResult
        The time-synchronous average.
    regular, residual, difference : ndarray
        Filtered averages (see :mod:`gearvib.signal.tsa`).
    frequency, spectrum : ndarray
        Hann-windowed amplitude spectrum of the raw signal [Hz], [signal unit].
    orders, order_spectrum : ndarray
        Exact order spectrum of the TSA.
    envelope_frequency, envelope_spectrum : ndarray
        Envelope spectrum of the band ``f_m +- f_m / 2`` [Hz], up to twice the band's width
        (:func:`gearvib.signal.envelope_spectrum` with ``decimate=True``).
    sidebands : pandas.DataFrame
        Sideband table of the TSA, dB re each mesh harmonic.
    indicators : dict
        Indicator name -> value.
    speed : dict
        How the speed was found and how well the average kept the mesh (:func:`speed_check`).
    warnings : tuple of str
        Disagreements between the given and the measured speed (also issued as
        :class:`SpeedWarning`).
    """

    signal: np.ndarray = field(repr=False)
    fs: float
    teeth: int
    tsa: TSAResult = field(repr=False)
    regular: np.ndarray = field(repr=False)
    residual: np.ndarray = field(repr=False)
    difference: np.ndarray = field(repr=False)
    frequency: np.ndarray = field(repr=False)
    spectrum: np.ndarray = field(repr=False)
    orders: np.ndarray = field(repr=False)
    order_spectrum: np.ndarray = field(repr=False)
    envelope_frequency: np.ndarray = field(repr=False)
    envelope_spectrum: np.ndarray = field(repr=False)
    sidebands: pd.DataFrame = field(repr=False)
    indicators: dict[str, float]
    speed: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    @property
    def shaft_hz(self) -> float:
        """Mean shaft speed [Hz]."""
        return self.tsa.shaft_hz

    def run_variances(self) -> tuple[float, float]:
        """This record's residual and NB4-envelope variances, to pass to the next record of a
        run (``residual_variances``, ``envelope_variances`` of :func:`analyze_signal`)."""
        envelope = nb4_envelope(self.tsa, self.teeth)
        return float(np.var(self.residual)), float(np.var(envelope))

    @property
    def mesh_hz(self) -> float:
        """Mesh frequency [Hz]."""
        return self.teeth * self.tsa.shaft_hz

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: speed, source, revolutions and indicators."""
        return {
            "fs": self.fs,
            "teeth": self.teeth,
            "shaft_hz": self.shaft_hz,
            "mesh_hz": self.mesh_hz,
            "speed_source": self.tsa.source,
            "n_revolutions": self.tsa.n_revolutions,
            "points_per_rev": self.tsa.points_per_rev,
            "speed": dict(self.speed),
            "warnings": list(self.warnings),
            "indicators": dict(self.indicators),
            "undefined": {
                f"indicators.{k}": v for k, v in getattr(self.indicators, "undefined", {}).items()
            },
        }

    def plot(self, kind: str = "spectrum", **kwargs: Any) -> Any:
        """One figure of the analysis; see :func:`gearvib.plotting.plot_analysis`.

        Parameters
        ----------
        kind : str
            ``"raw"``, ``"tsa"``, ``"residual"`` or ``"spectrum"``
            (:data:`gearvib.plotting.ANALYSIS_FIGURES`).
        **kwargs
            Passed to :func:`~gearvib.plotting.plot_analysis` (``axes``, ``unit``, ``fmax``,
            ``frequency_unit``, ``mate_teeth``).

        Returns
        -------
        matplotlib.figure.Figure
            The new figure (not registered with pyplot), or the one holding ``axes``; nothing
            is written (``fig.savefig``).
        """
        from ..plotting.signal import plot_analysis

        return plot_analysis(self, kind, **kwargs)


def analyze_signal(
    x: Any,
    fs: float,
    *,
    teeth: int,
    shaft_hz: float | None = None,
    pulse_times: Any = None,
    tacho: Any = None,
    pulses_per_rev: int = 1,
    points_per_rev: int | None = None,
    shaft_harmonics: int = 3,
    sidebands: int = 1,
    table_harmonics: int = 3,
    table_sidebands: int = 3,
    residual_variances: Sequence[float] = (),
    envelope_variances: Sequence[float] = (),
    baseline_variance: float | None = None,
    track_speed: bool | None = None,
    speed: SpeedEstimate | None = None,
    mesh_hz: float | None = None,
) -> GearAnalysis:
    """Full analysis of one channel: TSA, regular/residual/difference signals, raw, order and
    envelope spectra, sideband table and every indicator.

    Parameters are those of :func:`gearvib.signal.time_synchronous_average` and
    :func:`gearvib.signal.indicators_from_tsa` (``residual_variances`` and
    ``envelope_variances``: the earlier records of the same run, for NA4 and NB4; see
    :meth:`GearAnalysis.run_variances`); ``table_harmonics`` and ``table_sidebands`` size the
    sideband table.

    Parameters
    ----------
    x : array_like
        Vibration signal (one channel).
    fs : float
        Sampling rate [Hz].
    teeth : int
        Teeth of the gear on the averaged shaft (the mesh order).
    shaft_hz : float, optional
        Nominal shaft speed [Hz]: without a tacho, a starting point around which the speed is
        tracked from the mesh phase (``track_speed=False`` averages at it as a constant).
    pulse_times, tacho, pulses_per_rev, points_per_rev
        Speed source and resampling, as :func:`gearvib.signal.time_synchronous_average`;
        without ``pulse_times`` and ``tacho`` the speed is tracked from the mesh (around
        ``shaft_hz`` when it is given, unless ``track_speed=False``).
    shaft_harmonics, sidebands, residual_variances, envelope_variances, baseline_variance
        As :func:`gearvib.signal.indicators_from_tsa`.
    table_harmonics : int
        Mesh harmonics in the sideband table.
    table_sidebands : int
        Sidebands each side of every harmonic in the sideband table.
    track_speed : bool, optional
        With ``shaft_hz`` and no tacho: track the speed around it (the default, None or True)
        or keep it fixed (False; the speed is still tracked, when it can be, to report what
        the fixed average lost).
    speed : SpeedEstimate, optional
        A speed tracked on another channel of the same record (a reference channel:
        :func:`gearvib.signal.estimate_shaft_speed`), used instead of tracking this one.
    mesh_hz : float, optional
        Approximate mesh frequency [Hz], a hint for finding the mesh line (within 10 %).

    Warns
    -----
    SpeedWarning
        When the nominal and the tracked speed disagree (see :attr:`GearAnalysis.warnings`).

    Returns
    -------
    GearAnalysis
    """
    x = as_signal(x, min_length=8)
    fs = check_fs(fs)
    teeth = check_teeth(teeth)
    for name, values in (
        ("residual_variances", residual_variances),
        ("envelope_variances", envelope_variances),
    ):
        for i, v in enumerate(values):
            check_range(f"{name}[{i}]", v, 0.0, low_inclusive=True)
    table_harmonics = check_integer("table_harmonics", table_harmonics, 1)
    table_sidebands = check_integer("table_sidebands", table_sidebands, 0)
    if speed is not None and not isinstance(speed, SpeedEstimate):
        raise ParameterError("speed", type(speed).__name__, "a SpeedEstimate or None")
    nominal = None if shaft_hz is None else check_range("shaft_hz", shaft_hz, 0.0, unit="Hz")
    fixed = nominal is not None and track_speed is False
    tracked = speed
    if tacho is None and pulse_times is None:
        if speed is not None and speed.time is None:
            raise ParameterError("speed", "an estimate without a tracked angle", "track=True")
        if tracked is None:
            try:
                tracked = estimate_shaft_speed(
                    x, fs, teeth=teeth, shaft_hz=nominal, mesh_hz=mesh_hz
                )
            except GearvibError:
                if not fixed:
                    raise
                tracked = None  # fixed at the nominal speed: the check is skipped
        if fixed:
            tsa = time_synchronous_average(
                x, fs, shaft_hz=nominal, teeth=teeth, points_per_rev=points_per_rev
            )
        else:
            assert tracked is not None
            tsa = time_synchronous_average(
                x, fs, speed=tracked, teeth=teeth, points_per_rev=points_per_rev
            )
    else:
        tsa = time_synchronous_average(
            x,
            fs,
            shaft_hz=shaft_hz,
            pulse_times=pulse_times,
            tacho=tacho,
            pulses_per_rev=pulses_per_rev,
            teeth=teeth,
            points_per_rev=points_per_rev,
        )
    report, notes = speed_check(tsa, teeth, nominal_hz=nominal, tracked=tracked)
    for note in notes:
        warnings.warn(note, SpeedWarning, stacklevel=2)
    ci = indicators_from_tsa(
        tsa,
        teeth,
        shaft_harmonics=shaft_harmonics,
        sidebands=sidebands,
        residual_variances=residual_variances,
        envelope_variances=envelope_variances,
        baseline_variance=baseline_variance,
    )
    f, a = amplitude_spectrum(x, fs)
    mesh = teeth * tsa.shaft_hz
    band = (max(mesh / 2, 0.0), min(1.5 * mesh, fs / 2))
    fe, ae = envelope_spectrum(x, fs, band=band, decimate=True)
    orders, oa = order_amplitudes(tsa)
    table = tsa_sideband_table(tsa, teeth, harmonics=table_harmonics, sidebands=table_sidebands)
    return GearAnalysis(
        signal=x,
        fs=fs,
        teeth=teeth,
        tsa=tsa,
        regular=regular_signal(tsa, teeth),
        residual=residual_signal(tsa, teeth, shaft_harmonics=shaft_harmonics),
        difference=difference_signal(
            tsa, teeth, shaft_harmonics=shaft_harmonics, sidebands=sidebands
        ),
        frequency=f,
        spectrum=a,
        orders=orders,
        order_spectrum=oa,
        envelope_frequency=fe,
        envelope_spectrum=ae,
        sidebands=table,
        indicators=ci,
        speed=report,
        warnings=tuple(notes),
    )


def synthetic_gear_signal(
    *,
    fs: float = 51200.0,
    duration: float = 10.0,
    teeth: int = 23,
    shaft_hz: float = 30.0,
    fault: float = 0.3,
    noise: float = 0.5,
    seed: int = 0,
) -> np.ndarray:
    """A gear-like test signal: three mesh harmonics, shaft orders, a local tooth fault, noise.

    ``x = sum_k a_k cos(k z theta) (1 - fault * g(theta)) + 0.2 cos(theta) + noise``, with
    ``a = (1, 0.4, 0.2)``, ``theta = 2 pi shaft_hz t`` and ``g`` a narrow once-per-revolution
    bump (a tooth losing load: many sideband families), plus Gaussian noise of std ``noise``.
    Used by the CLI's default run and the benchmark.

    Parameters
    ----------
    fs : float
        Sampling rate [Hz].
    duration : float
        Length of the signal [s].
    teeth : int
        Number of teeth z of the gear (the mesh order).
    shaft_hz : float
        Shaft speed [Hz].
    fault : float
        Depth of the once-per-revolution loss of mesh amplitude, 0 for a healthy gear (a
        fraction of the mesh amplitude).
    noise : float
        Standard deviation of the Gaussian noise, in the units of the signal (the first mesh
        harmonic has amplitude 1).
    seed : int
        Seed of the noise.
    """
    fs = check_fs(fs)
    teeth = check_teeth(teeth)
    t = np.arange(int(round(duration * fs))) / fs
    theta = 2 * np.pi * shaft_hz * t
    width = 2 * np.pi / teeth  # about one tooth pitch
    g = np.exp(-0.5 * (np.angle(np.exp(1j * (theta - 1.0))) / (0.5 * width)) ** 2)
    mesh = sum(a * np.cos(k * teeth * theta + 0.3 * k) for k, a in enumerate((1.0, 0.4, 0.2), 1))
    x = mesh * (1 - fault * g) + 0.2 * np.cos(theta)
    return x + noise * np.random.default_rng(seed).normal(size=t.size)
