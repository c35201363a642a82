"""Benchmark: full analysis of a 10 s, 51.2 kHz gear signal on one core.

    python benchmarks/bench_analysis.py

Target (issue 5): TSA + raw/order/envelope spectra + sideband table + every indicator in under
0.5 s on one core after warm-up. Baseline in the same run: a naive TSA that loops over the
revolutions and builds a ``scipy.interpolate.interp1d`` per revolution (the textbook
implementation), on the same signal and the same resampling grid; the two averages must agree.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_var] = "1"

import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy import interpolate  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _record import record  # noqa: E402

import gearvib as gv  # noqa: E402

TARGET_S = 0.5
FS, DURATION, TEETH, SHAFT_HZ = 51200.0, 10.0, 23, 30.0
REPEATS = 7


def naive_tsa(x: np.ndarray, fs: float, shaft_hz: float, points: int) -> np.ndarray:
    """One interp1d per revolution, revolutions accumulated in a Python loop."""
    t = np.arange(x.size) / fs
    period = 1.0 / shaft_hz
    n_rev = int(np.floor(((x.size - 1) / fs) / period + 1.0 / points + 1e-9))
    acc = np.zeros(points)
    for r in range(n_rev):
        t0 = r * period
        i0 = max(int(np.floor(t0 * fs)) - 1, 0)
        i1 = min(int(np.ceil((t0 + period) * fs)) + 2, x.size)
        f = interpolate.interp1d(
            t[i0:i1],
            x[i0:i1],
            kind="linear",
            assume_sorted=True,
            bounds_error=False,
            fill_value=(x[i0], x[i1 - 1]),
        )
        acc += f(t0 + period * np.arange(points) / points)
    return acc / n_rev


def timed(fn, repeats: int = REPEATS) -> tuple[float, object]:
    fn()  # warm-up
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> int:
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    except (AttributeError, OSError):
        pass
    x = gv.signal.synthetic_gear_signal(fs=FS, duration=DURATION, teeth=TEETH, shaft_hz=SHAFT_HZ)
    t_full, res = timed(
        lambda: gv.analyze_signal(x, FS, teeth=TEETH, shaft_hz=SHAFT_HZ, track_speed=False)
    )
    t_track, res_tr = timed(lambda: gv.analyze_signal(x, FS, teeth=TEETH))
    t_cubic, _ = timed(lambda: gv.time_synchronous_average(x, FS, shaft_hz=SHAFT_HZ))
    # like with like against the linear baseline: linear, without the band-limited upsampling
    t_tsa, tsa = timed(
        lambda: gv.time_synchronous_average(
            x, FS, shaft_hz=SHAFT_HZ, interpolation="linear", upsample=1
        )
    )
    points = tsa.points_per_rev
    t_naive, naive = timed(lambda: naive_tsa(x, FS, SHAFT_HZ, points), repeats=3)
    diff = float(np.max(np.abs(naive - tsa.average)))
    ok = t_full < TARGET_S and t_track < TARGET_S and diff < 1e-9
    data = {
        "signal": {
            "fs": FS,
            "duration_s": DURATION,
            "samples": x.size,
            "teeth": TEETH,
            "shaft_hz": SHAFT_HZ,
            "revolutions": tsa.n_revolutions,
            "points_per_rev": points,
        },
        "full_analysis_nominal_s": t_full,
        "full_analysis_mesh_tracking_s": t_track,
        "tsa_vectorised_linear_s": t_tsa,
        "tsa_default_cubic_s": t_cubic,
        "baseline_naive_loop_tsa_s": t_naive,
        "tsa_speedup": t_naive / t_tsa,
        "max_abs_difference_tsa": diff,
        "target_s": TARGET_S,
        "pass": ok,
        "indicators": res.indicators,
        "tracked_shaft_hz": res_tr.shaft_hz,
    }
    md = f"""## Signal analysis (`python benchmarks/bench_analysis.py`)

Synthetic 23-tooth gear signal, 10 s at 51.2 kHz ({x.size} samples, {tsa.n_revolutions}
revolutions, {points} points per revolution), one core, median of {REPEATS} after warm-up.
Full analysis = TSA (4x band-limited upsampling, cubic) + regular/residual/difference + raw, order and envelope spectra +
sideband table + all 17 indicators (`gearvib.analyze_signal`).

| | median time |
|---|---|
| full analysis, nominal speed | {1e3 * t_full:.0f} ms (target < {1e3 * TARGET_S:.0f} ms) |
| full analysis, speed tracked from the mesh | {1e3 * t_track:.0f} ms (target < {1e3 * TARGET_S:.0f} ms) |
| TSA alone, linear, no upsampling (vectorised `np.interp`, all revolutions at once) | {1e3 * t_tsa:.1f} ms |
| TSA alone, the default (4x band-limited upsampling, cubic B-spline) | {1e3 * t_cubic:.1f} ms |
| baseline: per-revolution loop, one `scipy.interpolate.interp1d` each | {1e3 * t_naive:.1f} ms |

TSA speed-up over the baseline (both linear) {t_naive / t_tsa:.1f}x; largest difference between
the two averages {diff:.1e}.
{"PASS" if ok else "FAIL"}.
"""
    record("analysis", data, md)
    print(md)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
