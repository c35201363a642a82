"""Benchmark: the quasi-static loaded transmission error (issue 14's performance target).

    python benchmarks/bench_contact.py [--repeats N]

Target (issue 14): the quasi-static loaded transmission error of one revolution at 64 positions
per mesh period in under 50 ms. Baseline, timed in the same run: the mesh stiffness of that
revolution (``gv.mesh_stiffness(pair, points_per_mesh=64)``), which the loaded transmission error
takes as its input, with the tooth geometry cached (as on every call after the first on a pair)
and computed afresh. Rows: the loaded TE without relief, and with the design tip relief on both
gears (``TipRelief.design(ms, 20.0)``), at 20 N m; one core, each run once to warm up, then the
rows in turn N times; median and range.

The extended windows (their target: at most 2x the mesh stiffness per revolution): a missing
tooth's mesh stiffness over the revolution and the dynamic mesh built from it, with the nominal
windows and extended at the tip corners.

The relief in the dynamics (no target; recorded so that a slowdown shows): 0.1 s of the
reference pair at 1800 rpm and 20 N m simulated plain and with the design relief on both gears
(the relieved mesh is nonlinear, so it is time-stepped with its gaps instead of the precomputed
linear steps).

Writes ``benchmarks/results/contact.json`` and the ``contact`` section of
``benchmarks/results/README.md``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # one core: set before numpy is imported

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _record import record  # noqa: E402

import gearvib as gv  # noqa: E402

TARGET_S = 0.050
TORQUE = 20.0


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=9)
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    pair = gv.examples.reference_pair()
    ms = gv.mesh_stiffness(pair, points_per_mesh=64)
    relief = gv.TipRelief.design(ms, TORQUE)

    from gearvib.stiffness import mesh as stiffness_mesh

    def cold():
        stiffness_mesh._load_geometry_at.cache_clear()  # the tooth geometry computed afresh
        return gv.mesh_stiffness(pair, points_per_mesh=64)

    from gearvib.dynamics.mesh import gear_mesh

    def dynamic_mesh(extended):
        def fn():
            ms_ = gv.mesh_stiffness(pair, points_per_mesh=64, faults=[gv.MissingTooth(tooth=3)])
            return gear_mesh(
                pair, ms_, damping=100.0, friction=0.05, backlash=50e-6, extended=extended
            )

        return fn

    def sim(**kw):
        return lambda: gv.simulate(pair, duration=0.1, torque=TORQUE, mesh=ms, **kw)

    rows = {
        "mesh_stiffness": lambda: gv.mesh_stiffness(pair, points_per_mesh=64),
        "mesh_stiffness_cold": cold,
        "dynamic_mesh_nominal": dynamic_mesh(False),
        "dynamic_mesh_extended": dynamic_mesh(True),
        "loaded_te": lambda: gv.loaded_transmission_error(ms, TORQUE),
        "loaded_te_relief": lambda: gv.loaded_transmission_error(
            ms, TORQUE, pinion_relief=relief, gear_relief=relief
        ),
        "simulate_plain": sim(),
        "simulate_relief": sim(pinion_relief=relief, gear_relief=relief),
    }
    for fn in rows.values():
        fn()
    times: dict[str, list[float]] = {n: [] for n in rows}
    for _ in range(args.repeats):
        for name, fn in rows.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    med = statistics.median
    base = med(times["mesh_stiffness"])
    results = {
        name: {
            "times_s": ts,
            "median_s": med(ts),
            "ratio_to_mesh_stiffness": med(ts) / base,
        }
        for name, ts in times.items()
    }
    for name in ("loaded_te", "loaded_te_relief"):
        results[name]["target_s"] = TARGET_S
        results[name]["pass"] = results[name]["median_s"] < TARGET_S
    ext_ratio = med(times["dynamic_mesh_extended"]) / med(times["dynamic_mesh_nominal"])
    results["dynamic_mesh_extended"]["ratio_to_nominal_windows"] = ext_ratio
    results["dynamic_mesh_extended"]["target_ratio"] = 2.0
    results["dynamic_mesh_extended"]["pass"] = ext_ratio <= 2.0
    relief_ratio = med(times["simulate_relief"]) / med(times["simulate_plain"])
    results["simulate_relief"]["ratio_to_plain"] = relief_ratio
    ok = all(results[n]["pass"] for n in ("loaded_te", "loaded_te_relief", "dynamic_mesh_extended"))
    pp = gv.loaded_transmission_error(ms, TORQUE, pinion_relief=relief, gear_relief=relief)

    def span(ts):
        return f"{1e3 * med(ts):.1f} ms ({1e3 * min(ts):.1f} .. {1e3 * max(ts):.1f})"

    lines = [
        f"| mesh stiffness of the revolution, tooth geometry cached (the baseline) | "
        f"{span(times['mesh_stiffness'])} | 1 | - |",
        f"| mesh stiffness of the revolution, computed afresh | "
        f"{span(times['mesh_stiffness_cold'])} | "
        f"{results['mesh_stiffness_cold']['ratio_to_mesh_stiffness']:.2f} | - |",
        f"| loaded TE, no relief | {span(times['loaded_te'])} | "
        f"{results['loaded_te']['ratio_to_mesh_stiffness']:.3f} | "
        f"{'PASS' if results['loaded_te']['pass'] else 'FAIL'} (< 50 ms) |",
        f"| loaded TE, design tip relief on both gears | {span(times['loaded_te_relief'])} | "
        f"{results['loaded_te_relief']['ratio_to_mesh_stiffness']:.3f} | "
        f"{'PASS' if results['loaded_te_relief']['pass'] else 'FAIL'} (< 50 ms) |",
        f"| a missing tooth's mesh for the dynamics, nominal windows | "
        f"{span(times['dynamic_mesh_nominal'])} | "
        f"{results['dynamic_mesh_nominal']['ratio_to_mesh_stiffness']:.2f} | - |",
        f"| the same, windows extended at the tip corners | "
        f"{span(times['dynamic_mesh_extended'])} | "
        f"{results['dynamic_mesh_extended']['ratio_to_mesh_stiffness']:.2f} | "
        f"{'PASS' if results['dynamic_mesh_extended']['pass'] else 'FAIL'} "
        f"({ext_ratio:.2f}x the nominal windows; <= 2x) |",
        f"| simulate 0.1 s at 1800 rpm, no relief | {span(times['simulate_plain'])} | "
        f"{results['simulate_plain']['ratio_to_mesh_stiffness']:.2f} | - |",
        f"| simulate 0.1 s, design relief on both gears | {span(times['simulate_relief'])} | "
        f"{results['simulate_relief']['ratio_to_mesh_stiffness']:.2f} | "
        f"- ({relief_ratio:.2f}x without relief) |",
    ]
    md = f"""## Loaded transmission error (`python benchmarks/bench_contact.py`)

Issue 14's target: the quasi-static loaded transmission error of one revolution at 64 positions
per mesh period ({ms.angle.size} positions) in under 50 ms. The reference pair at {TORQUE:g} N m,
one core, {args.repeats} rounds; median and range. The design relief is
{relief.amount * 1e6:.2f} um (one pair's deflection at the design load); with it the loaded TE's
peak-to-peak is {pp.peak_to_peak * 1e6:.3f} um.

| row | time (range) | over the mesh stiffness | target |
|---|---|---|---|
{chr(10).join(lines)}

The extended windows (issue 14's second target: at most 2x today's mesh stiffness per
revolution) are timed as what the dynamics build for a missing tooth: its mesh stiffness over
the revolution and the dynamic mesh (`gear_mesh`), with the nominal windows and extended at the
tip corners (the corner-gap tables and each pair's edge stiffness).

Target: {"PASS" if ok else "FAIL"}.
"""
    data = {
        "case": {
            "pair": "gearvib.examples.reference_pair()",
            "torque": TORQUE,
            "points_per_mesh": 64,
        },
        "repeats": args.repeats,
        "relief_amount_m": relief.amount,
        "rows": results,
        "pass": ok,
    }
    record("contact", data, md)
    print(md)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
