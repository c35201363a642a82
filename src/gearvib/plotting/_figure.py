"""The figures gearvib's plot functions make: matplotlib Figures without pyplot.

Imported by the plot functions when they run (it imports matplotlib), never by
:mod:`gearvib.plotting` itself.
"""

from __future__ import annotations

import io
from typing import Any

from matplotlib.figure import Figure

__all__ = ["NotebookFigure", "new_figure", "figure_of", "axes_grid"]


class NotebookFigure(Figure):
    """A matplotlib Figure that IPython and Jupyter show as a PNG image when it is a cell's value.

    matplotlib's inline support shows Figures once it is active (``%matplotlib inline``, or any
    use of pyplot in the kernel) and then takes precedence over this method; before that, a
    plain Figure would show as its text ``<Figure size ... with 1 Axes>``.
    """

    def _repr_png_(self) -> bytes:
        buf = io.BytesIO()
        self.savefig(buf, format="png", bbox_inches="tight")
        return buf.getvalue()


def new_figure(width: float, height: float, *, layout: str = "constrained") -> NotebookFigure:
    """A new figure, not registered with pyplot (no window, nothing to close, no backend chosen).

    Parameters
    ----------
    width, height : float
        Size of the figure [in] (matplotlib's unit).
    layout : str
        matplotlib's layout engine: ``"constrained"`` or ``"tight"``.
    """
    return NotebookFigure(figsize=(width, height), layout=layout)


def figure_of(ax: Any) -> Figure:
    """The Figure holding ``ax`` (the top-level one, when ``ax`` lies in a SubFigure)."""
    return ax.figure.figure


def axes_grid(axes: Any, shape: tuple[int, int], name: str = "axes") -> Any:
    """``axes`` as an object array of ``shape``, or :class:`~gearvib.ParameterError`.

    Parameters
    ----------
    axes : Axes or sequence of Axes
        What the caller gave (any nesting with ``shape[0] * shape[1]`` Axes in row order).
    shape : tuple of int
        The (rows, columns) of panels the figure needs.
    name : str
        The parameter's name, for the message.
    """
    import numpy as np
    from matplotlib.axes import Axes

    from ..errors import ParameterError

    grid = np.asarray(axes, dtype=object).reshape(-1)
    n = shape[0] * shape[1]
    if grid.size != n or not all(isinstance(a, Axes) for a in grid):
        allowed = "one matplotlib Axes" if n == 1 else f"{n} matplotlib Axes"
        raise ParameterError(name, axes, allowed)
    return grid.reshape(shape)
