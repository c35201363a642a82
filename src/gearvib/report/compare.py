"""``gearvib compare``: a measured record beside the model of its gear pair, through the same
processing.

:func:`compare` reads a measured channel, finds its mesh and shaft speed from the signal (tracked
TSA; a tacho or the file's rate where they exist), simulates the given pair at that speed, with
that many samples per revolution and that many revolutions (or takes a simulated response), and
puts both through the same analysis: TSA on the measured shaft (the measurement's speed tracked
from its mesh phase, the model's known), order spectrum, sideband table and indicators. It reports, in numbers, where they agree and where they do not: the mesh
harmonics' ratios, the first sidebands and the indicators, each as measured, simulated and their
difference, and writes a report with the overlaid order spectra and both averaged revolutions.

Where the file gives no sampling rate, the comparison is in shaft orders: the model runs at its
nominal speed with the measured samples per revolution, and the report says so.
"""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from . import Report

__all__ = ["compare", "AGREE_DB", "COMPARED_INDICATORS"]

#: Two levels agree when within this many dB (a factor of 2 in amplitude).
AGREE_DB = 6.0
#: The indicators compared (those of :func:`gearvib.signal.analyze_signal`).
COMPARED_INDICATORS = ("crest_factor", "kurtosis", "FM0", "FM4", "NA4", "M6A", "energy_ratio")


def _db(a: float, b: float) -> float:
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(20 * np.log10(a / b)) if a > 0 and b > 0 else math.nan


def _harmonics(res, n: int) -> list[float]:
    orders, amp = res.orders, res.order_spectrum
    z = res.teeth
    return [float(amp[np.argmin(np.abs(orders - k * z))]) for k in range(1, n + 1)]


def _first_sidebands(res, harmonics: int) -> dict[str, float]:
    t = res.sidebands
    out = {}
    for k in range(1, harmonics + 1):
        for s in (-1, 1):
            row = t[(t["harmonic"] == k) & (t["sideband"] == s)]
            if len(row):
                out[f"{k} x mesh {s:+d}"] = float(row["level_db"].iloc[0])
    return out


def _analyze(x, fs, teeth, shaft_hz=None):
    from ..signal import analyze_signal

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if shaft_hz is None:  # the measurement: the speed tracked from the mesh phase
            return analyze_signal(x, fs, teeth=teeth)
        # the model: its speed is known exactly (its mesh line may be weaker than a harmonic)
        return analyze_signal(x, fs, teeth=teeth, shaft_hz=shaft_hz, track_speed=False)


