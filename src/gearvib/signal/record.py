"""The analysis of a multichannel record: one speed for every channel, the channels at once.

Accelerometers of one gearbox, sampled together, share the shaft's angle: the speed is tracked
once, on a reference channel (given, or the one whose mesh line stands out most), and serves
every channel; the channels are then analysed side by side in threads (the FFTs and the
resampling release the GIL). :func:`analyze_channels` takes anything shaped like
:class:`gearvib.io.Signal` (``data`` of shape (n_samples, n_channels), ``fs``, ``channels``,
``index()``).
"""

from __future__ import annotations

import dataclasses
import math
import os
import warnings
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import GearvibError, ParameterError, check_integer, check_range
from .analysis import GearAnalysis, SpeedWarning, analyze_signal
from .speed import SpeedEstimate, estimate_shaft_speed, mesh_candidates

__all__ = ["RecordAnalysis", "analyze_channels", "choose_channels", "REFERENCE_SAMPLES"]

#: Samples of each channel scored to choose the reference channel of the speed.
REFERENCE_SAMPLES = 2**15


@dataclass(frozen=True)
class RecordAnalysis:
    """The analyses of the channels of one record.

    Attributes
    ----------
    results : dict
        Channel name -> :class:`GearAnalysis`, in the order analysed.
    speed : SpeedEstimate or None
        The speed tracked on the reference channel (None with a tacho, or when a fixed
        speed could not be checked).
    reference : str or None
        The channel the speed was tracked on.
    warnings : tuple of str
        Disagreements between the nominal and the tracked speed (once for the record).
    """

    results: dict[str, GearAnalysis] = field(repr=False)
    speed: SpeedEstimate | None = field(repr=False)
    reference: str | None
    warnings: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.results)


def choose_channels(signal: Any, channels: Any = None, *, tacho: str | int | None = None) -> list:
    """Columns of ``signal`` to analyse.

    Parameters
    ----------
    signal : Signal
        The record.
    channels : str, int, sequence or None
        ``None``: the first channel that is not the tacho; ``"all"``: every one but the tacho;
        a name, a position, a comma-separated string of them, or a sequence.
    tacho : str or int, optional
        The tachometer channel, never analysed.

    Returns
    -------
    list of int
        Column indices, distinct, in the order given.
    """
    skip = None if tacho is None else _index(signal, tacho, "tacho")
    others = [i for i in range(len(signal.channels)) if i != skip]
    if channels is None or (isinstance(channels, str) and channels.strip().lower() == "all"):
        if not others:
            raise ParameterError(
                "tacho", tacho, "a channel other than the only one of the record (no signal left)"
            )
        return others if channels is not None else others[:1]
    if isinstance(channels, str):
        keys = [channels] if channels in signal.channels else channels.split(",")
        keys = [k.strip() for k in keys if k.strip()]
    elif isinstance(channels, int):
        keys = [channels]
    else:
        keys = list(channels)
    picked = [_index(signal, k, "channels") for k in keys]
    if skip is not None and skip in picked:
        raise ParameterError("channels", channels, f"channels other than the tacho ({tacho})")
    if not picked or len(set(picked)) != len(picked):
        raise ParameterError("channels", channels, "one or more distinct channels")
    return picked


def _index(signal: Any, key: Any, name: str) -> int:
    try:
        return signal.index(key)
    except ParameterError as exc:
        raise ParameterError(name, key, exc.allowed) from None


def _reference(signal: Any, columns: list[int], teeth: int, hint: float | None) -> int:
    """The column whose best mesh candidate scores highest (on its first samples)."""
    if len(columns) == 1:
        return columns[0]
    n = min(signal.data.shape[0], REFERENCE_SAMPLES)
    best, best_score = columns[0], -math.inf
    for c in columns:
        try:
            table = mesh_candidates(signal.data[:n, c], signal.fs, teeth=teeth, hint_hz=hint)
        except GearvibError:
            continue
        if not table.empty and table.score.iloc[0] > best_score:
            best, best_score = c, float(table.score.iloc[0])
    return best


