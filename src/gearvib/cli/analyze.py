"""``gearvib analyze``: condition indicators, sidebands and figures of measured signals.

A FILE is one record (all its channels sampled together). Several FILEs are separate records
by default; ``--files-are channels`` makes them the channels of one record (a DAQ that writes
one file per channel), as does a quoted glob (``'run1/*.mat'``); ``--files-are run`` makes
them records of one run in time order (NA4 and NB4 of each use the records before it).

The speed: from ``--tacho``; else tracked from the mesh phase, around ``--shaft-hz`` when it
is given (``--fixed-speed`` averages at it instead, and says what that lost), on one
reference channel (``--speed-channel``, default the channel whose mesh stands out most) whose
speed serves every channel of the record.
"""

from __future__ import annotations

import contextlib
import glob
import math
import warnings
from pathlib import Path
from typing import Annotated, Any

import typer

from ._output import json_text, prepare_folder, status

#: How several FILEs relate.
FILES_ARE = ("records", "channels", "run")
#: Indicators of the table printed for several channels (all are in the JSON and the CSV).
_TABLE = ("rms", "kurtosis", "FM0", "FM4", "NA4", "NB4", "energy_ratio", "sideband_index")


def register(app: typer.Typer) -> None:
    app.command("analyze")(analyze)


