"""Benchmark of the dynamics: compiled fixed-step RK4 vs scipy's solve_ivp, batch throughput, JIT.

Run ``python benchmarks/bench_dynamics.py`` (about two minutes on 2 cores). Writes
``benchmarks/results/dynamics.json`` and the ``dynamics`` section of
``benchmarks/results/README.md``.

Measured in the same run, on the reference pair at 1800 rpm and 20 N m:

* accuracy: the DTE of ``gearvib.simulate`` (default step, point samples) against DOP853 at
  rtol 1e-10 with atol scaled per state component, both on the same model, over
  ``ACCURACY_SPAN`` seconds;
* speed: one simulated second on one core after warm-up (best of ``REPEATS``), healthy and
  cracked, with the default anti-aliased recording and with point samples (``antialias=False``,
  what solve_ivp gives, used for the speed-up); the mesh stiffness is precomputed (it has its own
  benchmark) and timed apart. Also with the direct kernel alone (no step maps,
  ``gearvib.dynamics.integrate.USE_STEP_MAPS = False``), the earlier default, same run, and
  with ``oversample=8``;
* baseline: solve_ivp RK45 at the loosest rtol (of 1e-3 ... 1e-7) that reaches 1e-3 of the
  peak-to-peak DTE against the same DOP853 solution, time per simulated second;
* batch: ``simulate_batch`` on all cores, 1 s cases, simulated seconds per wall-clock second
  (and with the direct kernel alone);
* JIT: first call in a fresh process with an empty numba cache (compile), and again with the
  cache filled (load), each in a subprocess.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _record import machine_parallelism, record  # noqa: E402

import gearvib as gv  # noqa: E402
from gearvib.dynamics import integrate as itg  # noqa: E402
from gearvib.dynamics import simulate, simulate_batch, solve_adaptive, warmup  # noqa: E402

REPEATS = 5
ACCURACY_SPAN = 0.1
TARGET_TIME = 0.15
TARGET_SPEEDUP = 50.0
TARGET_BATCH = 20.0


def _jit_times() -> dict:
    code = (
        "import time; t=time.perf_counter(); from gearvib.dynamics import warmup; warmup(); "
        "print(time.perf_counter()-t)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout.split()[-1]
        )
        warm = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout.split()[-1]
        )
    return {"compile_s": cold, "cached_load_s": warm}


def _dte(pair, q):
    return pair.pinion.base_radius * q[:, 2] - pair.gear.base_radius * q[:, 5]


def main() -> None:
    warnings.simplefilter("ignore")
    jit = _jit_times()
    warmup()
    pair = gv.examples.reference_pair()
    t0 = time.perf_counter()
    healthy = gv.mesh_stiffness(pair)
    t_mesh_h = time.perf_counter() - t0
    crack = gv.RootCrack(depth=1.5e-3, angle=np.deg2rad(45))
    t0 = time.perf_counter()
    cracked = gv.mesh_stiffness(pair, faults=[crack])
    t_mesh_c = time.perf_counter() - t0
    cases = {"healthy": healthy, "crack 1.5 mm": cracked}

    # default recording (anti-aliased: low-pass and decimation) and point samples, which is what
    # solve_ivp gives: the speed-up over RK45 compares like with like
    speed, speed_points, speed_direct, speed_ov8, kernels = {}, {}, {}, {}, {}
    for name, ms in cases.items():
        for target, kw, maps in (
            (speed, {}, True),
            (speed_points, {"antialias": False}, True),
            (speed_direct, {}, False),
            (speed_ov8, {"oversample": 8}, True),
        ):
            itg.USE_STEP_MAPS = maps
            times = []
            for _ in range(REPEATS):
                t0 = time.perf_counter()
                r = simulate(pair, mesh=ms, duration=1.0, **kw)
                times.append(time.perf_counter() - t0)
            target[name] = min(times)
            if target is speed:
                kernels[name] = r.metadata["kernel"]
        itg.USE_STEP_MAPS = True

    accuracy = {}
    for name, ms in cases.items():
        # point samples at the adaptive solver's instants: the integration's own accuracy
        r = simulate(pair, mesh=ms, duration=ACCURACY_SPAN, antialias=False)
        x0 = np.concatenate([r.displacement[0], r.velocity[0]])
        t0 = time.perf_counter()
        q, _, nfev = solve_adaptive(r.model, x0, ACCURACY_SPAN, r.fs, method="DOP853", rtol=1e-10)
        t_adaptive = time.perf_counter() - t0
        dte_adaptive = _dte(pair, q)
        p2p = np.ptp(dte_adaptive)
        err = float(np.max(np.abs(r.dte - dte_adaptive)) / p2p)
        rk45 = None
        for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
            t0 = time.perf_counter()
            q45, _, nf45 = solve_adaptive(
                r.model, x0, ACCURACY_SPAN, r.fs, method="RK45", rtol=rtol, segments="jumps"
            )
            el = time.perf_counter() - t0
            e45 = float(np.max(np.abs(_dte(pair, q45) - dte_adaptive)) / p2p)
            if e45 <= 1e-3:
                rk45 = {"rtol": rtol, "error": e45, "time_per_s": el / ACCURACY_SPAN, "nfev": nf45}
                break
        accuracy[name] = {
            "error": err,
            "adaptive_time_s": t_adaptive,
            "adaptive_nfev": nfev,
            "rk45": rk45,
        }

    batch_cases = [
        {
            "mesh": healthy if i % 2 == 0 else cracked,
            "torque": 10.0 + 5 * i,
            "speed_rpm": 1500.0 + 100 * i,
        }
        for i in range(8)
    ]
    simulate_batch(batch_cases[:2], pair=pair, duration=1.0)
    batch = {}
    for workers in (1, os.cpu_count() or 1):
        runs = []
        for _ in range(3):
            t0 = time.perf_counter()
            simulate_batch(batch_cases, pair=pair, duration=1.0, workers=workers)
            runs.append(time.perf_counter() - t0)
        batch[workers] = len(batch_cases) / min(runs)
    cores_all = os.cpu_count() or 1
    runs = []
    for _ in range(3):
        t0 = time.perf_counter()
        simulate_batch(batch_cases, pair=pair, duration=1.0, workers=cores_all, antialias=False)
        runs.append(time.perf_counter() - t0)
    batch_points = len(batch_cases) / min(runs)
    itg.USE_STEP_MAPS = False
    runs = []
    for _ in range(3):
        t0 = time.perf_counter()
        simulate_batch(batch_cases, pair=pair, duration=1.0, workers=cores_all)
        runs.append(time.perf_counter() - t0)
    batch_direct = len(batch_cases) / min(runs)
    itg.USE_STEP_MAPS = True

    parallelism = machine_parallelism(os.cpu_count() or 1)
    meta = simulate(pair, mesh=healthy, duration=1.0).metadata
    ok_time = all(t <= TARGET_TIME for t in speed.values())
    ok_acc = all(a["error"] <= 1e-3 for a in accuracy.values())
    speedups = {
        n: accuracy[n]["rk45"]["time_per_s"] / speed_points[n]
        for n in cases
        if accuracy[n]["rk45"] is not None
    }
    ok_speedup = len(speedups) == len(cases) and all(s >= TARGET_SPEEDUP for s in speedups.values())
    cores = max(batch)
    ok_batch = batch[cores] >= TARGET_BATCH
    data = {
        "speed_s_per_simulated_s": speed,
        "speed_point_samples_s_per_simulated_s": speed_points,
        "speed_direct_kernel_s_per_simulated_s": speed_direct,
        "speed_oversample_8_s_per_simulated_s": speed_ov8,
        "kernel": kernels,
        "mesh_stiffness_s": {"healthy": t_mesh_h, "crack 1.5 mm": t_mesh_c},
        "accuracy": accuracy,
        "speedup_vs_rk45": speedups,
        "batch_simulated_s_per_s": batch,
        "batch_point_samples_simulated_s_per_s": batch_points,
        "batch_direct_kernel_simulated_s_per_s": batch_direct,
        "machine_parallel_speedup": parallelism,
        "jit": jit,
        "step": {
            k: meta[k]
            for k in ("highest_frequency", "step_max", "step_min", "steps_per_mesh", "omega_h")
        },
        "pass": {"time": ok_time, "accuracy": ok_acc, "speedup": ok_speedup, "batch": ok_batch},
    }
    rows = "\n".join(
        f"| {n} | {speed[n] * 1e3:.0f} ms | {speed_points[n] * 1e3:.0f} ms | "
        f"{speed_direct[n] * 1e3:.0f} ms | "
        f"{accuracy[n]['error']:.1e} | "
        + (
            f"{accuracy[n]['rk45']['time_per_s']:.2f} s (rtol {accuracy[n]['rk45']['rtol']:g}, "
            f"error {accuracy[n]['rk45']['error']:.1e}) | {speedups[n]:.0f}x |"
            if accuracy[n]["rk45"]
            else "not reached | - |"
        )
        for n in cases
    )
    md = f"""
