"""``gearvib info``: what a measured file holds, as gearvib reads it."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._output import json_text, status

#: What the reader's ``metadata["format"]`` means, in words.
_FORMATS = {
    "csv": "CSV text",
    "mat-v4": "MATLAB v4",
    "mat-v5": "MATLAB v5",
    "mat-v7.3": "MATLAB v7.3 (HDF5)",
    "wav": "WAV",
    "tdms": "NI TDMS",
    "uff58": "UFF dataset 58",
    "netcdf": "NetCDF/Zarr (gearvib)",
}

#: The rate gearvib falls back on to read a file that has none; reported as unknown.
_PLACEHOLDER_FS = 1.0


def register(app: typer.Typer) -> None:
    app.command("info")(info)


def info(
    files: Annotated[
        list[Path],
        typer.Argument(
            metavar="FILE", help="CSV(.gz), MAT, WAV, TDMS, UFF or NetCDF file(s) to describe."
        ),
    ],
    fs: Annotated[
        str | None,
        typer.Option(
            "--fs",
            help="Sampling rate, if the file has none (51200, 51.2khz); must agree with the "
            "file's otherwise.",
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the description as JSON.")] = False,
) -> None:
    """Format, channels and units, sampling rate and where it came from, samples, duration,
    and what the reader skipped (with the reason) of each FILE.

    A file without a sampling rate is listed with the rate unknown (give --fs to set it).
    """
    from ..units import parse_quantity

    rate = None if fs is None else parse_quantity(fs, "frequency", "fs")
    summaries = []
    for i, file in enumerate(files):
        count = f" ({i + 1} of {len(files)})" if len(files) > 1 else ""
        with status(f"reading {file.name}{count}"):
            summaries.append(_describe(file, rate))
    if as_json:
        typer.echo(json_text(summaries[0] if len(summaries) == 1 else summaries))
        return
    for summary in summaries:
        _print_one(summary)


def _describe(file: Path, rate: float | None) -> dict:
    from ..io import read_signal

    sig = read_signal(file, fs=rate, fs_default=_PLACEHOLDER_FS)
    meta = sig.metadata
    known = meta["fs_source"] != "default"
    undefined = {}
    if not known:
        why = "no sampling rate in the file; give --fs"
        undefined = {"fs": why, "duration_s": why}
    fmt = str(meta.get("format", ""))
    return {
        "file": str(file),
        "format": fmt,
        "format_name": _FORMATS.get(fmt, fmt),
        **({"layout": meta["layout"]} if "layout" in meta else {}),
        "channels": [{"name": c, "unit": u} for c, u in zip(sig.channels, sig.units, strict=True)],
        "n_channels": sig.n_channels,
        "fs": sig.fs if known else None,
        "fs_source": meta["fs_source"] if known else "unknown",
        "fs_origin": meta["fs_origin"] if known else None,
        "n_samples": sig.n_samples,
        "duration_s": sig.duration if known else None,
        "skipped": list(meta.get("skipped", [])),
        "units": {"fs": "Hz", "duration_s": "s"},
        "undefined": undefined,
    }


def _print_one(summary: dict) -> None:
    layout = f", {summary['layout']}" if summary.get("layout") else ""
    typer.echo(f"{summary['file']}: {summary['format_name']}{layout}")
    if summary["fs"] is None:
        rate = "fs unknown (no sampling rate in the file; give --fs)"
        duration = "duration unknown"
    else:
        where = "given with --fs" if summary["fs_source"] == "argument" else summary["fs_origin"]
        rate = f"fs {summary['fs']:g} Hz ({summary['fs_source']}: {where})"
        duration = f"duration {summary['duration_s']:g} s"
    typer.echo(f"  {rate}")
    typer.echo(f"  {summary['n_samples']} samples, {duration}")
    typer.echo(f"  {summary['n_channels']} channels:")
    width = max(len(c["name"]) for c in summary["channels"])
    for c in summary["channels"]:
        unit = f"[{c['unit']}]" if c["unit"] else "(no unit)"
        typer.echo(f"    {c['name']:<{width}}  {unit}")
    if summary["skipped"]:
        typer.echo(f"  skipped ({len(summary['skipped'])}):")
        for line in summary["skipped"]:
            typer.echo(f"    {line}")
    else:
        typer.echo("  skipped: nothing")