def analyze(
    files: Annotated[
        list[Path] | None,
        typer.Argument(
            help="CSV(.gz), MAT, WAV, TDMS, UFF or NetCDF file(s), or a quoted glob (alone: one "
            "record, a channel per file; with --files-are run: the run, in name order); none: a "
            "synthetic signal."
        ),
    ] = None,
    teeth: Annotated[
        int | None, typer.Option("--teeth", "-z", help="Teeth of the gear on the averaged shaft.")
    ] = None,
    mate_teeth: Annotated[
        int | None,
        typer.Option("--mate-teeth", help="Teeth of the mating gear (its sidebands are marked)."),
    ] = None,
    shaft_hz: Annotated[
        str | None,
        typer.Option(
            "--shaft-hz",
            help="Nominal shaft speed (30, 30hz, 1800rpm): the speed is tracked around it.",
        ),
    ] = None,
    fixed_speed: Annotated[
        bool,
        typer.Option(
            "--fixed-speed", help="Average at --shaft-hz as an exact speed (no tracking)."
        ),
    ] = False,
    mesh_hz: Annotated[
        str | None,
        typer.Option("--mesh-hz", help="Approximate mesh frequency, a hint (within 10 %)."),
    ] = None,
    tacho: Annotated[
        str | None, typer.Option("--tacho", help="Channel holding the tachometer signal.")
    ] = None,
    pulses_per_rev: Annotated[int, typer.Option(help="Tachometer pulses per revolution.")] = 1,
    fs: Annotated[
        str | None,
        typer.Option(
            "--fs",
            help="Sampling rate, if the file has none (51200, 51.2khz); must agree with the "
            "file's otherwise. Without any: frequencies in cycles per sample.",
        ),
    ] = None,
    channel: Annotated[
        str | None,
        typer.Option(
            "--channel",
            help="Channel(s) to analyse: a name, a comma list, or 'all' (default: the first).",
        ),
    ] = None,
    speed_channel: Annotated[
        str | None,
        typer.Option(
            "--speed-channel",
            help="Reference channel the speed is tracked on (default: the analysed channel "
            "whose mesh line stands out most).",
        ),
    ] = None,
    files_are: Annotated[
        str,
        typer.Option(
            "--files-are",
            help="Several FILEs are: 'records' (each on its own), 'channels' (of one record), "
            "or 'run' (records in time order; NA4 and NB4 use the earlier ones).",
        ),
    ] = "records",
    points_per_rev: Annotated[int | None, typer.Option(help="Samples per revolution.")] = None,
    fmax: Annotated[
        str | None,
        typer.Option(
            "--fmax", help="Upper frequency of the spectrum figure (default: from the data)."
        ),
    ] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the figures.")] = Path(
        "gearvib-out"
    ),
    as_json: Annotated[bool, typer.Option("--json", help="Print the results as JSON.")] = False,
    plot: Annotated[
        bool, typer.Option(help="Write the PNG figures and the table indicators.csv.")
    ] = True,
) -> None:
    """Time-synchronous average, spectra, sidebands and gear condition indicators of FILE(S).

    The speed comes from --tacho, else it is tracked from the mesh frequency (which needs
    --teeth), around --shaft-hz when given; the output says how the tracked speed compares
    with the nominal one and warns when they disagree. Without FILE, analyses a built-in
    synthetic 23-tooth signal at 30 Hz.
    """
    from ..errors import ParameterError, check_integer, check_range
    from ..units import parse_quantity

    with _as_flags():
        rate0 = (
            None if fs is None else check_range("fs", parse_quantity(fs, "frequency", "fs"), 0.0)
        )
        nominal = None if shaft_hz is None else _speed(shaft_hz)
    hint = None if mesh_hz is None else parse_quantity(mesh_hz, "frequency", "--mesh-hz")
    top = None if fmax is None else parse_quantity(fmax, "frequency", "--fmax")
    if top is not None:
        check_range("--fmax", top, 0.0)
    if mate_teeth is not None:
        check_integer("--mate-teeth", mate_teeth, 1)
    if hint is not None and tacho is not None:
        raise ParameterError(
            "--mesh-hz", mesh_hz, "no hint with --tacho (the tacho gives the speed)"
        )
    if tacho is not None and shaft_hz is not None:
        raise ParameterError("--tacho/--shaft-hz", "both", "one speed source")
    if fixed_speed and nominal is None:
        raise ParameterError("--fixed-speed", True, "a speed to fix: give --shaft-hz")
    if files_are not in FILES_ARE:
        raise ParameterError("--files-are", files_are, "one of " + ", ".join(FILES_ARE))
    if tacho is not None and speed_channel is not None:
        raise ParameterError("--speed-channel", speed_channel, "no reference with --tacho")
    if plot:
        prepare_folder(out)  # before the analysis
    options = {
        "teeth": teeth,
        "nominal": nominal,
        "fixed": fixed_speed,
        "hint": hint,
        "tacho": tacho,
        "pulses_per_rev": pulses_per_rev,
        "points_per_rev": points_per_rev,
    }
    records = _records(list(files or []), files_are, rate0, options, channel)
    history: dict[str, tuple[list[float], list[float]]] = {}
    results: list[tuple[dict, Any]] = []
    notes: list[str] = []
    for i, record in enumerate(records):
        count = f" ({i + 1} of {len(records)})" if len(records) > 1 else ""
        with status(f"analysing {record['label']}{count}"), _as_flags():
            done, said = _analyze_record(
                record, options, channel, speed_channel, history, files_are == "run"
            )
        results.extend(done)
        notes.extend(n for n in said if n not in notes)
    style = {"fmax": top, "mate_teeth": mate_teeth}
    if plot:  # every record read and analysed before the first figure is written
        from ._figures import save_analysis_figures

        for summary, result in results:
            unit = "Hz" if summary["fs"] is not None else "cycles/sample"
            paths = save_analysis_figures(
                result, out, stem=summary["_stem"], unit=summary["_unit"],
                frequency_unit=unit, **style,
            )  # fmt: skip
            summary["figures"] = [str(p) for p in paths]
        summary_table = _write_table(out, [s for s, _ in results])
    for note in notes:
        typer.echo(f"gearvib: warning: {note}", err=True)
    if as_json:
        payload = [{k: v for k, v in s.items() if not k.startswith("_")} for s, _ in results]
        typer.echo(json_text(payload[0] if len(payload) == 1 else payload))
        return
    _print(results, mate_teeth)
    if plot:
        typer.echo(f"wrote {summary_table}")


