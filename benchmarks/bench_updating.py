"""Benchmark: the reference pair's 8 support parameters fitted to 4 measured-style FRFs.

    python benchmarks/bench_updating.py [--repeats N]

Target: 8 parameters from 4 FRFs of 2,000 lines each in under 10 s on one core
(``gearvib.updating.fit_frf`` with a :class:`~gearvib.updating.SupportModel`, the default
objective ``l1``; the median of N runs after a warm-up). The measurement is synthesised as
``gearvib calibrate`` does without a file (``gearvib.updating.model_frfs``): supports that differ
from the literature's by the factors 1.3, 0.8, 1.5, 0.7, 0.9, 1.2, 0.6, 1.4, accelerances at
x_p/x_p, y_p/y_p, x_g/x_g, y_g/y_g on 2,000 lines from 100 to 12,000 Hz, 2 % complex noise
(seeded). The fit starts a factor of 3 off every true value (x3 or x1/3). The ``ls`` and ``log``
objectives are timed the same way.

Baseline in the same run: the model evaluated the slow, obvious way, every evaluation building
the model (``gearvib.dynamics.build_model`` with ``SupportModel.parameters_with(values)``,
``linear_matrices()``) and solving ``(M s^2 + C s + K) x = e_in`` per frequency line with
``numpy.linalg.solve``. Only some evaluations of it are timed (it is about 100x slower than the
model's own ``receptance``); the full fit with it is projected from the fit's evaluation count.
The modal fit of the laboratory's five raw hits (``../shared/data/frf_lab_measurements``) is
timed too when the folder is there.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # one core: set before numpy is imported

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _record import record  # noqa: E402

from gearvib.dynamics import build_model  # noqa: E402
from gearvib.updating import FRF, SupportModel, estimate_frf, fit_frf, model_frfs  # noqa: E402

TARGET_S = 10.0
LINES, F_LO, F_HI, NOISE, NOISE_SEED, FIT_SEED = 2000, 100.0, 12000.0, 0.02, 0, 0
TRUE_FACTORS = np.array(
    [1.3, 0.8, 1.5, 0.7, 0.9, 1.2, 0.6, 1.4]
)  # as gearvib calibrate without a file
START_FACTORS = np.array([3, 1 / 3, 3, 1 / 3, 1 / 3, 3, 1 / 3, 3])  # the start over the truth
PAIRS = [("x_p", "x_p"), ("y_p", "y_p"), ("x_g", "x_g"), ("y_g", "y_g")]
OBJECTIVES = ("l1", "ls", "log")
BASELINE_EVALS, FAST_EVALS = 20, 200
LAB = Path(__file__).resolve().parents[2] / "shared" / "data" / "frf_lab_measurements"
LAB_REPEATS = 3


def measurement(model: SupportModel) -> tuple[list[FRF], np.ndarray]:
    """The synthetic hammer test of ``gearvib calibrate`` without a file (``model_frfs``)."""
    true = model.start * TRUE_FACTORS
    f = np.linspace(F_LO, F_HI, LINES)
    return model_frfs(model, true, PAIRS, f, noise=NOISE, seed=NOISE_SEED), true


def baseline_receptance(model: SupportModel, values, s) -> np.ndarray:
    """The slow, obvious evaluation: the model built from its parameters, one solve a line."""
    dyn = build_model(model.pair, model.mesh, parameters=model.parameters_with(values))
    m, c, k = dyn.linear_matrices()
    index = {d: n for n, d in enumerate(dyn.dofs)}
    inputs = sorted({index[i] for _, i in PAIRS})
    e_in = np.zeros((m.shape[0], len(inputs)))
    e_in[inputs, np.arange(len(inputs))] = 1.0
    rows = [index[o] for o, _ in PAIRS]
    cols = [inputs.index(index[i]) for _, i in PAIRS]
    out = np.empty((len(PAIRS), s.size), complex)
    for n, sf in enumerate(s):
        out[:, n] = np.linalg.solve(m * sf**2 + c * sf + k, e_in)[rows, cols]
    return out


def per_call(fn, n: int) -> list[float]:
    fn()  # warm-up
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


def errors(values, true, model) -> dict:
    rel = np.abs(np.asarray(values) / true - 1)
    stiff = [n for n, p in enumerate(model.parameters) if ".stiffness" in p.name]
    damp = [n for n, p in enumerate(model.parameters) if ".damping" in p.name]
    return {"stiffness": float(rel[stiff].max()), "damping": float(rel[damp].max())}


def counted_fit(model, frfs, objective, start) -> tuple[object, list[int]]:
    """One fit with the model's evaluations counted by their number of lines (the global stage
    evaluates on a subset of about 250 lines, the local one on all 2000)."""
    sizes: list[int] = []
    fast = model.receptance

    def counting(values, s, pairs):
        sizes.append(np.size(s))
        return fast(values, s, pairs)

    model.receptance = counting
    try:
        result = fit_frf(frfs, model, objective=objective, start=start, seed=FIT_SEED)
    finally:
        del model.receptance
    return result, sizes


def lab_fit(repeats: int) -> dict | None:
    if not LAB.is_dir():
        return None
    d = np.array([np.load(LAB / f"measurements_{i}.npy") for i in range(1, 6)])
    t, force, acc = d[:, 0], d[:, 1], d[:, 2]  # time [s], force [N], acceleration [m/s^2]
    fs = 1.0 / float(np.mean(np.diff(t[0])))
    t0 = time.perf_counter()
    h = estimate_frf(force, acc, fs, outputs=["acc"], inputs=["hammer"])
    t_est = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = fit_frf(h, "modes:8", band=(100, 5000))
        times.append(time.perf_counter() - t0)
    frac = next(iter(r.fit["frfs"].values()))
    return {
        "folder": LAB.name,  # the data set, not where this machine keeps it
        "hits": int(force.shape[0]),
        "fs": fs,
        "estimate_frf_s": t_est,
        "fit_s": times,
        "evaluations": r.fit["evaluations"],
        "lines": r.fit["lines"],
        "frac": frac["frac"],
        "relative_error": frac["relative_error"],
        "modes_hz": [m["frequency_hz"] for m in r.modes],
        "warnings": [str(w.message) for w in caught],
    }


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    t0 = time.perf_counter()
    model = SupportModel()
    t_model = time.perf_counter() - t0
    frfs, true = measurement(model)
    start = true * START_FACTORS
    names = [p.name for p in model.parameters]

    fits = {}
    for obj in OBJECTIVES:
        warm, sizes = counted_fit(model, frfs, obj, start)  # warm-up, evaluations counted
        times, cpu, evals = [], [], []
        for _ in range(args.repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            r = fit_frf(frfs, model, objective=obj, start=start, seed=FIT_SEED)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
            evals.append(r.fit["evaluations"])
        fits[obj] = {
            "times_s": times,
            "cpu_s": cpu,
            "evaluations": evals,
            "evaluation_lines": {str(n): sizes.count(n) for n in sorted(set(sizes))},
            "max_relative_error": errors(r.values, true, model),
            "parameters": dict(zip(names, map(float, r.values), strict=True)),
            "not_identified": list(r.not_identified),
            "frac": {k: v["frac"] for k, v in r.fit["frfs"].items()},
            "objective_value": r.fit["objective"]["value"],
            "reproducible": bool(np.array_equal(warm.values, r.values)),
        }

    # one model evaluation: ours against the baseline, on all lines and on the global subset
    f = frfs[0].frequency
    s_full = 2j * math.pi * f
    s_sub = s_full[:: max(1, f.size // 250)]
    evals_t = {}
    for label, s in (("full", s_full), ("subset", s_sub)):
        evals_t[label] = {
            "lines": int(s.size),
            "ours_s": per_call(lambda s=s: model.receptance(start, s, PAIRS), FAST_EVALS),
            "baseline_s": per_call(
                lambda s=s: baseline_receptance(model, start, s), BASELINE_EVALS
            ),
        }
    agree = {}
    for label, v in (("truth", true), ("start", start)):
        a, b = model.receptance(v, s_full, PAIRS), baseline_receptance(model, v, s_full)
        agree[label] = float(np.max(np.abs(a - b) / np.abs(b)))
    agreement = max(agree.values())
    med = statistics.median
    t_ours = med(evals_t["full"]["ours_s"])
    t_base = med(evals_t["full"]["baseline_s"])
    ratio = t_base / t_ours

    def at(lines, who):  # per-evaluation time, linear in the number of lines
        (n0, t_0), (n1, t_1) = (
            (evals_t[k]["lines"], med(evals_t[k][f"{who}_s"])) for k in ("subset", "full")
        )
        return t_0 + (t_1 - t_0) * (lines - n0) / (n1 - n0)

    for fit in fits.values():
        n_eval = med(fit["evaluations"])
        by_lines = {int(k): n for k, n in fit["evaluation_lines"].items()}
        fit["projected_baseline_fit_s"] = n_eval * t_base
        fit["projected_baseline_fit_by_lines_s"] = sum(
            n * at(k, "baseline") for k, n in by_lines.items()
        )
        fit["model_evaluations_s"] = sum(n * at(k, "ours") for k, n in by_lines.items())

    lab = lab_fit(min(LAB_REPEATS, args.repeats))
    l1 = fits["l1"]
    target_med = med(l1["times_s"])
    ok = target_med < TARGET_S
    data = {
        "threads": {
            v: os.environ[v] for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
        },
        "measurement": {
            "frfs": [f"{o}/{i}" for o, i in PAIRS],
            "kind": "accelerance",
            "lines": LINES,
            "band_hz": [F_LO, F_HI],
            "noise": NOISE,
            "noise_seed": NOISE_SEED,
            "true_factors_over_literature": TRUE_FACTORS.tolist(),
            "start_factors_over_truth": START_FACTORS.tolist(),
            "truth": dict(zip(names, map(float, true), strict=True)),
            "start": dict(zip(names, map(float, start), strict=True)),
        },
        "support_model_construction_s": t_model,
        "repeats": args.repeats,
        "fit_seed": FIT_SEED,
        "fits": fits,
        "evaluation": evals_t,
        "baseline_over_ours_per_evaluation": ratio,
        "baseline_agreement_max_relative_difference": agree,
        "lab_modal_fit": lab,
        "target_s": TARGET_S,
        "pass": ok,
    }

    def span(ts, unit="s", scale=1.0, fmt=".2f"):
        a, lo, hi = (scale * x for x in (med(ts), min(ts), max(ts)))
        return f"{a:{fmt}} {unit} ({lo:{fmt}} .. {hi:{fmt}})"

    rows = []
    for obj in OBJECTIVES:
        fit = fits[obj]
        e = fit["max_relative_error"]
        label = f"`{obj}`" + (" (the default)" if obj == "l1" else "")
        tail = f" (target < {TARGET_S:g} s)" if obj == "l1" else ""
        rows.append(
            f"| {label} | {span(fit['times_s'])}{tail} | {med(fit['evaluations']):.0f} | "
            f"{e['stiffness']:.1e} | {e['damping']:.1e} | "
            f"{fit['projected_baseline_fit_s']:.0f} s ({fit['projected_baseline_fit_by_lines_s']:.0f} s) |"
        )
    table = "\n".join(rows)
    sub, full = evals_t["subset"], evals_t["full"]
    if lab is None:
        lab_md = (
            f"Laboratory hits: skipped, `{LAB}` is absent (the modal fit of the five raw hits "
            "is timed when it is there)."
        )
    else:
        lab_md = (
            f"Laboratory hits ({lab['hits']} raw hits, {lab['fs']:g} Hz, `estimate_frf` H1 in "
            f'{1e3 * lab["estimate_frf_s"]:.0f} ms): `fit_frf(H, "modes:8", band=(100, 5000))` '
            f"on {lab['lines']} lines in {span(lab['fit_s'])} (median of {len(lab['fit_s'])}, "
            f"no separate warm-up; {lab['evaluations']} evaluations), FRAC {lab['frac']:.4f}, "
            f"relative error {lab['relative_error']:.3f}."
        )
    contention = (
        " (the wall time above the CPU time: other jobs share the cores)"
        if target_med > 1.1 * med(l1["cpu_s"])
        else ""
    )
    md = f"""## Model updating, 8 supports from 4 FRFs (`python benchmarks/bench_updating.py`)

