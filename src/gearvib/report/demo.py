"""``gearvib demo``: the whole study on the embedded default, in one HTML report.

:func:`run_demo` computes, on the reference pair: the mesh stiffness healthy and with the
study's root cracks and pits; the vibration of a healthy, a cracked and a pitted pair at 1800 rpm
with ISO 1328 grade-6 gear errors and 20 dB of noise, their averaged revolutions, spectra and
indicators; a support calibration from a synthetic hammer test (and, when the measured FRFs of
the shared data are found, a modal fit of them); and a small crack-severity database with its
indicator trends and the Table 3 analogue. It writes ``report.html`` (figures embedded) and
returns what it computed.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import Report

__all__ = ["run_demo", "DEMO_STEPS", "shared_data"]

#: The steps of the demo, in order (what ``progress`` is told).
DEMO_STEPS = ("stiffness", "vibration", "calibration", "database", "report")


def shared_data(folder: str) -> Path | None:
    """A folder of the measured data: ``$GEARVIB_DATA/<folder>`` (or ``$GEARVIB_DATA``), else
    ``../shared/data/<folder>`` beside the working directory or the package's repository.

    Parameters
    ----------
    folder : str
        The data set's folder name.

    Returns
    -------
    Path or None
        The folder, or None when it is not there.
    """
    env = os.environ.get("GEARVIB_DATA")
    if env:
        for p in (Path(env) / folder, Path(env)):
            if p.is_dir() and p.name == folder:
                return p
        return None
    here = Path(__file__).resolve().parents[3]
    for base in (Path.cwd().parent, Path.cwd(), here.parent):
        p = base / "shared" / "data" / folder
        if p.is_dir():
            return p
    return None


def _stiffness(rep: Report, pair, points: int) -> dict:
    from ..examples import reference_fault_cases
    from ..plotting.stiffness import plot_mesh_stiffness
    from ..stiffness import mesh_stiffness

    s = rep.section("Mesh stiffness")
    s.text.append(
        "Potential energy method along the rack-generated profile (bending, shear, axial, "
        "Hertzian contact, fillet foundation), summed over the tooth pairs in contact. The "
        "study's cases on pinion tooth 0: root cracks at 45 deg, pits 1 mm deep."
    )
    healthy = mesh_stiffness(pair, points_per_mesh=points)
    interval = healthy.contact_interval()
    rows = [{"case": "healthy", "min [N/um]": healthy.stiffness[interval].min() / 1e6,
             "mean [N/um]": healthy.stiffness[interval].mean() / 1e6, "change of mean [%]": 0.0}]  # fmt: skip
    out = {"healthy_mean": float(healthy.stiffness.mean())}
    for group, faults in reference_fault_cases().items():
        cases = [mesh_stiffness(pair, points_per_mesh=points, faults=[f]) for f in faults]
        labels = ["healthy", *(f.label() for f in faults)]
        fig = plot_mesh_stiffness(healthy, others=cases, labels=labels, mesh_periods=3).figure
        fig.set_size_inches(7.5, 3.4)
        s.figure(fig, f"Mesh stiffness over three mesh periods around tooth 0's contact: {group}.")
        for f, ms in zip(faults, cases, strict=True):
            k = ms.stiffness[interval]
            rows.append(
                {
                    "case": f.label(),
                    "min [N/um]": k.min() / 1e6,
                    "mean [N/um]": k.mean() / 1e6,
                    "change of mean [%]": 100 * (k.mean() / healthy.stiffness[interval].mean() - 1),
                }
            )
    s.table(rows, "Over the contact interval of pinion tooth 0")
    out["table"] = rows
    return out


def _vibration(rep: Report, pair, duration: float) -> dict:
    import matplotlib.pyplot as plt

    from .. import gear_errors as ge
    from ..dynamics import StaticTransmissionError, simulate
    from ..measurement import Sensor, measure
    from ..plotting.signal import plot_analysis
    from ..signal import analyze_signal, dominant_sideband_level
    from ..stiffness.faults import Pit, RootCrack

    s = rep.section("Vibration at 1800 rpm")
    s.text.append(
        "The 6-DOF bending-torsion model at 1800 rpm and 20 N m, gears of ISO 1328 grade 6 "
        "(pitch, profile and runout errors drawn for each gear), the pinion bearing's y "
        "acceleration recorded at 51.2 kHz through the anti-aliasing filter with 20 dB of "
        "white noise."
    )
    errs = [ge.GearErrors.from_grade(g, 6, seed=k) for k, g in enumerate((pair.pinion, pair.gear))]
    ste = StaticTransmissionError.from_gear_errors(pair, *errs)
    cases = {
        "healthy": [],
        "crack 1.5 mm": [RootCrack(depth=1.5e-3, angle=math.radians(45))],
        "pit 0.9 x 4 mm": [Pit(length=0.9e-3, width=4e-3, depth=1e-3)],
    }
    fig, axes = plt.subplots(len(cases), 1, figsize=(7.5, 5.6), sharex=True, layout="constrained")
    rows, analyses = [], {}
    for ax, (name, faults) in zip(axes, cases.items(), strict=True):
        resp = simulate(pair, faults=faults, duration=duration, transmission_error=ste)
        sig = measure(resp, [Sensor("pinion", "y")], snr_db=20.0, seed=7)
        x = sig.data[:, 0]
        t = sig.time
        shown = t < 4 / 30
        ax.plot(t[shown] * 1e3, x[shown], lw=0.6, color="#1f3a5f")
        for r in range(5):  # tooth 0 of the pinion meets the gear once per revolution
            ax.axvline(r / 30 * 1e3, color="#c0392b", lw=0.8, ls="--")
        ax.set_ylabel("acc. [m/s$^2$]")
        ax.set_title(name, fontsize=10, loc="left")
        a = analyze_signal(x, sig.fs, teeth=pair.pinion.teeth, shaft_hz=30.0, track_speed=False)
        analyses[name] = a
        ind = a.indicators
        rows.append(
            {
                "case": name,
                "RMS [m/s^2]": ind["rms"],
                "kurtosis": ind["kurtosis"],
                "FM0": ind["FM0"],
                "FM4": ind["FM4"],
                "NA4": ind["NA4"],
                "M6A": ind["M6A"],
                "sideband [dB]": dominant_sideband_level(
                    x, sig.fs, shaft_hz=30.0, teeth=pair.pinion.teeth
                ),
            }
        )
    axes[-1].set_xlabel("time [ms]")
    s.figure(
        fig,
        "The first four revolutions of each record; the dashed lines mark each revolution of the "
        "pinion, when its tooth 0 (the faulty one) meets the gear: the crack's impact period.",
    )
    for name in ("healthy", "crack 1.5 mm"):
        fig = plot_analysis(analyses[name], "spectrum", unit="m/s^2").figure
        fig.set_size_inches(9.0, 5.6)
        s.figure(fig, f"Spectra, {name}: raw and time-synchronously averaged, every mesh "
                      "harmonic and shaft-order sideband labelled.")  # fmt: skip
    fig = plot_analysis(analyses["crack 1.5 mm"], "residual", unit="m/s^2").figure
    fig.set_size_inches(7.5, 4.0)
    s.figure(fig, "The cracked pair's residual and difference signals over one revolution: "
                  "tooth 0's impact stands out.")  # fmt: skip
    s.table(rows, "Condition indicators (TSA on the pinion's shaft)")
    return {"indicators": rows}


def _calibration(rep: Report, seed: int) -> dict:
    from ..plotting.updating import plot_frf_fit
    from ..updating import SupportModel, fit_frf, model_frfs

    s = rep.section("Support calibration")
    s.text.append(
        "The study's section 4.1: the supports' stiffness and damping identified by fitting "
        "the model's FRFs to an impact-hammer test. Here the test is synthesised from supports "
        "that differ from the literature's (2 % noise), so that the fit can be checked against "
        "the truth."
    )
    model = SupportModel()
    true = model.start * np.array([1.3, 0.8, 1.5, 0.7, 0.9, 1.2, 0.6, 1.4])
    f = np.linspace(100.0, 12000.0, 800)
    pairs = [("x_p", "x_p"), ("y_p", "y_p"), ("x_g", "x_g"), ("y_g", "y_g")]
    frfs = model_frfs(model, true, pairs, f, noise=0.02, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = fit_frf(frfs, model, seed=seed)
    fig = plot_frf_fit(result, max_pairs=4).figure
    fig.set_size_inches(9.0, 6.0)
    s.figure(fig, "Measured (synthetic) against fitted FRFs, with the fitted modes.")
    rows = []
    for p, t in zip(model.parameters, true, strict=True):
        got = result.parameters[p.name]
        rows.append({"parameter": p.name, "true": t, "fitted": got,
                     "error [%]": 100 * (got / t - 1)})  # fmt: skip
    s.table(rows, "Identified support parameters")
    lab = shared_data("frf_lab_measurements")
    out = {"parameters": rows}
    if lab is not None and (lab / "meas_point_1.txt").is_file():
        out["lab"] = _lab_modes(s, lab)
    else:
        s.notes.append(
            "The measured FRFs of the shared data (frf_lab_measurements) were not found; set "
            "GEARVIB_DATA to add their modal fit."
        )
    return out


def _lab_modes(s, folder: Path) -> dict:
    from .. import updating as up
    from ..plotting.updating import plot_frf_fit

    first = folder / "meas_point_1.txt"  # the first hammer point (the README's calibration)
    frfs = up.read_frfs(first, kind="accelerance", df=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = up.fit_frf(frfs, up.ModalModel(6), band=(20.0, 1000.0), seed=0)
    fig = plot_frf_fit(result, max_pairs=3).figure
    fig.set_size_inches(9.0, 5.5)
    s.figure(fig, f"Measured FRFs of the shared lab data ({folder.name}) with a six-mode fit.")
    modes = [{"mode": i + 1, "f [Hz]": m["frequency_hz"], "damping [%]": 100 * m["damping_ratio"]}
             for i, m in enumerate(result.modes)]  # fmt: skip
    s.table(modes, "Fitted modes of the lab structure")
    return {"modes": modes}


def _database(rep: Report, duration: float, depths: list[float], workers: int) -> dict:
    import matplotlib.pyplot as plt

    from .. import database as gdb

    s = rep.section("A small fault database")
    s.text.append(
        "The study's section 4.3: severities too costly to make on a rig, simulated and "
        "labelled. Root cracks on pinion tooth 0 (45 deg) from 0.5 to 3 mm, with a healthy "
        "baseline, the same measurement chain; every case is a committed record of the database "
        "folder (gearvib database)."
    )
    spec = gdb.parse_spec(
        {
            "name": "demo sweep",
            "seed": 1,
            "record": {"duration": f"{duration}s"},
            "operating": {"noise_snr": ["30dB"]},
            "faults": [
                {"type": "healthy"},
                {"type": "crack", "values": [f"{d}mm" for d in depths], "angle": "45deg"},
            ],
        },
        source="demo",
    )
    with tempfile.TemporaryDirectory() as d:
        summary = gdb.run(spec, Path(d) / "db", workers=workers)
        ds = gdb.open(Path(d) / "db")
        t3 = gdb.table3(Path(d) / "db")
        depth = ds["severity"].values * 1e3
        ch = "acc_pinion_y"
        names = [("raw_rms", "RMS [m/s$^2$]"), ("raw_kurtosis", "kurtosis"),
                 ("sideband_db", "sideband [dB]"), ("FM4", "FM4"), ("NA4", "NA4"),
                 ("M6A", "M6A")]  # fmt: skip
        fig, axes = plt.subplots(2, 3, figsize=(9.0, 5.0), layout="constrained")
        for ax, (key, label) in zip(axes.ravel(), names, strict=True):
            v = ds[f"{ch}.{key}"].values
            ax.plot(depth, v, "o-", color="#1f3a5f")
            ax.set_xlabel("crack depth [mm] (0: healthy)")
            ax.set_ylabel(label)
        s.figure(fig, "Indicators against the crack depth (0: the healthy baseline).")
    rows = [{"fault": k, "severity": sev, "RMS increase [%]": r["rms_increase_pct"],
             "kurtosis": r["kurtosis"], "sideband [dB]": r["sideband_db"],
             "study RMS [%]": r["study_rms_pct"], "study kurtosis": r["study_kurtosis"],
             "study sideband [dB]": r["study_sideband_db"]}
            for (k, sev), r in t3.iterrows()]  # fmt: skip
    s.table(rows, "The Table 3 analogue, beside the study's values where it gives them")
    s.notes.append(
        f"{summary['ran']} cases in {summary['wall_time']:.1f} s on {workers} worker(s); the "
        "README's fault-database section explains the differences from the study's numbers."
    )
    return {"table3": rows, "cases": summary["ran"]}


def run_demo(
    out: str | os.PathLike = "gearvib-demo",
    *,
    quick: bool = False,
    workers: int | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict:
    """Run the demonstration and write ``<out>/report.html``.

    Parameters
    ----------
    out : path
        The output folder.
    quick : bool
        A reduced run (shorter records, fewer database cases), for tests.
    workers : int, optional
        Processes of the database step (default all cores).
    progress : callable, optional
        Told the name of each step of :data:`DEMO_STEPS` as it starts.

    Returns
    -------
    dict
        ``report`` (the HTML file's path), ``seconds``, and each step's results.
    """
    import matplotlib

    matplotlib.use("Agg")
    from importlib.metadata import version

    from ..errors import FittedRangeWarning
    from ..examples import reference_pair

    gv_version = version("gearvib")
    t0 = time.perf_counter()
    step = progress or (lambda name: None)
    out = Path(out)
    pair = reference_pair()
    rep = Report(
        "gearvib: spur-gear vibration, healthy and faulty",
        f"The reference 23/84 pair (module 2 mm, 20 deg, 20 mm face) - gearvib {gv_version}",
    )
    duration = 0.5 if quick else 2.0
    depths = [0.5, 3.0] if quick else [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    workers = workers or (os.cpu_count() or 1)
    results: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FittedRangeWarning)
        step("stiffness")
        results["stiffness"] = _stiffness(rep, pair, 32 if quick else 64)
        step("vibration")
        results["vibration"] = _vibration(rep, pair, duration)
        step("calibration")
        results["calibration"] = _calibration(rep, seed=0)
        step("database")
        results["database"] = _database(rep, 0.5 if quick else 1.0, depths, workers)
    step("report")
    rep.parameters = {
        "pair": "gearvib.examples.reference_pair()",
        "speed_rpm": 1800,
        "torque_Nm": 20,
        "record_s": duration,
        "fs_Hz": 51200,
        "gear_errors": "ISO 1328-1 grade 6, seeds 0 (pinion) and 1 (gear)",
        "noise_snr_dB": 20,
        "sensor": "pinion bearing, y",
        "database_crack_depths_mm": depths,
        "quick": quick,
        "gearvib_version": gv_version,
    }
    results["report"] = str(rep.write(out / "report.html"))
    results["seconds"] = time.perf_counter() - t0
    return results
