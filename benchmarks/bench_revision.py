"""This tree against an earlier revision, on the same workload in the same run.

Run ``python benchmarks/bench_revision.py REV`` (a commit, tag or branch; about three minutes).
The revision is checked out into a temporary git worktree and each side runs the same script of
the public API in its own subprocess (``PYTHONPATH`` pointing at its ``src``), alternating
``--rounds`` times so that the shared machine's load falls on both alike. Each subprocess warms
the numba kernels up first (compiled into its own cache folder) and then times, best of
``--repeats``:

* ``gv.simulate`` of one simulated second of the study's pair at 1800 rpm and 20 N m, healthy and
  with the 1.5 mm root crack, default recording (mesh stiffness precomputed);
* the same with point samples (``antialias=False``), and the cracked pair with a backlash of
  50 um (nonlinear: the direct kernel, where the other runs take the linear model's step maps);
* ``gv.simulate_batch`` of 8 one-second cases on all cores (simulated seconds per second);
* ``gv.mesh_stiffness`` of the cracked pair.

It also checks that both sides give the same DTE and mesh force, bit for bit. Writes
``benchmarks/results/revision.json`` and the ``revision`` section of
``benchmarks/results/README.md``: for each figure the median over the rounds on each side, the
ratio this tree / the revision, and the spread of the ratios over the rounds.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _record import record  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

WORKLOAD = r"""
import json, os, sys, time, warnings
import numpy as np
import gearvib as gv
warnings.simplefilter("ignore")
repeats = int(sys.argv[1])
pair = gv.examples.reference_pair()
crack = gv.RootCrack(depth=1.5e-3, angle=np.deg2rad(45))
t0 = time.perf_counter()
cracked = gv.mesh_stiffness(pair, faults=[crack])
t_mesh = time.perf_counter() - t0
healthy = gv.mesh_stiffness(pair)
gv.simulate(pair, mesh=healthy, duration=0.1)  # compile or load the kernels
gv.simulate(pair, mesh=cracked, duration=0.1, antialias=False)
gv.simulate(pair, mesh=cracked, duration=0.1, backlash=5e-5)
out = {"mesh_stiffness_crack": t_mesh}
for name, ms in (("healthy", healthy), ("crack", cracked)):
    for label, kw in (("", {}), ("_points", {"antialias": False})):
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = gv.simulate(pair, mesh=ms, duration=1.0, **kw)
            times.append(time.perf_counter() - t0)
        out[f"simulate_{name}{label}"] = min(times)
        if not label:
            out[f"digest_{name}"] = [float(np.sum(r.dte)), float(np.sum(r.mesh_force)),
                                     r.dte[:64].tobytes().hex(), r.mesh_force[:64].tobytes().hex()]
times = []
for _ in range(repeats):  # backlash: nonlinear, the direct kernel
    t0 = time.perf_counter()
    r = gv.simulate(pair, mesh=cracked, duration=1.0, backlash=5e-5)
    times.append(time.perf_counter() - t0)
out["simulate_crack_backlash"] = min(times)
out["digest_backlash"] = [r.dte[:64].tobytes().hex(), r.mesh_force[:64].tobytes().hex()]
cases = [{"mesh": healthy if i % 2 == 0 else cracked, "torque": 10.0 + 5 * i,
          "speed_rpm": 1500.0 + 100 * i} for i in range(8)]
runs = []
for _ in range(2):
    t0 = time.perf_counter()
    gv.simulate_batch(cases, pair=pair, duration=1.0, workers=os.cpu_count() or 1)
    runs.append(time.perf_counter() - t0)
out["batch_rate"] = len(cases) / min(runs)
print(json.dumps(out))
"""

#: Figures where smaller is better (times); the others are rates.
TIMES = (
    "simulate_healthy",
    "simulate_crack",
    "simulate_healthy_points",
    "simulate_crack_points",
    "simulate_crack_backlash",
    "mesh_stiffness_crack",
)
RATES = ("batch_rate",)


def _run(src: Path, cache: Path, repeats: int) -> dict:
    env = {
        **os.environ,
        "PYTHONPATH": str(src),
        "NUMBA_CACHE_DIR": str(cache),
        "OMP_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
    }
    proc = subprocess.run(
        [sys.executable, "-c", WORKLOAD, str(repeats)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=tempfile.gettempdir(),
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("revision", help="the earlier revision (commit, tag, branch)")
    parser.add_argument("--rounds", type=int, default=3, help="alternations (default 3)")
    parser.add_argument("--repeats", type=int, default=3, help="best of, per figure (default 3)")
    args = parser.parse_args()
    rev = subprocess.run(
        ["git", "rev-parse", "--short", args.revision],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = tmp / "base"
        subprocess.run(
            ["git", "worktree", "add", "--detach", "-q", str(base), rev], cwd=ROOT, check=True
        )
        try:
            sides = {
                "this tree": (ROOT / "src", tmp / "cache-new"),
                rev: (base / "src", tmp / "cache-old"),
            }
            results: dict[str, list[dict]] = {k: [] for k in sides}
            for i in range(args.rounds):
                order = list(sides) if i % 2 == 0 else list(sides)[::-1]
                for side in order:
                    src, cache = sides[side]
                    results[side].append(_run(src, cache, args.repeats))
                    print(f"round {i + 1}, {side}: done", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT)
    new, old = results["this tree"], results[rev]
    same = all(
        n[f"digest_{c}"] == o[f"digest_{c}"]
        for n in new
        for o in old
        for c in ("healthy", "crack", "backlash")
    )
    rows = {}
    for key in TIMES + RATES:
        a = np.array([r[key] for r in new])
        b = np.array([r[key] for r in old])
        ratios = a / b  # round by round: the two sides ran back to back
        rows[key] = {
            "this_tree": float(np.median(a)),
            "revision": float(np.median(b)),
            "ratio": float(np.median(ratios)),
            "ratio_min": float(ratios.min()),
            "ratio_max": float(ratios.max()),
        }
    lines = [
        f"This tree ({head} and its working tree) against revision `{rev}`, the same public-API "
        f"workload alternated over {args.rounds} rounds in one run (best of {args.repeats} per "
        "round; medians; the ratio is this tree / the revision, with its range over the rounds; "
        "for times lower is better, for the batch rate higher).",
        "",
        "| figure | this tree | revision | ratio (range) |",
        "|---|---|---|---|",
    ]
    for key, row in rows.items():
        unit = " s" if key in TIMES else " sim-s/s"
        lines.append(
            f"| {key} | {row['this_tree']:.4g}{unit} | {row['revision']:.4g}{unit} | "
            f"{row['ratio']:.3f} ({row['ratio_min']:.3f} to {row['ratio_max']:.3f}) |"
        )
    lines += [
        "",
        f"DTE and mesh force identical bit for bit on both sides: {'yes' if same else 'NO'}.",
    ]
    data = {
        "revision": rev,
        "head": head,
        "rounds": args.rounds,
        "identical": same,
        "figures": rows,
    }
    record("revision", data, "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