## Dynamics (`python benchmarks/bench_dynamics.py`)

Reference pair, 1800 rpm, 20 N m, 51.2 kHz output, one simulated second on one core after
warm-up (best of {REPEATS}: the median moves with other jobs on a shared machine; mesh stiffness precomputed: {t_mesh_h * 1e3:.0f} ms healthy,
{t_mesh_c * 1e3:.0f} ms cracked). Error: max |DTE - DTE_DOP853| / peak-to-peak, against DOP853 at
rtol 1e-10 (atol scaled per component) over {ACCURACY_SPAN:g} s, same model. Baseline: solve_ivp
RK45 at the loosest rtol reaching 1e-3, restarted at the stiffness jumps, same run.
Kernel: {kernels["healthy"]} healthy, {kernels["crack 1.5 mm"]} cracked; "direct kernel": the
same steps without the step maps (four evaluations of the equations of motion a step).
With `oversample=8` (a lower floor of folded lines): {speed_ov8["healthy"] * 1e3:.0f} ms healthy,
{speed_ov8["crack 1.5 mm"] * 1e3:.0f} ms cracked.

| case | gearvib (1 s), default recording | point samples | direct kernel, default recording | error | RK45 per simulated s | speed-up (point samples) |
|---|---|---|---|---|---|---|
{rows}

