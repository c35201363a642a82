"""Reading a database back: statistics per fault and severity, and the study's Table 3 layout."""

from __future__ import annotations

import math
import os

import numpy as np

__all__ = ["summary_table", "table3", "TABLE3_STUDY", "INDICATORS_SHOWN"]

#: The study's Table 3 (section 4.3): RMS increase [%], kurtosis, dominant sideband [dB].
TABLE3_STUDY: dict[tuple[str, str], tuple[float, float, float]] = {
    ("crack", "0.5 mm"): (15.0, 4.2, -35.0),
    ("crack", "1.5 mm"): (45.0, 7.8, -28.0),
    ("crack", "3 mm"): (120.0, 15.3, -22.0),
    ("pitting", "5 %"): (8.0, 3.5, -40.0),
    ("pitting", "15 %"): (22.0, 4.1, -36.0),
    ("pitting", "30 %"): (55.0, 5.5, -31.0),
}

#: The indicators :func:`summary_table` shows by default (of the first channel).
INDICATORS_SHOWN = ("raw_rms", "raw_kurtosis", "sideband_db", "FM0", "FM4", "NA4")

_CONDITION = ["speed_rpm", "torque", "grade", "snr_db", "repeat"]


def _ok(df):
    if "status" not in df:
        raise ValueError("no cases in the table")
    return df[df["status"] == "ok"]


def _with_fault_label(df):
    """``fault``: the fault type, or ``type#entry`` where a type has several [[faults]] entries
    (a crack on each gear, at two angles), which are kept apart."""
    df = df.copy()
    if "fault_entry" not in df:
        df["fault_label"] = df["fault_type"]
        return df
    per_type = df.groupby("fault_type")["fault_entry"].nunique()
    df["fault_label"] = [
        k if per_type[k] == 1 else f"{k}#{e}"
        for k, e in zip(df["fault_type"], df["fault_entry"], strict=True)
    ]
    return df


def _first_channel(df) -> str:
    cols = [c for c in df.columns if c.endswith(".raw_rms")]
    if not cols:
        raise ValueError("no indicators in the table")
    return cols[0].removesuffix(".raw_rms")


def summary_table(out: str | os.PathLike, *, channel: str | None = None, indicators=None):
    """Indicator statistics per fault type and severity: count, then mean and standard deviation
    of each indicator over the cases (speeds, loads, errors, noise and repeats together).

    Parameters
    ----------
    out : path
        The database folder.
    channel : str, optional
        The channel (default the first).
    indicators : sequence of str, optional
        Indicator names (default :data:`INDICATORS_SHOWN`).

    Returns
    -------
    pandas.DataFrame
        Indexed by (fault_type, severity_display), with ``cases``, ``failed`` and
        ``<indicator> mean`` / ``<indicator> std`` columns.
    """
    from pathlib import Path

    import pandas as pd

    from .store import _table

    df = _with_fault_label(_table(Path(out)))
    ok = _ok(df)
    ch = channel or _first_channel(ok)
    names = list(indicators or INDICATORS_SHOWN)
    rows = []
    for (kind, sev), grp in df.groupby(["fault_label", "severity_display"], sort=False):
        good = grp[grp["status"] == "ok"]
        row = {"fault_type": kind, "severity": sev, "cases": len(good),
               "failed": int((grp["status"] != "ok").sum())}  # fmt: skip
        for n in names:
            col = f"{ch}.{n}"
            vals = good[col].to_numpy(float) if col in good else np.array([])
            row[f"{n} mean"] = float(np.mean(vals)) if vals.size else math.nan
            row[f"{n} std"] = float(np.std(vals)) if vals.size > 1 else math.nan
        rows.append(row)
    order = {"healthy": 0, "crack": 1, "pitting": 2}
    t = pd.DataFrame(rows)
    if len(t):
        sev_num = df.groupby(["fault_label", "severity_display"])["severity"].first()
        t["_o"] = [order.get(k.partition("#")[0], 9) for k in t["fault_type"]]
        t["_s"] = [sev_num.loc[(k, s)] for k, s in zip(t["fault_type"], t["severity"], strict=True)]
        t = t.sort_values(["_o", "fault_type", "_s"]).drop(columns=["_o", "_s"])
    return t.set_index(["fault_type", "severity"])


def table3(out: str | os.PathLike, *, channel: str | None = None):
    """The study's Table 3 from a database: per fault and severity the RMS increase over the
    healthy case of the same operating point [%], the kurtosis and the dominant sideband level
    [dB] of the raw record, averaged over operating points and repeats, beside the study's.

    Parameters
    ----------
    out : path
        The database folder (it needs healthy cases at the faulty cases' operating points).
    channel : str, optional
        The channel (default the first).

    Returns
    -------
    pandas.DataFrame
        Rows (fault_type, severity); columns ``rms_increase_pct``, ``kurtosis``,
        ``sideband_db`` and the study's ``study_rms_pct``, ``study_kurtosis``,
        ``study_sideband_db`` (NaN where the study gives none), and ``cases``.
    """
    from pathlib import Path

    import pandas as pd

    from .store import _table

    df = _with_fault_label(_ok(_table(Path(out))))
    ch = channel or _first_channel(df)
    rms, kurt, side = f"{ch}.raw_rms", f"{ch}.raw_kurtosis", f"{ch}.sideband_db"
    healthy = df[df["fault_type"] == "healthy"].set_index(_CONDITION)[rms]
    if healthy.empty:
        raise ValueError("table3 needs healthy cases at the faulty cases' operating points")
    rows = []
    faulty = df[df["fault_type"] != "healthy"]
    for (kind, sev), grp in faulty.groupby(["fault_label", "severity_display"], sort=False):
        keys = list(grp[_CONDITION].itertuples(index=False, name=None))
        base = np.array([healthy.get(k, math.nan) for k in keys], float)
        inc = 100.0 * (grp[rms].to_numpy(float) / base - 1.0)
        study = TABLE3_STUDY.get((kind, sev), (math.nan,) * 3)
        rows.append(
            {
                "fault_type": kind,
                "severity": sev,
                "_s": float(grp["severity"].iloc[0]),
                "cases": len(grp),
                "rms_increase_pct": float(np.nanmean(inc)) if np.isfinite(inc).any() else math.nan,
                "kurtosis": float(grp[kurt].mean()),
                "sideband_db": float(grp[side].mean()),
                "study_rms_pct": study[0],
                "study_kurtosis": study[1],
                "study_sideband_db": study[2],
            }
        )
    h = df[df["fault_type"] == "healthy"]
    rows.insert(
        0,
        {
            "fault_type": "healthy", "severity": "-", "_s": 0.0, "cases": len(h),
            "rms_increase_pct": 0.0, "kurtosis": float(h[kurt].mean()),
            "sideband_db": float(h[side].mean()), "study_rms_pct": math.nan,
            "study_kurtosis": math.nan, "study_sideband_db": math.nan,
        },
    )  # fmt: skip
    t = pd.DataFrame(rows)
    order = {"healthy": 0, "crack": 1, "pitting": 2}
    t["_o"] = [order.get(k.partition("#")[0], 9) for k in t["fault_type"]]
    t = t.sort_values(["_o", "fault_type", "_s"]).drop(columns=["_o", "_s"])
    return t.set_index(["fault_type", "severity"])
