"""Figures of a gear-signal analysis: the raw signal, the averaged revolution, the residual and
difference signals, and the spectra with their sidebands.

:meth:`gearvib.signal.GearAnalysis.plot` delegates here. The analysis is taken duck-typed
(anything with the attributes used); this module imports neither it nor matplotlib until a
function runs.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from ..errors import ParameterError, check_integer, check_range

__all__ = ["ANALYSIS_FIGURES", "plot_analysis", "default_fmax"]

#: The figures of :func:`plot_analysis`, by ``kind``: panels (rows, columns) and size [in].
_LAYOUT = {
    "raw": ((1, 1), (9.0, 3.2)),
    "tsa": ((1, 1), (9.0, 3.2)),
    "residual": ((2, 1), (9.0, 5.2)),
    "spectrum": ((2, 2), (13.0, 7.5)),
}
#: The kinds of figure :func:`plot_analysis` draws (the CLI writes one file of each).
ANALYSIS_FIGURES: tuple[str, ...] = tuple(_LAYOUT)


def plot_analysis(
    result: Any,
    kind: str = "spectrum",
    *,
    axes: Any = None,
    unit: str | None = None,
    fmax: float | None = None,
    frequency_unit: str = "Hz",
    mate_teeth: int | None = None,
) -> Any:
    """One figure of an analysis.

    ``kind`` is one of :data:`ANALYSIS_FIGURES`: ``"raw"`` (the first five revolutions of the raw
    signal against time [s]), ``"tsa"`` (the averaged revolution and its regular signal against
    the shaft angle [deg]), ``"residual"`` (the residual and difference signals, two panels),
    ``"spectrum"`` (four panels: the raw spectrum [Hz] and the TSA order spectrum, each over the
    mesh harmonics and zoomed on the first one, every mesh harmonic and sideband labelled).

    Parameters
    ----------
    result : GearAnalysis
        What :func:`gearvib.signal.analyze_signal` returned.
    kind : str
        Which figure: ``"raw"``, ``"tsa"``, ``"residual"`` or ``"spectrum"``.
    axes : matplotlib Axes or sequence of Axes, optional
        Where to draw: one Axes for ``"raw"`` and ``"tsa"``, two (top, bottom) for
        ``"residual"``, four (2 x 2, row by row) for ``"spectrum"`` (default: a new figure).
    unit : str, optional
        The signal's unit, for the axis labels (``"m/s^2"``, ``"g"``; default: "signal unit").
    fmax : float, optional
        Upper end of the raw spectrum [Hz]; default from the data: past the strongest line and
        every mesh harmonic within 20 dB of it (at least 3.5 mesh harmonics).
    frequency_unit : str
        How frequencies are labelled: ``"Hz"``, or ``"cycles/sample"`` for a record without a
        sampling rate (analysed with ``fs = 1``; times are then in samples).
    mate_teeth : int, optional
        Teeth of the mating gear: its shaft's sidebands ``f_m + n f_m / mate_teeth`` are
        marked too.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the one holding ``axes``.
    """
    from ._figure import axes_grid, figure_of, new_figure

    if not isinstance(kind, str) or kind not in _LAYOUT:
        raise ParameterError("kind", kind, "one of " + ", ".join(map(repr, ANALYSIS_FIGURES)))
    if unit is not None and not isinstance(unit, str):
        raise ParameterError("unit", unit, "a string (the signal's unit) or None")
    if fmax is not None:
        fmax = check_range("fmax", fmax, 0.0, unit="Hz")
    if mate_teeth is not None:
        mate_teeth = check_integer("mate_teeth", mate_teeth, 1)
    if frequency_unit not in ("Hz", "cycles/sample"):
        raise ParameterError("frequency_unit", frequency_unit, "'Hz' or 'cycles/sample'")
    shape, size = _LAYOUT[kind]
    if axes is None:
        axes = new_figure(*size, layout="tight").subplots(*shape, squeeze=False)
    grid = axes_grid(axes, shape)
    u = f"[{unit}]" if unit else "[signal unit]"
    style = _Style(frequency_unit, fmax, mate_teeth)
    _DRAW[kind](result, grid, u, style)
    return figure_of(grid[0, 0])


class _Style(NamedTuple):
    frequency_unit: str
    fmax: float | None
    mate_teeth: int | None

    @property
    def time_unit(self) -> str:
        return "s" if self.frequency_unit == "Hz" else "samples"


def default_fmax(result: Any) -> float:
    """Upper end of the raw spectrum's plot [Hz]: 10 % past the strongest line and past every
    mesh harmonic within 20 dB of it, and at least 3.5 mesh harmonics (at most fs / 2).

    Parameters
    ----------
    result : GearAnalysis
        The analysis whose raw spectrum is plotted.

    Returns
    -------
    float
        The frequency [Hz].
    """
    f, a = result.frequency, result.spectrum
    fm = result.mesh_hz
    body = f > 0.5 * result.shaft_hz
    if not body.any() or not np.any(a[body] > 0):
        return float(min(f[-1], 3.5 * fm))
    strongest = float(a[body].max())
    top = float(f[body][np.argmax(a[body])])
    df = f[1] - f[0]
    for k in range(1, int(f[-1] // fm) + 1):
        sel = np.abs(f - k * fm) <= 2 * df
        if sel.any() and a[sel].max() >= 0.1 * strongest:
            top = max(top, k * fm)
    return float(min(f[-1], max(1.1 * top, 3.5 * fm)))


def _raw(result: Any, grid: Any, u: str, style: _Style) -> None:
    ax = grid[0, 0]
    n = min(result.signal.size, int(round(5 * result.fs / result.shaft_hz)))
    ax.plot(np.arange(n) / result.fs, result.signal[:n], lw=0.6)
    ax.set(
        xlabel=f"time [{style.time_unit}]",
        ylabel=f"signal {u}",
        title="Raw signal (first 5 revolutions)",
    )


def _tsa(result: Any, grid: Any, u: str, style: _Style) -> None:
    ax = grid[0, 0]
    tsa = result.tsa
    deg = np.degrees(tsa.angle)
    ax.plot(deg, tsa.average, lw=0.8, label=f"TSA ({tsa.n_revolutions} revolutions)")
    ax.plot(deg, result.regular, lw=0.8, alpha=0.8, label="regular (mesh harmonics)")
    ax.set(
        xlabel="shaft angle [deg]",
        ylabel=f"signal {u}",
        xlim=(0, 360),
        title=f"Averaged revolution, {result.shaft_hz:.4g} {style.frequency_unit} shaft "
        f"({tsa.source})",
    )
    ax.legend(loc="upper right", fontsize=8)


def _residual(result: Any, grid: Any, u: str, style: _Style) -> None:
    top, bottom = grid[:, 0]
    deg = np.degrees(result.tsa.angle)
    top.plot(deg, result.residual, lw=0.7)
    top.set(
        xlabel="shaft angle [deg]",
        ylabel=f"residual {u}",
        xlim=(0, 360),
        title="Residual and difference signals",
    )
    bottom.plot(deg, result.difference, lw=0.7, color="C3")
    bottom.set(xlabel="shaft angle [deg]", ylabel=f"difference {u}", xlim=(0, 360))


def _log_limits(ax: Any, values: np.ndarray, decades: float = 4.0) -> None:
    ax.set_yscale("log")
    top = float(np.max(values)) if values.size else 1.0
    top = top if top > 0 else 1.0
    pos = values[values > 0]
    low = max(float(pos.min()) if pos.size else top * 10**-decades, top * 10**-decades)
    ax.set_ylim(low / 2, top * 6)  # room above the highest line for its label


def _label(ax: Any, x: float, y: float, text: str, color: str, *, size: int = 8) -> None:
    ax.annotate(
        text,
        (x, y),
        xytext=(0, 3),
        textcoords="offset points",
        ha="center",
        va="bottom",
        fontsize=size,
        color=color,
        clip_on=True,
    )


def _spectra(result: Any, axes: Any, u: str, style: _Style) -> None:
    """Raw spectrum up to ``fmax`` and TSA order spectrum over three mesh harmonics, each
    zoomed on the first one, with every mesh harmonic and every sideband labelled."""
    fr, fm, z = result.shaft_hz, result.mesh_hz, result.teeth
    table = result.sidebands
    n_side = int(table["sideband"].abs().max()) if len(table) else 1
    n_harm = int(table["harmonic"].max()) if len(table) else 1
    f_unit = style.frequency_unit

    # raw spectrum, 0 .. fmax
    f, a = result.frequency, result.spectrum
    ax = axes[0, 0]
    fmax = default_fmax(result) if style.fmax is None else style.fmax
    keep = f <= min(f[-1], fmax)
    ax.semilogy(f[keep], a[keep], lw=0.5, color="C0")
    _log_limits(ax, a[keep & (f > 0)])
    shown = int(f[keep][-1] // fm)
    step = max(1, math.ceil(shown / 12))  # at most about twelve labels
    for k in range(1, shown + 1):
        if k * fm <= f[keep][-1]:
            ax.axvline(k * fm, color="C1", lw=0.6, ls="--", zorder=0)
        if k * fm <= f[keep][-1] and (k - 1) % step == 0:
            i = int(np.argmin(np.abs(f - k * fm)))
            _label(ax, k * fm, float(a[max(i - 2, 0) : i + 3].max()), f"{k} f_m", "C1", size=9)
    ax.set(
        xlabel=f"frequency [{f_unit}]",
        ylabel=f"amplitude {u}",
        title=f"Raw spectrum (Hann): f_m = {fm:.5g} {f_unit}, f_r = {fr:.5g} {f_unit}",
    )

    # raw spectrum, zoom on f_m +- (n_side + 1.5) f_r
    ax = axes[1, 0]
    half = (n_side + 1.5) * fr
    keep = (f >= fm - half) & (f <= fm + half)
    ax.semilogy(f[keep], a[keep], lw=0.8, color="C0")
    _log_limits(ax, a[keep])
    df = f[1] - f[0]
    for n in range(-n_side, n_side + 1):
        pos = fm + n * fr
        sel = np.abs(f - pos) <= max(1.5 * df, 0.02 * fr)
        peak = float(a[sel].max()) if sel.any() else float(a[keep].max())
        color = "C1" if n == 0 else "C2"
        ax.axvline(pos, color=color, lw=0.6, ls="--" if n == 0 else ":", zorder=0)
        _label(ax, pos, peak, "f_m" if n == 0 else f"{n:+d} f_r", color)
    if style.mate_teeth is not None:  # the mating gear's shaft: f_m + n f_m / mate_teeth
        f2 = fm / style.mate_teeth
        reach = min(n_side, int(half // f2))  # as many families as the pinion's
        for n in range(-reach, reach + 1):
            if n:
                pos = fm + n * f2
                sel = np.abs(f - pos) <= max(1.5 * df, 0.02 * f2)
                peak = float(a[sel].max()) if sel.any() else float(a[keep].max())
                ax.axvline(pos, color="C4", lw=0.6, ls="-.", zorder=0)
                _label(ax, pos, peak, f"{n:+d} f_r2", "C4", size=7)
    ax.set(
        xlabel=f"frequency [{f_unit}]",
        ylabel=f"amplitude {u}",
        xlim=(fm - half, fm + half),
        title="Raw spectrum about 1 x f_m: sidebands f_m + n f_r"
        + (" and f_m + n f_r2 (mating gear)" if style.mate_teeth else ""),
    )

    # TSA order spectrum, 0 .. n_harm z + n_side + 2
    orders, oa = result.orders, result.order_spectrum
    ax = axes[0, 1]
    sel = (orders >= 1) & (orders <= min(n_harm * z + n_side + 2, orders[-1]))
    _log_limits(ax, oa[sel])
    bottom = ax.get_ylim()[0]
    ax.vlines(orders[sel], bottom, np.maximum(oa[sel], bottom), lw=1.0, color="C0")
    for k in range(1, n_harm + 1):
        if k * z <= orders[sel][-1]:
            ax.vlines(k * z, bottom, max(oa[k * z], bottom), lw=1.6, color="C1")
            _label(ax, k * z, float(oa[k * z]), f"{k}z = {k * z}", "C1", size=9)
    ax.set(
        xlabel="shaft order [-]",
        ylabel=f"amplitude {u}",
        title=f"TSA order spectrum ({result.tsa.n_revolutions} revolutions), z = {z}",
    )

    # TSA order spectrum about z, every row of the sideband table of harmonic 1
    ax = axes[1, 1]
    lo, hi = max(z - n_side - 2, 1), min(z + n_side + 2, int(orders[-1]))
    sel = (orders >= lo) & (orders <= hi)
    _log_limits(ax, oa[sel])
    bottom = ax.get_ylim()[0]
    ax.vlines(orders[sel], bottom, np.maximum(oa[sel], bottom), lw=1.0, color="0.6")
    first = table[table["harmonic"] == 1]
    for row in first.itertuples():
        o, amp, n = float(row.position), float(row.amplitude), int(row.sideband)
        color = "C1" if n == 0 else "C2"
        ax.vlines(o, bottom, max(amp, bottom), lw=2.0, color=color)
        text = f"z\n{amp:.3g}" if n == 0 else f"z{n:+d}\n{row.level_db:.1f} dB"
        _label(ax, o, amp, text, color, size=7)
    ax.set(
        xlabel="shaft order [-]",
        ylabel=f"amplitude {u}",
        xlim=(lo - 0.7, hi + 0.7),
        title="Sidebands z + n (dB re the mesh order's amplitude)",
    )


_DRAW = {"raw": _raw, "tsa": _tsa, "residual": _residual, "spectrum": _spectra}
