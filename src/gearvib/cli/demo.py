"""``gearvib demo``: the whole study on the embedded default, in one HTML report."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._output import json_text, prepare_folder


def register(app: typer.Typer) -> None:
    app.command("demo")(demo)


def demo(
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Output folder (report.html goes there).")
    ] = Path("gearvib-demo"),
    quick: Annotated[
        bool, typer.Option("--quick", help="A reduced run: shorter records, fewer cases.")
    ] = False,
    workers: Annotated[
        int | None, typer.Option("--workers", "-w", help="Processes for the database step.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the results as JSON.")] = False,
) -> None:
    """The whole study on the reference pair, in one self-contained HTML report.

    Mesh stiffness healthy and faulty, vibration with realistic errors and noise, spectra and
    indicators, a support calibration and a small fault database.
    """
    import sys
    import time

    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from ..errors import check_integer
    from ..report.demo import DEMO_STEPS, run_demo

    if workers is not None:
        check_integer("--workers", workers, 1, 4096)
    prepare_folder(out)
    console = Console(stderr=True)
    t0 = time.perf_counter()
    with Progress(
        SpinnerColumn(),
        TextColumn("[bold]{task.description}"),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=console,
        disable=not sys.stderr.isatty(),
    ) as bar:
        task = bar.add_task("gearvib demo", total=len(DEMO_STEPS))
        names = {"stiffness": "mesh stiffness", "vibration": "vibration", "calibration":
                 "support calibration", "database": "fault database", "report": "report"}  # fmt: skip

        def progress(step: str) -> None:
            done = DEMO_STEPS.index(step)
            bar.update(task, completed=done, description=f"gearvib demo: {names[step]}")

        results = run_demo(out, quick=quick, workers=workers, progress=progress)
        bar.update(task, completed=len(DEMO_STEPS))
    if as_json:
        typer.echo(json_text(results))
        return
    typer.echo(
        f"wrote {results['report']} in {time.perf_counter() - t0:.0f} s; open it in a browser"
    )