def compare(
    measured: str | os.PathLike,
    *,
    channel: str | int | None = None,
    pair=None,
    shaft: str = "pinion",
    simulated: str | os.PathLike | None = None,
    fs: float | None = None,
    torque: float = 20.0,
    grade: int | None = 6,
    faults=(),
    out: str | os.PathLike | None = None,
    harmonics: int = 5,
) -> dict:
    """Compare a measured record with the model of its pair (see the module's description).

    Parameters
    ----------
    measured : path
        The measured file (any format :func:`gearvib.read_signal` reads).
    channel : str or int, optional
        Its vibration channel (default the first).
    pair : GearPair, optional
        The pair (default the reference pair).
    shaft : {"pinion", "gear"}
        Which gear's shaft the measured mesh order belongs to (the averaged shaft).
    simulated : path, optional
        A simulated response (``response.nc``, or the folder ``gearvib simulate`` wrote) to
        compare instead of simulating here.
    fs : float, optional
        The measured file's sampling rate [Hz], where it has none.
    torque : float
        Pinion torque of the simulation [N m].
    grade : int or None
        ISO 1328-1 grade of both model gears' errors (default 6; None: ideal gears).
    faults : sequence of ToothFault
        Faults of the model (a broken tooth to compare with a broken-tooth record).
    out : path, optional
        An HTML report to write.
    harmonics : int
        Mesh harmonics compared.

    Returns
    -------
    dict
        ``measured`` and ``simulated`` (speed, samples per revolution, revolutions), ``rows``
        (quantity, measured, simulated, difference, agree), ``agree`` and ``disagree`` counts,
        ``orders_only`` (True when the file has no rate), and ``report`` when written.
    """
    from ..examples import reference_pair
    from ..io import read_signal

    if shaft not in ("pinion", "gear"):
        raise ParameterError("--shaft", shaft, "pinion or gear")
    pair = pair or reference_pair()
    z = pair.pinion.teeth if shaft == "pinion" else pair.gear.teeth
    sig = read_signal(measured, fs=fs, fs_default=1.0)
    orders_only = sig.metadata.get("fs_source") == "default"
    ch = sig.channels[0] if channel is None else channel
    try:
        x = sig.channel(ch)
    except (KeyError, IndexError, ParameterError):
        raise ParameterError("--channel", ch, "one of " + ", ".join(sig.channels)) from None
    from ..signal import estimate_mesh_frequency

    fm = estimate_mesh_frequency(x, sig.fs)
    res_m = _analyze(x, sig.fs, z)
    f_shaft = res_m.shaft_hz
    samples_per_rev = sig.fs / f_shaft
    revs = x.size / samples_per_rev
    notes = []
    # the measured mesh is the model's: the strongest mesh-like line over the tracked shaft
    # speed is the model's order or one of its harmonics
    order = fm / f_shaft
    k = max(1, round(order / z))
    if abs(order / k - z) <= 0.5:
        order /= k
    else:
        notes.append(
            f"the measured mesh order is {order:.2f}, the model's {shaft} has {z} teeth: the "
            "comparison averages at the model's order"
        )
    # the simulation at that speed (or the nominal speed, in orders, without a rate)
    ratio = 1.0 if shaft == "pinion" else pair.gear.teeth / pair.pinion.teeth
    if orders_only:
        rpm_p = 1800.0
        fs_sim = rpm_p / 60.0 / ratio * samples_per_rev
        notes.append(
            "the file gives no sampling rate: compared in shaft orders, the model at "
            f"{rpm_p:g} rpm with the measured {samples_per_rev:.1f} samples per revolution"
        )
    else:
        rpm_p = f_shaft * ratio * 60.0
        fs_sim = sig.fs
    f_model = rpm_p / 60.0 / ratio  # the averaged shaft's speed in the model [Hz]
    if simulated is not None:
        x_s, fs_s, source, f_model = _read_simulated(Path(simulated), ratio)
    else:
        from ..dynamics import simulate
        from ..measurement import Sensor, measure

        duration = min(revs / (rpm_p / 60.0 / ratio), 10.0)
        kw = {}
        if grade is not None:
            from .. import gear_errors as ge
            from ..dynamics import StaticTransmissionError

            errs = [ge.GearErrors.from_grade(g, grade, seed=k)
                    for k, g in enumerate((pair.pinion, pair.gear))]  # fmt: skip
            kw["transmission_error"] = StaticTransmissionError.from_gear_errors(pair, *errs)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            resp = simulate(pair, speed_rpm=rpm_p, torque=torque, duration=duration, fs=fs_sim,
                            faults=list(faults), **kw)  # fmt: skip
        x_s = measure(resp, [Sensor("pinion", "y")]).data[:, 0]
        fs_s = fs_sim
        errors = f"grade-{grade} gear errors" if grade is not None else "ideal gears"
        source = (f"simulated here: {rpm_p:.1f} rpm, {torque:g} N m, {duration:.2f} s, {errors}"
                  + (", " + ", ".join(type(f).__name__ for f in faults) if faults else ""))  # fmt: skip
    res_s = _analyze(x_s, fs_s, z, shaft_hz=f_model)
    rows = []
    hm, hs = _harmonics(res_m, harmonics), _harmonics(res_s, harmonics)
    for k in range(1, harmonics):
        m, s = _db(hm[k], hm[0]), _db(hs[k], hs[0])
        rows.append({"quantity": f"mesh harmonic {k + 1} re 1 [dB]", "measured": m,
                     "simulated": s, "difference": s - m})  # fmt: skip
    sm, ss = _first_sidebands(res_m, min(3, harmonics)), _first_sidebands(res_s, min(3, harmonics))
    for key in sm:
        if key in ss:
            rows.append({"quantity": f"sideband {key} [dB re harmonic]", "measured": sm[key],
                         "simulated": ss[key], "difference": ss[key] - sm[key]})  # fmt: skip
    for name in COMPARED_INDICATORS:
        m, s = float(res_m.indicators[name]), float(res_s.indicators[name])
        rows.append({"quantity": name, "measured": m, "simulated": s,
                     "difference": _db(abs(s), abs(m))})  # fmt: skip
    for r in rows:  # None: undefined on one side (a residual with nothing left in it)
        d = r["difference"]
        r["agree"] = bool(abs(d) <= AGREE_DB) if math.isfinite(d) else None
    result = {
        "measured": {
            "file": str(measured),
            "channel": str(ch),
            "shaft_hz": f_shaft,
            "samples_per_rev": samples_per_rev,
            "revolutions": revs,
            "mesh_order": order,
            "fs": sig.fs,
        },  # fmt: skip
        "simulated": {
            "source": source,
            "shaft_hz": res_s.shaft_hz,
            "fs": fs_s,
            "revolutions": res_s.tsa.n_revolutions,
        },  # fmt: skip
        "rows": rows,
        "agree": sum(r["agree"] is True for r in rows),
        "disagree": sum(r["agree"] is False for r in rows),
        "not_comparable": sum(r["agree"] is None for r in rows),
        "orders_only": orders_only,
        "notes": notes,
    }
    if out is not None:
        result["report"] = str(_report(result, res_m, res_s, pair, Path(out)))
    return result


