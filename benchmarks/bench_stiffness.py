"""Benchmark: full-revolution mesh stiffness of the reference pair.

    python benchmarks/bench_stiffness.py

Targets: at 64 positions per mesh period, at most 5 ms on one core after warm-up, and at least
100 times faster than a per-position ``scipy.integrate.quad`` implementation of the same integrals
(the baseline below), at a relative difference below 1e-5; a faulty revolution (the crack and
pit cases of the study, *Modeling and Fault Analysis of Spur Gear Dynamics*) at most twice the
healthy one, measured in the same run.

The baseline computes the same quantities on the same grid of contact positions (it shares the
periodicity of the healthy mesh, so it is not handicapped by recomputing repeated positions):
for each position on the line of action, the bending, shear and axial integrals of both teeth by
adaptive quadrature over the fillet and the involute, then the same foundation and Hertz terms.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_var] = "1"

import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _record import record  # noqa: E402

import gearvib as gv  # noqa: E402
from gearvib.stiffness import mesh  # noqa: E402
from gearvib.stiffness.adaptive import adaptive_tooth_compliance  # noqa: E402

TARGET_MS = 5.0
TARGET_SPEEDUP = 100.0
TARGET_DIFF = 1e-5
TARGET_FAULT_RATIO = 2.0


def quad_tooth_compliance(gear, radius):
    """All four compliance terms of one tooth, the integrals by scipy.integrate.quad."""
    return sum(
        adaptive_tooth_compliance(
            gear, float(radius), epsrel=1e-10, foundation=True, combined=True
        ).values()
    )


def quad_mesh_stiffness(pair, points_per_mesh):
    step = pair.mesh_angle / points_per_mesh
    state, index, m_max = pair._contact_on_grid(points_per_mesh, 1)
    s = pair.s_start + pair.pinion.base_radius * step * np.arange(m_max + 1)
    hertz = float(mesh._hertz(pair))
    k = np.array(
        [
            1.0
            / (
                hertz
                + quad_tooth_compliance(pair.pinion, pair.pinion_radius(si))
                + quad_tooth_compliance(pair.gear, pair.gear_radius(si))
            )
            for si in s
        ]
    )
    return np.where(state.in_contact, k[np.maximum(index, 0)], 0.0).sum(axis=1)


def best_ms(func, repeat=200):
    """(best, median) time of ``func`` [ms] after a warm-up.

    The best of many runs is the figure compared with the targets: on a shared machine the
    median moves with other jobs (seen here: 2x between runs) while the best run does not.
    """
    func()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return min(times) * 1e3, statistics.median(times) * 1e3


def main() -> int:
    warnings.simplefilter("ignore", gv.FittedRangeWarning)
    pair = gv.examples.reference_pair()
    ppm = 64
    ms = gv.mesh_stiffness(pair, points_per_mesh=ppm)
    fault_cases = {
        "crack 1.5 mm at 45 deg": [gv.RootCrack(depth=1.5e-3)],
        "pit 0.7 x 4 x 1 mm": [gv.Pit(length=0.7e-3, width=4e-3, depth=1e-3)],
        "crack + pit on two teeth": [
            gv.RootCrack(depth=2e-3),
            gv.Pit(length=0.5e-3, width=8e-3, depth=1e-3, tooth=7),
        ],
        "pitting 15 % area (about 60 pits)": [gv.Pitting(area_fraction=0.15, seed=1)],
    }
    # interleave healthy and faulty timings so that load on the machine affects both alike
    fault_ms = {}
    healthy_runs = []
    for name, faults in fault_cases.items():
        healthy_runs.append(best_ms(lambda: gv.mesh_stiffness(pair, points_per_mesh=ppm))[0])
        fault_ms[name] = best_ms(
            lambda faults=faults: gv.mesh_stiffness(pair, faults=faults, points_per_mesh=ppm)
        )[0]
    fast, fast_median = best_ms(lambda: gv.mesh_stiffness(pair, points_per_mesh=ppm))
    healthy_best = min(healthy_runs + [fast])
    ratios = {name: t / healthy_best for name, t in fault_ms.items()}
    targeted = list(ratios.values())
    tracemalloc.start()
    gv.mesh_stiffness(pair, points_per_mesh=ppm)
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()

    base_times = []
    for _ in range(3):
        t0 = time.perf_counter()
        k_quad = quad_mesh_stiffness(pair, ppm)
        base_times.append(time.perf_counter() - t0)
    slow = min(base_times) * 1e3
    diff = float(np.max(np.abs(ms.stiffness / k_quad - 1)))
    speedup = slow / fast
    ok = (
        fast <= TARGET_MS
        and speedup >= TARGET_SPEEDUP
        and diff < TARGET_DIFF
        and max(targeted) <= TARGET_FAULT_RATIO
    )
    data = {
        "case": "reference pair 23/84, full revolution, 64 positions per mesh period",
        "points": int(ms.stiffness.size),
        "gearvib_best_ms": fast,
        "gearvib_median_ms": fast_median,
        "gearvib_peak_memory_MiB": peak,
        "baseline": "per-position scipy.integrate.quad (epsrel 1e-10), same grid",
        "baseline_best_ms": slow,
        "speedup": speedup,
        "max_relative_difference": diff,
        "faulty_best_ms": fault_ms,
        "faulty_over_healthy": ratios,
        "targets": {
            "ms": TARGET_MS,
            "speedup": TARGET_SPEEDUP,
            "difference": TARGET_DIFF,
            "faulty_over_healthy": TARGET_FAULT_RATIO,
            "faulty_cases_targeted": "all",
        },
        "pass": ok,
    }
    md = (
        f"""## Mesh stiffness (`python benchmarks/bench_stiffness.py`)

Reference pair, one full revolution at 64 positions per mesh period ({ms.stiffness.size} angles), one core.

| | best of 200 (median) | peak memory |
|---|---|---|
| `gearvib.mesh_stiffness` (Gauss-Legendre, vectorised) | {fast:.2f} ms ({fast_median:.2f}; target <= {TARGET_MS:g} ms) | {peak:.1f} MiB |
| baseline: per-position `scipy.integrate.quad` | {slow:.0f} ms | |

Speed-up {speedup:.0f}x (target >= {TARGET_SPEEDUP:g}x); largest relative difference {diff:.1e} (target < {TARGET_DIFF:g}).

| faulty revolution | best of 200 | over healthy |
|---|---|---|
"""
        + "\n".join(
            f"| {name} | {fault_ms[name]:.2f} ms | {ratios[name]:.2f}x |" for name in fault_cases
        )
        + f"""

Target for every faulty case: at most {TARGET_FAULT_RATIO:g}x healthy. {"PASS" if ok else "FAIL"}."""
    )
    record("stiffness", data, md)
    print(md)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