def _speed(text: str) -> float:
    """A speed in Hz from ``30``, ``30hz`` or ``1800rpm``."""
    from ..units import parse_quantity

    sh = text.strip().lower()
    # rpm and Hz are both speeds; parse_quantity("speed") returns rad/s
    if sh[-1:].isalpha():
        return parse_quantity(sh, "speed", "shaft_hz") / (2 * math.pi)
    return parse_quantity(sh, "frequency", "shaft_hz")


#: The API's parameter names -> the flags that set them, for errors in the user's terms.
_FLAGS = {
    "teeth": "--teeth",
    "shaft_hz": "--shaft-hz",
    "tacho": "--tacho",
    "pulses_per_rev": "--pulses-per-rev",
    "fs": "--fs",
    "channel": "--channel",
    "points_per_rev": "--points-per-rev",
    "mesh_hz": "--mesh-hz",
    "fmax": "--fmax",
    "mate_teeth": "--mate-teeth",
    "channels": "--channel",
    "speed_channel": "--speed-channel",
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


def _expand(path: Path) -> list[Path] | None:
    """The files a quoted glob names (sorted), or None when ``path`` is not a glob."""
    text = str(path)
    if path.exists() or not any(c in text for c in "*?["):
        return None
    found = sorted(Path(p) for p in glob.glob(text))
    if not found:
        raise FileNotFoundError(f"{text}: no file matches")
    return found


def _label(paths: list[Path]) -> str:
    stems = [p.name.split(".")[0] for p in paths]
    if len(stems) == 1:
        return stems[0]
    prefix = stems[0]
    for s in stems[1:]:
        while not s.startswith(prefix):
            prefix = prefix[:-1]
    return (prefix.rstrip("_-. ") or "record") + f"_{len(stems)}files"


def _records(files, files_are, rate, options, channel) -> list[dict]:
    """The records to analyse: each a label, its Signal (or None for the synthetic one) and
    whether its sampling rate is known."""
    from ..errors import ParameterError
    from ..io import join_channels, read_signal

    if not files:
        if options["tacho"] is not None:
            raise ParameterError("--tacho", options["tacho"], "a channel of FILE (no FILE given)")
        if channel is not None:
            raise ParameterError("--channel", channel, "a channel of FILE (no FILE given)")
        return [{"label": "synthetic", "signal": None, "known": True, "paths": []}]
    if options["teeth"] is None:
        raise ParameterError("--teeth", None, "the tooth count of the gear to analyse")
    groups: list[list[Path]] = []
    for f in files:
        found = _expand(f)
        if found is None:
            groups.append([f])
        elif (files_are == "records" and len(files) == 1) or files_are == "channels":
            groups.append(found)  # a quoted glob alone: the channels of one record
        else:
            groups.extend([p] for p in found)  # records, or a run in time order
    if files_are == "channels":
        groups = [[p for g in groups for p in g]]
    records = []
    for paths in groups:
        with status(
            f"reading {paths[0].name}" + (f" (+{len(paths) - 1})" if len(paths) > 1 else "")
        ):
            parts = [read_signal(p, fs=rate, fs_default=1.0) for p in paths]
        known = {p.metadata.get("fs_source") != "default" for p in parts}
        if len(known) > 1:
            raise ParameterError(
                "--fs", None, "a rate for every file of the record (some files give none)"
            )
        sig = parts[0] if len(parts) == 1 else join_channels(parts)
        records.append(
            {"label": _label(paths), "signal": sig, "known": known.pop(), "paths": paths}
        )
    return records


def _analyze_record(record, options, channel, speed_channel, history, run):
    """Analyse the chosen channels of one record (:func:`gearvib.signal.analyze_channels`);
    return (summary, result) pairs and the speed warnings."""
    from ..io import Signal
    from ..signal.analysis import SpeedWarning, synthetic_gear_signal
    from ..signal.record import analyze_channels

    sig = record["signal"]
    teeth = options["teeth"]
    nominal = options["nominal"]
    if sig is None:  # the built-in synthetic signal
        teeth = 23 if teeth is None else teeth
        rate = 51200.0
        x = synthetic_gear_signal(fs=rate, duration=2.0, teeth=teeth, shaft_hz=30.0)
        sig = Signal(x, rate, ("synthetic",), metadata={"fs_origin": "synthetic"})
        nominal = 30.0 if nominal is None else nominal
        source = ""
    else:
        source = ", ".join(str(p) for p in record["paths"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpeedWarning)  # printed by the command, once
        done = analyze_channels(
            sig,
            teeth=teeth,
            channels=channel,
            shaft_hz=nominal,
            track_speed=False if options["fixed"] else None,
            speed_channel=speed_channel,
            mesh_hz=options["hint"],
            tacho=options["tacho"],
            pulses_per_rev=options["pulses_per_rev"],
            points_per_rev=options["points_per_rev"],
            earlier=history if run else None,
        )
    pairs = []
    several = len(done) > 1
    for name, result in done.results.items():
        past_r, past_e = history.setdefault(name, ([], [])) if run else ([], [])
        position = len(past_r)
        if run:
            vr, ve = result.run_variances()
            past_r.append(vr)
            past_e.append(ve)
        unit = sig.units[sig.index(name)] or None
        stem = record["label"] + (f"_{_safe(name)}" if several else "")
        pairs.append((_summary(record, source, name, unit, stem, position, result), result))
    notes = list(done.warnings)
    if not record["known"]:  # the analysis ran at fs = 1: its "Hz" are cycles per sample
        notes = [n.replace(" Hz", " cycles/sample") for n in notes]
    return pairs, [f"{record['label']}: {n}" for n in notes]


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)


def _units(unit: str, frequency: str) -> dict:
    """The unit of each number of the summary ("" when dimensionless or unknown)."""
    from ..signal.indicators import INDICATOR_NAMES

    out = {"fs": "Hz", "shaft_hz": frequency, "mesh_hz": frequency}
    for name in INDICATOR_NAMES:
        out[f"indicators.{name}"] = unit if name in ("rms", "peak", "peak_to_peak") else ""
    for key in ("shaft_hz", "nominal_hz", "tracked_hz", "revolution_hz_min", "revolution_hz_max"):
        out[f"speed.{key}"] = frequency
    out["sidebands.frequency_hz"] = frequency
    out["sidebands.amplitude"] = unit
    out["sidebands.level_db"] = "dB"
    return out


def _summary(record, source, name, unit, stem, position, result) -> dict:
    known = record["known"]
    frequency = "Hz" if known else "cycles/sample"
    summary = {
        "file": source or None,
        "record": record["label"],
        "channel": name,
        "run_position": position,
        **result.summary(),
        "figures": [],
        "_source": f"{source} [{name}]" if source else "synthetic (23 teeth, 30 Hz, fault 0.3)",
        "_unit": unit,
        "_stem": stem,
        "_known": known,
        "units": _units(unit or "", frequency),
    }
    if not known:
        summary["fs"] = None
        summary["undefined"]["fs"] = (
            "no sampling rate in the file (give --fs): frequencies are in cycles per sample"
        )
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
    return summary


def _write_table(out: Path, summaries: list[dict]) -> Path:
    """``indicators.csv``: a row per analysed channel, every indicator and the speed."""
    import csv

    from ..signal.indicators import INDICATOR_NAMES
    from ._output import write

    speed_keys = ("source", "shaft_hz", "nominal_hz", "tracked_hz", "deviation", "spread",
                  "fixed_speed_retention", "reference")  # fmt: skip
    header = ["record", "channel", "fs", "teeth", "n_revolutions",
              *(f"speed_{k}" for k in speed_keys), "mesh_coherence_1",
              *INDICATOR_NAMES]  # fmt: skip

    def cell(v):
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return ""
        return f"{v:.9g}" if isinstance(v, float) else v

    def writer(path: Path) -> None:
        with open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for s in summaries:
                sp = s["speed"]
                coherence = sp.get("mesh_coherence") or [None]
                w.writerow(
                    [cell(s["record"]), cell(s["channel"]), cell(s["fs"]), cell(s["teeth"]),
                     cell(s["n_revolutions"]), *(cell(sp.get(k)) for k in speed_keys),
                     cell(coherence[0]),
                     *(cell(s["indicators"][k]) for k in INDICATOR_NAMES)]
                )  # fmt: skip

    return write(out / "indicators.csv", writer)


def _speed_line(summary: dict, result) -> str:
    sp = result.speed
    unit = "Hz" if summary["_known"] else "cycles/sample"
    parts = [f"shaft {result.shaft_hz:.6g} {unit} ({sp['source']}"]
    if sp.get("reference"):
        parts[0] += f" on {sp['reference']}, mesh harmonic {sp['harmonic_tracked']}"
    parts[0] += ")"
    if sp.get("nominal_hz") is not None:
        dev = sp.get("deviation")
        shown = f", {dev:+.3%} from it" if dev is not None else ""
        parts.append(f"nominal {sp['nominal_hz']:.6g} {unit}{shown}")
    if sp.get("revolution_hz_min") is not None:
        parts.append(
            f"revolutions {sp['revolution_hz_min']:.6g} .. {sp['revolution_hz_max']:.6g} "
            f"{unit} (spread {sp['spread']:.2%})"
        )
    coherence = sp.get("mesh_coherence") or []
    if coherence:
        shown = ", ".join(f"{c:.3f}" for c in coherence)
        parts.append(f"mesh harmonics kept by the average (phase coherence) {shown}")
    kept = sp.get("fixed_speed_retention")
    if kept is not None and math.isfinite(kept):
        parts.append(f"a fixed-speed average would keep {kept:.0%} of the mesh")
    return "speed: " + "; ".join(parts)


def _print(results, mate_teeth) -> None:
    by_record: dict[str, list] = {}
    for summary, result in results:
        by_record.setdefault(summary["record"], []).append((summary, result))
    for pairs in by_record.values():
        if len(pairs) == 1:
            _print_one(*pairs[0], mate_teeth)
        else:
            _print_table(pairs)


def _rate(summary: dict, result) -> str:
    return f"fs {result.fs:g} Hz" if summary["_known"] else "fs unknown (cycles per sample)"


def _print_one(summary, result, mate_teeth):
    table = result.sidebands
    unit = "Hz" if summary["_known"] else "cycles/sample"
    typer.echo(
        f"{summary['_source']}: {_rate(summary, result)}, mesh {result.mesh_hz:.6g} {unit}, "
        f"{result.tsa.n_revolutions} revolutions"
        + (f", record {summary['run_position'] + 1} of the run" if summary["run_position"] else "")
    )
    typer.echo(_speed_line(summary, result))
    if mate_teeth:
        typer.echo(
            f"mating gear: {mate_teeth} teeth, shaft {result.mesh_hz / mate_teeth:.6g} {unit}"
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


def _print_table(pairs) -> None:
    summary, result = pairs[0]
    typer.echo(
        f"{summary['record']}: {_rate(summary, result)}, {len(pairs)} channels, "
        f"mesh {result.mesh_hz:.6g}, {result.tsa.n_revolutions} revolutions"
        + (f", record {summary['run_position'] + 1} of the run" if summary["run_position"] else "")
    )
    typer.echo(_speed_line(summary, result))
    width = max(len("channel"), *(len(s["channel"]) for s, _ in pairs))
    head = f"  {'channel':<{width}}  {'coher.':>6}" + "".join(f"  {k[:10]:>10}" for k in _TABLE)
    typer.echo(head)
    reasons: dict[str, str] = {}
    for s, r in pairs:
        coherence = (r.speed.get("mesh_coherence") or [math.nan])[0]
        cells = []
        for k in _TABLE:
            v = r.indicators[k]
            if math.isfinite(v):
                cells.append(f"  {v:>10.4g}")
            else:
                why = r.indicators.undefined.get(k, "not defined for this input")
                reasons.setdefault(f"{k}: {why}", "")
                cells.append(f"  {'-':>10}")
        typer.echo(f"  {s['channel']:<{width}}  {coherence:>6.3f}" + "".join(cells))
    for why in reasons:
        typer.echo(f"  - {why}")
