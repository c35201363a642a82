"""Writing the commands' figures: the library draws them (:mod:`gearvib.plotting`, which returns
Figures and never writes files), the command line saves them here.

The figures are not pyplot's, so no backend is selected or needed: ``Figure.savefig`` renders
with the renderer of the file's format (Agg for PNG), on a machine without a display too.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ._output import write


def save_figure(fig: Any, path: Path, *, dpi: int) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix), creating its folder, under a
    temporary name renamed when complete; return ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    return write(path, lambda tmp: fig.savefig(tmp, dpi=dpi))


def save_analysis_figures(
    result: Any, out: Path, *, stem: str, unit: str | None = None, dpi: int = 110, **style: Any
) -> list[Path]:
    """Write one PNG of each of :data:`gearvib.plotting.ANALYSIS_FIGURES` of ``result`` to
    ``out`` as ``<stem>_<kind>.png`` (raw, tsa, residual, spectrum); return their paths.
    ``style``: ``fmax``, ``frequency_unit``, ``mate_teeth`` of :func:`plot_analysis`."""
    from ..plotting.signal import ANALYSIS_FIGURES

    return [
        save_figure(result.plot(kind, unit=unit, **style), out / f"{stem}_{kind}.png", dpi=dpi)
        for kind in ANALYSIS_FIGURES
    ]