def _read_simulated(path: Path, ratio: float):
    import xarray as xr

    file = path / "response.nc" if path.is_dir() else path
    if not file.is_file():
        raise ParameterError("--simulated", str(path), "a response.nc (gearvib simulate)")
    with xr.open_dataset(file) as ds:
        x = ds["acceleration"].sel(dof="y_p").values
        fs = float(ds.attrs["fs"])
        f_p = float(ds.attrs["shaft_frequency"])
    return x, fs, f"the simulated response {file}", f_p / ratio


def _report(result, res_m, res_s, pair, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rep = Report(
        "gearvib compare: measurement and model",
        f"{Path(result['measured']['file']).name} ({result['measured']['channel']}) beside the "
        f"{pair.pinion.teeth}/{pair.gear.teeth} model",
    )
    s = rep.section("Order spectra")
    m, si = result["measured"], result["simulated"]
    unit = "shaft orders" if result["orders_only"] else "Hz"
    s.text.append(
        f"Measured: {m['revolutions']:.0f} revolutions at {m['shaft_hz']:.4g} "
        f"{'cycles per sample' if result['orders_only'] else 'Hz'}, {m['samples_per_rev']:.1f} "
        f"samples per revolution, mesh order {m['mesh_order']:.2f}. Model: {si['source']}. "
        f"Both: TSA on the same shaft, every level relative to its own first mesh harmonic ({unit})."
    )
    for n in result["notes"]:
        s.notes.append(n)
    fig, ax = plt.subplots(figsize=(9.0, 3.6), layout="constrained")
    z = res_m.teeth
    for res, label, color in ((res_m, "measured", "#1f3a5f"), (res_s, "model", "#c0392b")):
        ref = _harmonics(res, 1)[0]
        keep = res.orders <= 5.5 * z
        ax.semilogy(res.orders[keep], res.order_spectrum[keep] / ref, lw=0.8, label=label,
                    color=color, alpha=0.85)  # fmt: skip
    for k in range(1, 6):
        ax.axvline(k * z, color="grey", lw=0.5, ls=":")
    ax.set_xlabel("shaft order")
    ax.set_ylabel("amplitude re first mesh harmonic")
    ax.legend()
    s.figure(fig, "Order spectra of both averaged revolutions (dotted: the mesh harmonics).")
    fig, axes = plt.subplots(2, 1, figsize=(9.0, 4.6), sharex=True, layout="constrained")
    for ax, res, label in ((axes[0], res_m, "measured"), (axes[1], res_s, "model")):
        avg = res.tsa.average
        ax.plot(np.linspace(0, 360, avg.size, endpoint=False), avg, lw=0.7, color="#1f3a5f")
        ax.set_ylabel(label)
    axes[1].set_xlabel("shaft angle [deg]")
    s.figure(fig, "The averaged revolutions (each in its own units).")
    t = rep.section("Where they agree")
    t.text.append(
        f"{result['agree']} of {len(result['rows'])} quantities agree within {AGREE_DB:g} dB, "
        f"{result['disagree']} differ, {result['not_comparable']} are undefined on one side "
        "(harmonic ratios and sidebands: the difference of their levels; indicators: the ratio "
        "in dB)."
    )
    t.table(result["rows"], "Measured, simulated and their difference [dB]")
    rep.parameters = {"measured": m, "simulated": si}
    return rep.write(out)
