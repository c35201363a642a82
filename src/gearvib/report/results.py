"""``gearvib report``: the report built from saved results (databases, simulated responses).

:func:`report_from` takes database folders (``gearvib database run``) and simulated responses
(the ``response.nc`` that ``gearvib simulate`` writes, or its folder) and writes one
self-contained HTML page: for a database, its indicator trends against the severity of each
fault, the Table 3 analogue and the statistics per fault; for a response, its first
revolutions, its spectra with the mesh harmonics and sidebands labelled, and its indicators.
The parameters of every result go at the end, so the report is reproducible.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from . import Report

__all__ = ["report_from", "TREND_INDICATORS"]

#: The indicators drawn against severity for a database: (column suffix, axis label).
TREND_INDICATORS = (
    ("raw_rms", "RMS [m/s$^2$]"),
    ("raw_kurtosis", "kurtosis"),
    ("sideband_db", "sideband [dB]"),
    ("FM4", "FM4"),
    ("NA4", "NA4"),
    ("M6A", "M6A"),
)


def _kind(path: Path) -> str:
    if path.is_dir() and (path / "manifest.json").is_file():
        return "database"
    if path.is_dir() and (path / "response.nc").is_file():
        return "response"
    if path.is_file() and path.suffix == ".nc":
        return "response"
    raise ParameterError(
        "RESULTS",
        str(path),
        "a database folder (gearvib database run) or a simulated response (response.nc, or "
        "the folder gearvib simulate wrote)",
    )


def _database_section(rep: Report, folder: Path) -> dict:
    import matplotlib.pyplot as plt

    from .. import database as gdb
    from ..database.store import _table

    ds = gdb.open(folder)
    name = ds.attrs["name"]
    s = rep.section(f"Database: {name}")
    df = _table(folder)
    ok = df[df["status"] == "ok"] if "status" in df else df
    channels = [str(c) for c in ds["channel"].values if str(c) != "tacho"]
    ch = channels[0]
    s.text.append(
        f"{len(ok)} committed cases ({int((df['status'] != 'ok').sum())} failed) of "
        f"{ds.sizes['sample'] / ds.attrs['fs']:g} s at {ds.attrs['fs']:g} Hz; channels "
        f"{', '.join(channels)}; indicators of {ch} below."
    )
    kinds = [k for k in dict.fromkeys(ok["fault_type"]) if k not in ("healthy", "missing")]
    healthy = ok[ok["fault_type"] == "healthy"]
    for kind in kinds:
        sub = ok[ok["fault_type"] == kind]
        field = str(sub["severity_field"].iloc[0])
        scale, unit = (1e3, "mm") if field in ("depth", "length", "width", "radius") else (1, "")
        if field == "area_fraction":
            scale, unit = 100.0, "%"
        fig, axes = plt.subplots(2, 3, figsize=(9.0, 5.0), layout="constrained")
        for ax, (key, label) in zip(axes.ravel(), TREND_INDICATORS, strict=True):
            col = f"{ch}.{key}"
            if col not in sub:
                ax.set_visible(False)
                continue
            g = sub.groupby("severity")[col].agg(["mean", "std"]).reset_index()
            x = g["severity"].to_numpy() * scale
            ax.errorbar(x, g["mean"], yerr=g["std"].fillna(0), fmt="o-", color="#1f3a5f",
                        ms=4, capsize=2)  # fmt: skip
            if len(healthy) and col in healthy:
                ax.axhline(healthy[col].mean(), color="#2e8b57", ls="--", lw=1, label="healthy")
            ax.set_xlabel(f"{kind} {field} [{unit}]" if unit else f"{kind} {field}")
            ax.set_ylabel(label)
        axes.ravel()[0].legend(fontsize=8)
        s.figure(fig, f"Indicators of {ch} against the {kind}'s {field} (mean and standard "
                      "deviation over operating points, errors, noise and repeats; dashed: "
                      "healthy).")  # fmt: skip
    out = {"name": name, "cases": len(ok)}
    if len(healthy):
        try:
            t3 = gdb.table3(folder, channel=ch)
        except (ValueError, KeyError):
            t3 = None
        if t3 is not None:
            rows = [{"fault": k, "severity": sev, "cases": int(r["cases"]),
                     "RMS increase [%]": r["rms_increase_pct"], "kurtosis": r["kurtosis"],
                     "sideband [dB]": r["sideband_db"], "study RMS [%]": r["study_rms_pct"],
                     "study kurtosis": r["study_kurtosis"],
                     "study sideband [dB]": r["study_sideband_db"]}
                    for (k, sev), r in t3.iterrows()]  # fmt: skip
            s.table(rows, "The Table 3 analogue (the study's values where it gives them)")
            out["table3"] = rows
    summ = gdb.summary_table(folder, channel=ch)
    rows = []
    for (k, sev), r in summ.iterrows():
        row = {"fault": k, "severity": sev, "cases": int(r["cases"])}
        for c in summ.columns:
            if c.endswith(" mean"):
                row[c.removesuffix(" mean")] = r[c]
        rows.append(row)
    s.table(rows, "Mean indicators per fault and severity")
    rep.parameters[f"database {name}"] = json.loads(ds.attrs["spec"])
    return out


def _response_section(rep: Report, path: Path) -> dict:
    import matplotlib.pyplot as plt
    import xarray as xr

    from ..plotting.signal import plot_analysis
    from ..signal import analyze_signal

    file = path / "response.nc" if path.is_dir() else path
    with xr.open_dataset(file) as ds:
        ds = ds.load()
    a = ds.attrs
    fs = float(a["fs"])
    z = int(a["pinion_teeth"])
    f_s = float(a["shaft_frequency"])
    title = a.get("faults") or "healthy"
    s = rep.section(f"Simulated response: {file.parent.name if path.is_dir() else file.stem}")
    s.text.append(
        f"{title}; {float(a['speed_rpm']):g} rpm, {float(a['torque']):g} N m, "
        f"{ds.sizes['time'] / fs:g} s at {fs:g} Hz."
    )
    acc = ds["acceleration"].sel(dof="y_p").values if "acceleration" in ds else None
    x = acc if acc is not None else ds["dte"].values
    unit = "m/s^2" if acc is not None else "m"
    t = np.arange(x.size) / fs
    shown = t < 4 / f_s
    fig, ax = plt.subplots(figsize=(7.5, 2.8), layout="constrained")
    ax.plot(t[shown] * 1e3, x[shown], lw=0.6, color="#1f3a5f")
    for r in range(5):
        ax.axvline(r / f_s * 1e3, color="#c0392b", lw=0.8, ls="--")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("pinion y acc. [m/s$^2$]" if acc is not None else "DTE [m]")
    s.figure(fig, "The first four revolutions; dashed: each revolution of the pinion (the "
                  "period of a pinion tooth's fault).")  # fmt: skip
    out = {"file": str(file)}
    if x.size >= 4 * fs / f_s:
        res = analyze_signal(x, fs, teeth=z, shaft_hz=f_s, track_speed=False)
        fig = plot_analysis(res, "spectrum", unit=unit).figure
        fig.set_size_inches(9.0, 5.6)
        s.figure(fig, "Spectra: raw and time-synchronously averaged, mesh harmonics and "
                      "sidebands labelled.")  # fmt: skip
        ind = {k: float(v) for k, v in res.indicators.items()}
        s.table([{"indicator": k, "value": v} for k, v in ind.items()], "Indicators")
        out["indicators"] = ind
    rep.parameters[f"response {file}"] = {k: str(v) for k, v in a.items()}
    return out


def report_from(
    results: list[str | os.PathLike], out: str | os.PathLike, *, title: str | None = None
) -> Path:
    """Build the report of saved results.

    Parameters
    ----------
    results : list of path
        Database folders and simulated responses (``response.nc`` or its folder).
    out : path
        The HTML file to write.
    title : str, optional
        The page's title.

    Returns
    -------
    Path
        The report.
    """
    import matplotlib

    matplotlib.use("Agg")
    if not results:
        raise ParameterError("RESULTS", [], "at least one database folder or response")
    paths = [Path(r) for r in results]
    kinds = [_kind(p) for p in paths]
    rep = Report(title or "gearvib report", ", ".join(p.name for p in paths))
    for p, k in zip(paths, kinds, strict=True):
        if k == "database":
            _database_section(rep, p)
        else:
            _response_section(rep, p)
    return rep.write(out)
