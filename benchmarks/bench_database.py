"""Benchmark: fault databases (issue 15's performance targets).

    python benchmarks/bench_database.py [--cases 5000] [--repeats 3] [--pairs 5] [--quick]

Measured in one run, on the reference pair, cases of 1 s at 51.2 kHz (the pinion bearing's y
acceleration, 20 dB SNR):

* replayable: constant speed, no backlash, healthy and pinion cracks (a stiffness period of one
  revolution, shorter than the record): ``gearvib.database.run`` on all cores (simulation,
  measurement, the raw RMS / kurtosis / sideband and the commit of each case; no TSA), in
  simulated seconds per wall-clock second. Baseline in the same run: ``simulate_batch`` (threads,
  simulation only) of the same cases with the replay off (``simulation.REPLAY = False``) and the
  mesh periods one after the other (``integrate.BLOCKED = False``), what a sweep cost before.
  Target >= 100.
* time-stepped: the same with ISO 1328 grade-6 errors on both gears (their hunting period,
  2.8 s, is longer than the record), as many cases, same baseline. Target >= 40.
* scaling: 1001 replayable cases on 1 and on 2 workers, ``--pairs`` pairs of runs (default 5)
  one after the other, the median pair's ratio (target >= 1.8x; a run long enough that the pool's start
  and its workers' cold first cases do not decide it), beside the ratio on the first row's cases
  and the speed-up of a trivial GIL-free loop on 2 threads after each pair (what the shared
  machine lets through).
* the full sweep: ``--cases`` cases (default 5000) of crack depths 0.5-3 mm and pitting 5-30 %
  (Latin hypercube) and healthy cases, at 1200 / 1500 / 1800 rpm and 10 / 20 / 40 N m, with
  every indicator (TSA on the pinion's shaft), in at most 5 minutes on 2 cores; the driver's
  resident memory sampled as the cases finish (flat: the driver holds no signals).

Writes ``benchmarks/results/database.json`` and the ``database`` section of
``benchmarks/results/README.md``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _record import machine_parallelism, record  # noqa: E402

import gearvib as gv  # noqa: E402
import gearvib.database as gdb  # noqa: E402
from gearvib.dynamics import integrate, simulation  # noqa: E402

WORKERS = 2


def _spec(faults, grade=("ideal",), shafts=(), speeds=("1800rpm",), torques=("20N*m",), **kw):
    return gdb.parse_spec(
        {
            "name": kw.pop("name", "bench"),
            "seed": 1,
            "record": {"duration": "1s", "fs": "51200Hz"},
            "operating": {
                "speed": list(speeds),
                "torque": list(torques),
                "grade": list(grade),
                "noise_snr": ["20dB"],
            },
            "measurement": {"sensors": ["pinion-y"]},
            "analysis": {"shafts": list(shafts)},
            "faults": faults,
            **kw,
        }
    )


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def _batch_rate(spec, workers: int) -> float:
    """simulate_batch (threads), replay off: simulated s per s of the spec's cases."""
    from gearvib import gear_errors as ge
    from gearvib.config import fault_from_spec
    from gearvib.dynamics import StaticTransmissionError

    pair = gv.examples.reference_pair()
    cases = []
    for c in spec.cases():
        kw = {"speed_rpm": c.labels["speed_rpm"], "torque": c.labels["torque"]}
        if c.fault:
            f = dict(c.fault)
            kw["faults"] = [fault_from_spec(f.pop("type"), f)]
        if c.labels["grade"] > 0:
            errs = [
                ge.GearErrors.from_grade(g, c.labels["grade"], seed=k + c.index)
                for k, g in enumerate((pair.pinion, pair.gear))
            ]
            kw["transmission_error"] = StaticTransmissionError.from_gear_errors(pair, *errs)
        cases.append(kw)
    simulation.REPLAY = False
    integrate.BLOCKED = False
    try:
        t0 = time.perf_counter()
        gv.simulate_batch(cases, pair=pair, duration=1.0, workers=workers)
        wall = time.perf_counter() - t0
    finally:
        simulation.REPLAY = True
        integrate.BLOCKED = True
    return len(cases) / wall


