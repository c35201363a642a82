"""``gearvib compare``: a measured record beside the model of its pair, through the same
processing."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from ._output import json_text, prepare_folder


def register(app: typer.Typer) -> None:
    app.command("compare")(compare)


def compare(
    measured: Annotated[
        Path, typer.Argument(metavar="MEASURED", help="The measured file (CSV, MAT, WAV, TDMS...).")
    ],
    config: Annotated[
        Path | None,
        typer.Option(
            "--config", "-c", help="pair.toml: the measured pair (default the reference)."
        ),
    ] = None,
    simulated: Annotated[
        Path | None,
        typer.Option("--simulated", help="A simulated response (gearvib simulate's response.nc)."),
    ] = None,
    channel: Annotated[
        str | None, typer.Option("--channel", help="The vibration channel (default the first).")
    ] = None,
    shaft: Annotated[
        str, typer.Option("--shaft", help="The averaged shaft: pinion or gear.")
    ] = "pinion",
    fault: Annotated[
        list[str] | None,
        typer.Option(
            "--fault", "-f", help="A fault of the model (broken:radius=33mm), repeatable."
        ),
    ] = None,
    grade: Annotated[
        str, typer.Option("--grade", help="ISO 1328-1 grade of the model's gears, or ideal.")
    ] = "6",
    fs: Annotated[
        str | None, typer.Option("--fs", help="The file's sampling rate, if it has none.")
    ] = None,
    output: Annotated[Path, typer.Option("--output", "-o", help="The HTML report.")] = Path(
        "gearvib-compare.html"
    ),
    as_json: Annotated[bool, typer.Option("--json", help="Print the comparison as JSON.")] = False,
) -> None:
    """A measured record beside the model of its pair, and where they agree.

    The pair is simulated at the measured speed, rate and duration (or --simulated is taken);
    both go through the same TSA, order spectrum, sidebands and indicators.
    """
    from ..config import load_config, pair_from_config, parse_fault
    from ..errors import ParameterError
    from ..report.compare import AGREE_DB
    from ..report.compare import compare as run_compare
    from ..units import parse_quantity

    pair = pair_from_config(load_config(config)) if config is not None else None
    faults = [parse_fault(f) for f in fault or []]
    g: int | None = None
    if grade.strip().lower() not in ("ideal", "none"):
        try:
            g = int(grade)
        except ValueError:
            g = 0
        if not 1 <= g <= 11:
            raise ParameterError("--grade", grade, "an ISO 1328-1 grade 1..11 or ideal")
    rate = None if fs is None else parse_quantity(fs, "frequency", "--fs")
    prepare_folder(output.parent, "--output")
    ch: str | int | None = channel
    if channel is not None and channel.isdigit():
        ch = int(channel)
    result = run_compare(
        measured, channel=ch, pair=pair, shaft=shaft, simulated=simulated, fs=rate, grade=g,
        faults=faults, out=output,
    )  # fmt: skip
    if as_json:
        typer.echo(json_text(result))
        return
    m = result["measured"]
    typer.echo(
        f"measured {Path(m['file']).name} ({m['channel']}): mesh order {m['mesh_order']:.2f}, "
        f"{m['revolutions']:.0f} revolutions; model: {result['simulated']['source']}"
    )
    for note in result["notes"]:
        typer.echo(f"note: {note}")
    typer.echo(f"{'quantity':<38} {'measured':>10} {'model':>10} {'diff dB':>8}")
    for r in result["rows"]:

        def f(v):
            return "-" if v is None or not math.isfinite(v) else f"{v:.3g}"

        mark = {True: "agrees", False: "differs", None: "undefined"}[r["agree"]]
        typer.echo(
            f"{r['quantity']:<38} {f(r['measured']):>10} {f(r['simulated']):>10} "
            f"{f(r['difference']):>8}  {mark}"
        )
    typer.echo(
        f"{result['agree']} of {len(result['rows'])} agree within {AGREE_DB:g} dB, "
        f"{result['disagree']} differ, {result['not_comparable']} undefined; wrote {result['report']}"
    )
