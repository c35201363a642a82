"""``gearvib analyze``: condition indicators, sidebands and figures of a measured signal."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path
from typing import Annotated

import typer

from ._output import json_text, prepare_folder, status


def register(app: typer.Typer) -> None:
    app.command("analyze")(analyze)


def analyze(
    files: Annotated[
        list[Path] | None,
        typer.Argument(
            help="CSV(.gz), MAT, WAV, TDMS or UFF file(s); several: one run in time order (NA4 "
            "and NB4 use the earlier records); none: a synthetic signal."
        ),
    ] = None,
    teeth: Annotated[
        int | None, typer.Option("--teeth", "-z", help="Teeth of the gear on the averaged shaft.")
    ] = None,
    shaft_hz: Annotated[
        str | None, typer.Option("--shaft-hz", help="Nominal shaft speed (30, 30hz, 1800rpm).")
    ] = None,
    tacho: Annotated[
        str | None, typer.Option("--tacho", help="Channel holding the tachometer signal.")
    ] = None,
    pulses_per_rev: Annotated[int, typer.Option(help="Tachometer pulses per revolution.")] = 1,
    fs: Annotated[
        str | None,
        typer.Option("--fs", help="Sampling rate, if the file has none (51200, 51.2khz)."),
    ] = None,
    channel: Annotated[
        str | None, typer.Option("--channel", help="Channel to analyse (default: the first).")
    ] = None,
    points_per_rev: Annotated[int | None, typer.Option(help="Samples per revolution.")] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the figures.")] = Path(
        "gearvib-out"
    ),
    as_json: Annotated[bool, typer.Option("--json", help="Print the indicators as JSON.")] = False,
    plot: Annotated[bool, typer.Option(help="Write the PNG figures.")] = True,
) -> None:
    """Time-synchronous average, spectra, sidebands and gear condition indicators of FILE(S).

    Several files are one run in time order: NA4 and NB4 of each record use the variances of
    the records before it (Zakrajsek 1993), and --json prints a list.

    The speed comes from --tacho, else --shaft-hz, else it is tracked from the mesh frequency
    (which needs --teeth). Without FILE, analyses a built-in synthetic 23-tooth signal at 30 Hz.
    """
    from ..errors import ParameterError
    from ..units import parse_quantity

    rate0 = None if fs is None else parse_quantity(fs, "frequency", "fs")
    speed = None
    if shaft_hz is not None:
        sh = shaft_hz.strip().lower()
        # rpm and Hz are both speeds; parse_quantity("speed") returns rad/s
        speed = (
            parse_quantity(sh, "speed", "shaft_hz") / (2 * math.pi)
            if sh[-1:].isalpha()
            else parse_quantity(sh, "frequency", "shaft_hz")
        )
    if tacho is not None and shaft_hz is not None:
        raise ParameterError("--tacho/--shaft-hz", "both", "one speed source")
    if plot:
        prepare_folder(out)  # before the analysis
    paths = list(files or [])
    history_r: list[float] = []
    history_e: list[float] = []
    summaries = []
    for i, file in enumerate(paths or [None]):
        what = "the synthetic signal" if file is None else f"{file.name}"
        count = f" ({i + 1} of {len(paths)})" if len(paths) > 1 else ""
        with status(f"analysing {what}{count}"), _as_flags():
            summary, result = _analyze_one(
                file,
                teeth,
                speed,
                tacho,
                pulses_per_rev,
                rate0,
                channel,
                points_per_rev,
                out,
                plot,
                history_r,
                history_e,
            )
        vr, ve = result.run_variances()
        history_r.append(vr)
        history_e.append(ve)
        summaries.append((summary, result))
    if plot:  # every file read and analysed before the first figure is written
        from ._figures import save_analysis_figures

        for summary, result in summaries:
            save_analysis_figures(result, out, stem=summary["_stem"], unit=summary["_unit"])
    if as_json:
        payload = [{k: v for k, v in s.items() if not k.startswith("_")} for s, _ in summaries]
        typer.echo(json_text(payload[0] if len(payload) == 1 else payload))
        return
    for summary, result in summaries:
        _print_one(summary, result)


#: The API's parameter names -> the flags that set them, for errors in the user's terms.
_FLAGS = {
    "teeth": "--teeth",
    "shaft_hz": "--shaft-hz",
    "tacho": "--tacho",
    "pulses_per_rev": "--pulses-per-rev",
    "fs": "--fs",
    "channel": "--channel",
    "points_per_rev": "--points-per-rev",
}


@contextlib.contextmanager
def _as_flags():
    """Errors of the analysis under the flag's name when a flag set the parameter."""
    from ..errors import ParameterError

    try:
        yield
    except ParameterError as exc:
        if exc.name in _FLAGS:
            raise ParameterError(_FLAGS[exc.name], exc.value, exc.allowed) from None
        raise


#: Indicators in the signal's own unit; the others are ratios (dimensionless).
_IN_SIGNAL_UNITS = ("rms", "peak", "peak_to_peak")


