"""The dynamic model's coordinates and signs, drawn to scale for the reference pair.

    python examples/model_figure.py [OUTPUT_FOLDER]

Writes ``model_convention.png`` (default folder: ``docs/figures``) with
:func:`gearvib.plotting.plot_model`; the convention itself is stated in
:mod:`gearvib.dynamics.model`.
"""

from __future__ import annotations

import sys
from pathlib import Path

from gearvib.plotting import plot_model


def main(out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    fig = plot_model()  # a matplotlib Figure, not pyplot's: no backend to choose
    path = out / "model_convention.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    print(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/figures")))
