"""The dynamic model's coordinates and signs, drawn to scale for the reference pair.

    python examples/model_figure.py [OUTPUT_FOLDER]

Writes ``model_convention.png`` (default folder: ``docs/figures``) with
:func:`gearvib.plotting_dynamics.plot_model`; the convention itself is stated in
:mod:`gearvib.dynamics.model`.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from gearvib.plotting_dynamics import plot_model  # noqa: E402


def main(out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    ax = plot_model()
    path = out / "model_convention.png"
    ax.figure.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    print(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/figures")))