At constant speed without backlash these seconds are replayed from one stiffness period
(`simulation.REPLAY`, exact to 1e-10 of each channel's range); the accuracy column compares the
replayed record with DOP853 over its first 0.1 s.

Step: omega_max h = {meta["omega_h"]:.2f} (highest mode {meta["highest_frequency"]:.0f} Hz),
{meta["steps_per_mesh"]} steps per mesh period, h = {meta["step_min"] * 1e6:.2f} to
{meta["step_max"] * 1e6:.2f} us. Batch (`simulate_batch`, 8 cases of 1 s):
{batch[1]:.1f} simulated s per s on 1 core, {batch[cores]:.1f} on {cores} cores ({batch_points:.1f} on {cores}
cores with point samples, `antialias=False`; {batch_direct:.1f} on {cores} cores with the direct
kernel alone; a trivial GIL-free
numba loop on {cores} threads ran {parallelism:.2f}x faster than on one in the same run: the other
developers' jobs share the cores).
JIT: {jit["compile_s"]:.1f} s to compile in a fresh process, {jit["cached_load_s"]:.2f} s
from numba's cache.

Targets: <= {TARGET_TIME} s per simulated second {"PASS" if ok_time else "FAIL"}; error <= 1e-3
{"PASS" if ok_acc else "FAIL"}; >= {TARGET_SPEEDUP:g}x RK45 {"PASS" if ok_speedup else "FAIL"};
batch >= {TARGET_BATCH:g} simulated s per s on {cores} cores {"PASS" if ok_batch else "FAIL"}.
"""
    record("dynamics", data, md)
    print(md)


if __name__ == "__main__":
    main()
