"""``gearvib report``: one HTML report of saved results (databases, simulated responses)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._output import prepare_folder


def register(app: typer.Typer) -> None:
    app.command("report")(report)


def report(
    results: Annotated[
        list[Path],
        typer.Argument(
            metavar="RESULTS",
            help="Database folders (gearvib database run) and simulated responses "
            "(response.nc, or the folder gearvib simulate wrote).",
        ),
    ],
    output: Annotated[Path, typer.Option("--output", "-o", help="The HTML file to write.")] = Path(
        "gearvib-report.html"
    ),
    title: Annotated[str | None, typer.Option("--title", help="The page's title.")] = None,
) -> None:
    """One HTML report of saved databases and simulated responses.

    Indicator trends, the Table 3 analogue and statistics of each database; the first
    revolutions, spectra and indicators of each response; the parameters of every result.
    """
    from ..report.results import report_from

    prepare_folder(output.parent, "--output")
    path = report_from(results, output, title=title)
    typer.echo(f"wrote {path}; open it in a browser")