The reference pair's support stiffness and damping (x, y of both supports: 8 parameters)
fitted to 4 accelerances (x_p/x_p, y_p/y_p, x_g/x_g, y_g/y_g) of {LINES} lines from {F_LO:g} to
{F_HI:g} Hz, synthesised as `gearvib calibrate` does without a file (true supports the
literature's times 1.3, 0.8, 1.5, 0.7, 0.9, 1.2, 0.6, 1.4; {100 * NOISE:g} % complex noise,
seed {NOISE_SEED}), the fit starting a factor of 3 off every true value (x3 or x1/3), seed
{FIT_SEED}. One core (OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = MKL_NUM_THREADS = 1, set before
numpy is imported). `fit_frf` timed alone (building the `SupportModel`, mesh stiffness included,
takes {t_model:.2f} s once); median of {args.repeats} after a warm-up, with the range. Errors:
the largest |identified / true - 1| over the stiffnesses and over the dampings.

| objective | `fit_frf` wall time | evaluations | stiffness error | damping error | with the baseline evaluation, projected (by lines) |
|---|---|---|---|---|---|
{table}

Baseline: every evaluation builds the model (`build_model(pair, mesh,
parameters=model.parameters_with(values))`, `linear_matrices()`) and solves
`(M s^2 + C s + K) x = e_in` line by line with `numpy.linalg.solve`. One evaluation of the 4
FRFs on all {full["lines"]} lines: `SupportModel.receptance` {span(full["ours_s"], "ms", 1e3)}
(median of {FAST_EVALS}), baseline {span(full["baseline_s"], "ms", 1e3)} (median of
{BASELINE_EVALS}): {ratio:.0f}x. On the global stage's {sub["lines"]} lines:
{1e3 * med(sub["ours_s"]):.2f} ms against {1e3 * med(sub["baseline_s"]):.1f} ms. The projected
fit is the evaluations times the baseline's time on all lines; in brackets, each evaluation
priced at its own number of lines (linear between the two measured). The two evaluations agree
within {agreement:.1e} (largest relative difference on any line, at the truth and at the
start). Of the `l1` fit's {target_med:.2f} s, the model evaluations take about
{l1["model_evaluations_s"]:.2f} s; its CPU time {span(l1["cpu_s"])}{contention}.

{lab_md}

Target: the `l1` fit (median) < {TARGET_S:g} s on one core. {"PASS" if ok else "FAIL"}.
"""
    record("updating", data, md)
    print(md)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