def analyze_channels(
    signal: Any,
    *,
    teeth: int,
    channels: Any = None,
    shaft_hz: float | None = None,
    track_speed: bool | None = None,
    speed_channel: str | int | None = None,
    mesh_hz: float | None = None,
    tacho: str | int | None = None,
    pulses_per_rev: int = 1,
    points_per_rev: int | None = None,
    earlier: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None = None,
    workers: int | None = None,
) -> RecordAnalysis:
    """Analyse several channels of one record with one speed.

    Parameters
    ----------
    signal : Signal
        The record (:class:`gearvib.io.Signal` or alike).
    teeth : int
        Teeth of the gear on the averaged shaft.
    channels : str, int, sequence or None
        Which channels (see :func:`choose_channels`; default the first, ``"all"`` all).
    shaft_hz : float, optional
        Nominal shaft speed [Hz]: tracked around (default) or fixed (``track_speed=False``).
    track_speed : bool, optional
        As :func:`gearvib.signal.analyze_signal`.
    speed_channel : str or int, optional
        The reference channel the speed is tracked on; default the analysed channel whose
        mesh line stands out most (scored on its first :data:`REFERENCE_SAMPLES` samples).
    mesh_hz : float, optional
        Approximate mesh frequency [Hz], a hint (within 10 %).
    tacho : str or int, optional
        Tachometer channel: the speed comes from its pulses instead.
    pulses_per_rev : int
        Tachometer pulses per revolution.
    points_per_rev : int, optional
        Samples per averaged revolution.
    earlier : mapping, optional
        Channel name -> (residual variances, envelope variances) of earlier records of a run
        (NA4, NB4; see :meth:`GearAnalysis.run_variances`).
    workers : int, optional
        Threads (default: the CPUs, at most 4).

    Returns
    -------
    RecordAnalysis
        Every channel's analysis, the shared speed and the warnings.
    """
    teeth = check_integer("teeth", teeth, 1)
    columns = choose_channels(signal, channels, tacho=tacho)
    nominal = None if shaft_hz is None else check_range("shaft_hz", shaft_hz, 0.0, unit="Hz")
    fixed = nominal is not None and track_speed is False
    n_workers = max(1, min(4, os.cpu_count() or 1)) if workers is None else workers
    n_workers = check_integer("workers", n_workers, 1)
    tach = None if tacho is None else signal.data[:, _index(signal, tacho, "tacho")]
    est, reference = None, None
    if tach is None:
        if speed_channel is not None:
            ref = _index(signal, speed_channel, "speed_channel")
        else:
            hint = mesh_hz if mesh_hz is not None or nominal is None else teeth * nominal
            ref = _reference(signal, columns, teeth, hint)
        reference = signal.channels[ref]
        try:
            est = estimate_shaft_speed(
                signal.data[:, ref], signal.fs, teeth=teeth, shaft_hz=nominal, mesh_hz=mesh_hz
            )
            est = dataclasses.replace(est, reference=reference)
        except GearvibError:
            if not fixed:
                raise
    elif speed_channel is not None:
        raise ParameterError("speed_channel", speed_channel, "none with a tacho")
    earlier = dict(earlier or {})

    def one(c: int) -> GearAnalysis:
        past_r, past_e = earlier.get(signal.channels[c], ((), ()))
        return analyze_signal(
            np.ascontiguousarray(signal.data[:, c], dtype=float),  # one copy, not one a step
            signal.fs,
            teeth=teeth,
            shaft_hz=nominal,
            tacho=tach,
            pulses_per_rev=pulses_per_rev,
            points_per_rev=points_per_rev,
            residual_variances=past_r,
            envelope_variances=past_e,
            track_speed=track_speed,
            speed=est,
            mesh_hz=mesh_hz,
        )

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpeedWarning)  # issued once below, for the record
        if len(columns) > 1 and n_workers > 1:
            with ThreadPoolExecutor(min(n_workers, len(columns))) as pool:
                done = list(pool.map(one, columns))
        else:
            done = [one(c) for c in columns]
    notes: list[str] = []
    for result in done:
        notes.extend(n for n in result.warnings if n not in notes)
    for note in notes:
        warnings.warn(note, SpeedWarning, stacklevel=2)
    results = {signal.channels[c]: r for c, r in zip(columns, done, strict=True)}
    return RecordAnalysis(results, est, reference, tuple(notes))