def _db_rate(spec, workers: int, repeats: int, cpu: list | None = None) -> list[float]:
    """The database's rates of ``repeats`` runs; each run's mean CPU time of a case [s] appended
    to ``cpu``."""
    rates = []
    for _ in range(repeats):
        times = []
        with tempfile.TemporaryDirectory() as d:
            s = gdb.run(spec, Path(d) / "db", workers=workers,
                        progress=lambda r, t=times: t.append(r["cpu_time"]))  # fmt: skip
            assert s["failed"] == 0, s
            rates.append(s["rate"])
        if cpu is not None:
            cpu.append(statistics.fmean(times))
    return rates


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--pairs", type=int, default=5, help="pairs of runs for the scaling row")
    ap.add_argument("--quick", action="store_true", help="fewer cases (a trial, not a record)")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    n_small = 20 if args.quick else 200
    # distinct cases, as in a database: crack depths by Latin hypercube (each its own mesh
    # stiffness) and a healthy baseline
    crack = {"type": "crack", "range": ["0.5mm", "3mm"], "angle": "45deg"}
    replay_spec = _spec(
        [{"type": "healthy"}, crack],
        sampling={"method": "lhs", "samples": n_small},
        name="replay",
    )
    stepped_spec = _spec(
        [{"type": "healthy"}, crack],
        grade=[6],
        sampling={"method": "lhs", "samples": n_small},
        name="stepped",
    )
    gdb.run(_spec([{"type": "healthy"}]), tempfile.mkdtemp() + "/warm", workers=1)  # JIT, caches

    res: dict = {"workers": WORKERS, "repeats": args.repeats}
    res["machine_parallel_speedup"] = machine_parallelism(WORKERS)
    for name, spec, target in (
        ("replayable", replay_spec, 100.0),
        ("time_stepped", stepped_spec, 40.0),
    ):
        rates = _db_rate(spec, WORKERS, args.repeats)
        base = _batch_rate(spec, WORKERS)
        res[name] = {
            "cases": len(spec),
            "rates": rates,
            "rate": statistics.median(rates),
            "baseline_simulate_batch_rate": base,
            "speedup_vs_baseline": statistics.median(rates) / base,
            "target": target,
            "pass": statistics.median(rates) >= target,
        }
    one = _db_rate(replay_spec, 1, args.repeats)
    # the sustained scaling: a run long enough that the pool's start, its workers' cold first
    # cases and the end (about 0.2 s together) do not decide the ratio; the short run's beside it
    long_spec = _spec(
        [{"type": "healthy"}, crack],
        sampling={"method": "lhs", "samples": 100 if args.quick else 1000},
        name="scaling",
    )
    # pairs of runs, 1 worker then 2, one after the other: the machine's load moves less within
    # a pair than over the whole benchmark; the median pair decides, the spread beside it
    pairs = []
    for _ in range(2 if args.quick else max(1, args.pairs)):
        cpu: list[float] = []
        r1 = _db_rate(long_spec, 1, 1, cpu)[0]
        r2 = _db_rate(long_spec, 2, 1, cpu)[0]
        # the cases' own CPU time moves with the machine (a busy host slows a core); the ratio
        # scaled by its change estimates what the run's overheads leave of the second worker
        pairs.append({"rate_1": r1, "rate_2": r2, "ratio": r2 / r1,
                      "case_cpu_ms_1": 1e3 * cpu[0], "case_cpu_ms_2": 1e3 * cpu[1],
                      "ratio_at_equal_case_cpu": r2 / r1 * cpu[1] / cpu[0],
                      "trivial_loop": machine_parallelism(WORKERS)})  # fmt: skip
    ratios = [q["ratio"] for q in pairs]
    mid = pairs[ratios.index(statistics.median_low(ratios))]  # a pair's rates give its ratio
    res["scaling"] = {
        "cases": len(long_spec),
        "pairs": pairs,
        "rate_1": mid["rate_1"],
        "rate_2": mid["rate_2"],
        "ratio": mid["ratio"],
        "ratios": ratios,
        "short_rate_1": statistics.median(one),
        "short_rate_2": res["replayable"]["rate"],
        "short_ratio": res["replayable"]["rate"] / statistics.median(one),
        "target": 1.8,
    }
    res["scaling"]["pass"] = res["scaling"]["ratio"] >= 1.8

    n = 200 if args.quick else args.cases
    per = max(1, -(-n // 18))  # 9 operating points x 2 fault families (+ 9 healthy cases)
    full = _spec(
        [
            {"type": "healthy"},
            {"type": "crack", "range": ["0.5mm", "3mm"], "angle": "45deg"},
            {"type": "pitting", "range": ["5%", "30%"]},
        ],
        shafts=["pinion"],
        speeds=("1200rpm", "1500rpm", "1800rpm"),
        torques=("10N*m", "20N*m", "40N*m"),
        sampling={"method": "lhs", "samples": per, "repeats": 1},
        name="full",
    )
    # healthy has no range: it is crossed once per operating point; top up with repeats
    rss = []
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        count = [0]

        def progress(_rec):
            count[0] += 1
            if count[0] % 100 == 0:
                rss.append((count[0], _rss_mb()))

        s = gdb.run(full, Path(d) / "db", workers=WORKERS, progress=progress)
        wall = time.perf_counter() - t0
    n_full = s["ran"]
    growth = rss[-1][1] - rss[0][1] if len(rss) > 1 else 0.0
    res["full"] = {
        "cases": n_full,
        "failed": s["failed"],
        "wall_s": wall,
        "projected_5000_s": wall * 5000 / max(n_full, 1),
        "target_s": 300.0,
        "rss_mb": rss,
        "rss_growth_mb": growth,
    }
    res["full"]["pass"] = res["full"]["projected_5000_s"] <= 300.0 and n_full >= 5000
    res["full"]["memory_flat"] = growth < 50.0
    ok = all(res[k]["pass"] for k in ("replayable", "time_stepped", "scaling", "full"))
    r, t, sc, f = res["replayable"], res["time_stepped"], res["scaling"], res["full"]

    def spread(v):
        return f"{statistics.median(v):.1f} ({min(v):.1f} .. {max(v):.1f})"

    def pf(x):
        return "PASS" if x else "FAIL"

    rs = sc["ratios"]
    ratios_text = f"{sc['ratio']:.2f}x ({min(rs):.2f} .. {max(rs):.2f})"
    pairs_text = "\n".join(
        f"| {q['rate_1']:.1f} -> {q['rate_2']:.1f} | {q['ratio']:.2f}x | "
        f"{q['case_cpu_ms_1']:.1f} -> {q['case_cpu_ms_2']:.1f} | "
        f"{q['ratio_at_equal_case_cpu']:.2f}x | {q['trivial_loop']:.2f}x |"
        for q in sc["pairs"]
    )

    md = f"""## Fault databases (`python benchmarks/bench_database.py`)

Issue 15's targets, on {WORKERS} cores, cases of 1 s at 51.2 kHz of the reference pair (median
and range of {args.repeats} runs; simulated seconds per wall-clock second, each case simulated,
measured, given its raw RMS, kurtosis and sideband level and committed; the rate includes the
run's start, its workers' first cases and its end). Baseline in the same run: `simulate_batch`
(threads, simulation only, every signal recorded) of the same cases with the replay off and the
mesh periods one after the other, what a sweep cost before. A trivial GIL-free loop ran {res["machine_parallel_speedup"]:.2f}x faster on 2
threads than on one in this run (2.0 on an idle machine).

| row | cases | gearvib.database | baseline | speed-up | target |
|---|---|---|---|---|---|
| constant speed, healthy and pinion cracks (replayed from one stiffness period) | {r["cases"]} | {spread(r["rates"])} | {r["baseline_simulate_batch_rate"]:.1f} | {r["speedup_vs_baseline"]:.1f}x | {pf(r["pass"])} (>= 100) |
| grade-6 errors on both gears (time-stepped: a 2.8 s hunting period) | {t["cases"]} | {spread(t["rates"])} | {t["baseline_simulate_batch_rate"]:.1f} | {t["speedup_vs_baseline"]:.1f}x | {pf(t["pass"])} (>= 40) |
| 1 -> 2 workers, replayable cases (median of {len(sc["ratios"])} pairs of runs) | {sc["cases"]} | {sc["rate_1"]:.1f} -> {sc["rate_2"]:.1f} | | {ratios_text} | {pf(sc["pass"])} (>= 1.8x) |

The pairs of runs, 1 worker then 2 (the median is the lower middle pair). A case's CPU time
(its thread's, without the commit) moves with the shared machine's load; the ratio scaled by
its change estimates what the run's own overheads (the pool, the driver, the commits) leave of
the second worker (an estimate: the CPU time also differs between the driver's process, where
one worker runs the cases, and the forked workers). The trivial loop was measured just after
each pair.

| rate, 1 -> 2 workers | ratio | a case's CPU time [ms] | ratio at equal case CPU time | trivial loop |
|---|---|---|---|---|
{pairs_text}

1 -> 2 workers on the first row's {r["cases"]} cases (a run of about 2 s, of which the pool's
start, its workers' cold first cases and the end take about 0.2 s; one worker runs the cases in
the driver's own process and pays none of it): {sc["short_rate_1"]:.1f} -> {sc["short_rate_2"]:.1f},
{sc["short_ratio"]:.2f}x.

The full sweep: {f["cases"]} cases (healthy, crack 0.5-3 mm and pitting 5-30 % by Latin hypercube,
1200 / 1500 / 1800 rpm, 10 / 20 / 40 N m, 20 dB SNR) with every indicator (TSA on the pinion's
shaft) in {f["wall_s"]:.0f} s on {WORKERS} workers: {pf(f["pass"])} (5000 cases in at most 300 s;
{f["projected_5000_s"]:.0f} s per 5000). The driver's resident memory grew by
{f["rss_growth_mb"]:.1f} MB from the 100th case to the last ({pf(f["memory_flat"])}: flat,
under 50 MB).

Targets: {"PASS" if ok else "FAIL"}.
"""
    if not args.quick:
        record("database", res, md)
    print(md)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
