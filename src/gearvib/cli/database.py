"""``gearvib database``: run a labelled sweep of fault cases, and summarise it."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from ._output import json_text, prepare_folder, write

db_app = typer.Typer(
    name="database",
    help="Fault databases: run a TOML sweep spec, summarise or export the result.",
    no_args_is_help=True,
    add_completion=False,
)


def register(app: typer.Typer) -> None:
    app.add_typer(db_app, name="database")


SpecArg = Annotated[
    str,
    typer.Argument(
        metavar="SPEC", help="A TOML sweep spec, or a preset: reference-table3 (the study's)."
    ),
]
DirArg = Annotated[Path, typer.Argument(metavar="DIR", help="A database folder.")]


@db_app.command("run")
def run(
    spec: SpecArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="The database folder.")],
    workers: Annotated[
        int | None, typer.Option("--workers", "-w", help="Processes (default: all cores).")
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="A Dask scheduler's address (tcp://host:8786): the cases run on its workers, "
            "which must see --out.",
        ),
    ] = None,
    dask: Annotated[
        bool, typer.Option("--dask", help="Run on a Dask LocalCluster of --workers processes.")
    ] = False,
    retry_failed: Annotated[
        bool, typer.Option("--retry-failed", help="Run the failed cases again.")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
) -> None:
    """Run the cases of SPEC not yet in --out (a stopped run resumes).

    A progress bar shows the rate, the time left and the failures; a summary follows.
    """
    import sys

    from ..database import load_spec
    from ..database import run as run_db
    from ..database.store import committed
    from ..errors import check_integer

    if workers is not None:
        check_integer("--workers", workers, 1, 4096)
    sp = load_spec(spec)
    prepare_folder(out)  # a folder that can be written to, before any case runs
    n = len(sp)
    already = sum(1 for s in committed(out).values() if s == "ok" or not retry_failed)
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    console = Console(stderr=True)
    failures = {"n": 0}
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rate]}"),
        TextColumn("failed {task.fields[failed]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console,
        disable=not sys.stderr.isatty(),
        transient=False,
    ) as bar:
        task = bar.add_task(sp.name, total=n, completed=already, rate="", failed=0)
        import time

        t0 = time.perf_counter()
        count = {"n": 0}

        def progress(record: dict) -> None:
            count["n"] += 1
            if record["status"] != "ok":
                failures["n"] += 1
            rate = count["n"] / max(time.perf_counter() - t0, 1e-9)
            bar.update(task, advance=1, rate=f"{rate:.1f} cases/s", failed=failures["n"])

        try:
            summary = run_db(
                sp,
                out,
                workers=workers,
                scheduler=scheduler,
                dask=dask,
                retry_failed=retry_failed,
                progress=progress,
            )
        except KeyboardInterrupt:
            done = sum(1 for s in committed(out).values() if s == "ok")
            typer.echo(
                f"gearvib: stopped: {done} of {n} cases committed in {out}; run the same "
                "command again to resume",
                err=True,
            )
            raise SystemExit(130) from None
    if as_json:
        typer.echo(json_text(dict(summary)))
        return
    typer.echo(
        f"{sp.name}: {summary['cases']} cases, {summary['done']} already done, "
        f"{summary['ran']} run ({summary['failed']} failed) in {summary['wall_time']:.1f} s, "
        f"{summary['rate']:.1f} simulated s per s; wrote {out}"
    )
    if summary["failed"]:
        typer.echo(
            f"gearvib: {summary['failed']} cases failed; their errors: gearvib database summary "
            f"{out} --failed",
            err=True,
        )
        raise SystemExit(1)


@db_app.command("summary")
def summary(
    folder: DirArg,
    table3: Annotated[
        bool,
        typer.Option(
            "--table3",
            help="The study's Table 3 layout: RMS increase, kurtosis and dominant sideband "
            "per fault and severity, beside the study's values.",
        ),
    ] = False,
    channel: Annotated[
        str | None, typer.Option("--channel", help="The channel (default the first).")
    ] = None,
    failed: Annotated[bool, typer.Option("--failed", help="List the failed cases.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the table as JSON.")] = False,
) -> None:
    """Indicator statistics per fault type and severity of the database in DIR."""
    from ..database import summary_table
    from ..database import table3 as t3
    from ..database.store import _table
    from ..errors import ParameterError

    if not (folder / "manifest.json").is_file():
        raise ParameterError("DIR", str(folder), "a gearvib database folder (with manifest.json)")
    if failed:
        df = _table(folder)
        bad = df[df["status"] != "ok"] if "status" in df else df
        for _, row in bad.iterrows():
            typer.echo(f"case {row['case']} ({row['fault_type']} {row['severity_display']}): "
                       f"{row['error']}")  # fmt: skip
        if bad.empty:
            typer.echo("no failed cases")
        return
    try:
        table = t3(folder, channel=channel) if table3 else summary_table(folder, channel=channel)
    except (ValueError, KeyError) as exc:
        raise ParameterError("DIR", str(folder), f"a database with indicators ({exc})") from None
    if as_json:
        rows = table.reset_index().to_dict(orient="records")
        typer.echo(json_text(rows))
        return
    typer.echo(_table3_text(table) if table3 else _summary_text(table))


def _fmt(v, spec: str) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        width = spec.split(".")[0]
        return format("-", ">" + width) if width else "-"
    return format(v, spec)


def _table3_text(t) -> str:
    head = (
        f"{'fault':<9} {'severity':<9} {'cases':>5}  {'RMS incr. %':>12} {'(study)':>8}  "
        f"{'kurtosis':>8} {'(study)':>8}  {'sideband dB':>11} {'(study)':>8}"
    )
    lines = [head, "-" * len(head)]
    for (kind, sev), r in t.iterrows():
        lines.append(
            f"{kind:<9} {sev:<9} {int(r['cases']):>5}  {_fmt(r['rms_increase_pct'], '12.2f')} "
            f"{_fmt(r['study_rms_pct'], '8.0f')}  {_fmt(r['kurtosis'], '8.2f')} "
            f"{_fmt(r['study_kurtosis'], '8.1f')}  {_fmt(r['sideband_db'], '11.1f')} "
            f"{_fmt(r['study_sideband_db'], '8.0f')}"
        )
    return "\n".join(lines)


def _summary_text(t) -> str:
    names = [c.removesuffix(" mean") for c in t.columns if c.endswith(" mean")]
    spread = t[[f"{n} std" for n in names]].notna().to_numpy().any()
    width = 20 if spread else 11

    def cell(m, s) -> str:
        text = _fmt(m, ".4g")
        if spread:
            text += " +- " + (_fmt(s, ".2g") if s == s else "-")
        return f"{text:>{width}}"

    head = f"{'fault':<9} {'severity':<9} {'cases':>5} {'failed':>6} " + " ".join(
        f"{n.removeprefix('raw_'):>{width}}" for n in names
    )
    lines = [head, "-" * len(head)]
    for (kind, sev), r in t.iterrows():
        cells = [cell(r[f"{n} mean"], r[f"{n} std"]) for n in names]
        lines.append(
            f"{kind:<9} {sev:<9} {int(r['cases']):>5} {int(r['failed']):>6} " + " ".join(cells)
        )
    return "\n".join(lines)


@db_app.command("export")
def export(
    folder: DirArg,
    output: Annotated[Path, typer.Argument(metavar="OUT.nc", help="The NetCDF file to write.")],
) -> None:
    """Export the committed cases of DIR to one NetCDF file."""
    from ..database import to_netcdf

    write(output, lambda tmp: to_netcdf(folder, tmp))
    typer.echo(f"wrote {output}")


@db_app.command("cases")
def cases(
    spec: SpecArg,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the cases' labels as JSON.")
    ] = False,
) -> None:
    """Check SPEC and list its cases (without running them)."""
    from ..database import load_spec

    sp = load_spec(spec)
    rows = [c.labels for c in sp.cases()]
    if as_json:
        typer.echo(json_text(rows))
        return
    typer.echo(f"{sp.name}: {len(rows)} cases, channels {', '.join(sp.channels)}, "
               f"{sp.duration:g} s at {sp.fs:g} Hz")  # fmt: skip
    for r in rows[:20]:
        typer.echo(
            f"{r['case']:>6} {r['fault_type']:<9} {r['severity_display']:<10} "
            f"{r['speed_rpm']:7.1f} rpm {r['torque']:6.1f} N m grade {r['grade']:>2} "
            f"snr {r['snr_db']:g} dB"
        )
    if len(rows) > 20:
        typer.echo(f"... and {len(rows) - 20} more")