def _units(unit: str) -> dict:
    """The unit of each number of the summary ("" when dimensionless or unknown)."""
    from ..signal.indicators import INDICATOR_NAMES

    out = {"fs": "Hz", "shaft_hz": "Hz", "mesh_hz": "Hz"}
    for name in INDICATOR_NAMES:
        out[f"indicators.{name}"] = unit if name in _IN_SIGNAL_UNITS else ""
    out["sidebands.frequency_hz"] = "Hz"
    out["sidebands.amplitude"] = unit
    out["sidebands.level_db"] = "dB"
    return out


def _figure_kinds() -> tuple[str, ...]:
    from ..plotting.signal import ANALYSIS_FIGURES

    return tuple(ANALYSIS_FIGURES)


def _analyze_one(
    file,
    teeth,
    speed,
    tacho,
    pulses_per_rev,
    rate,
    channel,
    points_per_rev,
    out,
    plot,
    history_r,
    history_e,
):
    from ..errors import ParameterError
    from ..io import read_signal
    from ..signal.analysis import analyze_signal, synthetic_gear_signal

    if file is None:
        teeth = 23 if teeth is None else teeth
        rate = 51200.0 if rate is None else rate
        if speed is None and tacho is None:
            speed = 30.0
        x = synthetic_gear_signal(fs=rate, duration=2.0, teeth=teeth, shaft_hz=30.0)
        name, tach_data, source = "synthetic", None, "synthetic (23 teeth, 30 Hz, fault 0.3)"
        unit = None
        if tacho is not None:
            raise ParameterError("--tacho", tacho, "a channel of FILE (no FILE given)")
        if channel is not None:
            raise ParameterError("--channel", channel, "a channel of FILE (no FILE given)")
    else:
        if teeth is None:
            raise ParameterError("--teeth", None, "the tooth count of the gear to analyse")
        sig = read_signal(file, fs=rate)
        if tacho is not None:
            try:
                sig.index(tacho)
            except ParameterError as exc:
                raise ParameterError("--tacho", tacho, exc.allowed) from None
        others = [i for i in range(sig.n_channels) if tacho is None or i != sig.index(tacho)]
        if channel is None and not others:
            raise ParameterError(
                "--tacho",
                tacho,
                f"a channel other than the only one of {file.name} (no signal left)",
            )
        ch = sig.index(channel) if channel is not None else others[0]
        x = sig.data[:, ch]
        tach_data = None if tacho is None else sig.channel(tacho)
        rate, name, unit = sig.fs, sig.channels[ch], sig.units[ch] or None
        source = f"{file} [{name}]"
    result = analyze_signal(
        x,
        rate,
        teeth=teeth,
        shaft_hz=speed,
        tacho=tach_data,
        pulses_per_rev=pulses_per_rev,
        points_per_rev=points_per_rev,
        residual_variances=history_r,
        envelope_variances=history_e,
    )
    figures = []
    stem = None
    if plot:
        stem = file.name.split(".")[0] if file else "synthetic"
        figures = [out / f"{stem}_{kind}.png" for kind in _figure_kinds()]
    summary = {
        "file": str(file) if file else None,
        "channel": name,
        "run_position": len(history_r),
        **result.summary(),
        "figures": [str(p) for p in figures],
        "_source": source,
        "_rate": rate,
        "_unit": unit,
        "_stem": stem,
        "units": _units(unit or ""),
    }
    table = result.sidebands
    summary["sidebands"] = {
        "relative_to": table.attrs["relative_to"],
        "rows": [
            {
                "harmonic": int(r.harmonic),
                "sideband": int(r.sideband),
                "order": float(r.position),
                "frequency_hz": float(r.frequency_hz),
                "amplitude": float(r.amplitude),
                "level_db": float(r.level_db),
            }
            for r in table.itertuples()
        ],
    }
    return summary, result


def _print_one(summary, result):
    source, rate = summary.pop("_source"), summary.pop("_rate")
    table = result.sidebands
    typer.echo(
        f"{source}: fs {rate:g} Hz, shaft {result.shaft_hz:.5g} Hz ({result.tsa.source}),"
        f" mesh {result.mesh_hz:.5g} Hz, {result.tsa.n_revolutions} revolutions"
        + (f", record {summary['run_position'] + 1} of the run" if summary["run_position"] else "")
    )
    width = max(len(k) for k in result.indicators)
    for k, v in result.indicators.items():
        why = getattr(result.indicators, "undefined", {}).get(k, "not defined for this input")
        shown = f"{v:.6g}" if math.isfinite(v) else f"undefined: {why}"
        typer.echo(f"  {k:<{width}}  {shown}")
    first = table[table["harmonic"] == 1]
    typer.echo(f"sidebands of 1 x mesh ({table.attrs['relative_to']}):")
    for r in first.itertuples():
        typer.echo(
            f"  {r.sideband:+d}  order {r.position:g}  {r.amplitude:.4g}  "
            + (f"{r.level_db:7.2f} dB" if math.isfinite(r.level_db) else "undefined (no carrier)")
        )
    for p in summary["figures"]:
        typer.echo(f"wrote {p}")
