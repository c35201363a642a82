"""Benchmark: a 28-channel measured-style record analysed with one tracked speed.

    python benchmarks/bench_measured.py [--repeats N]

Target (issue 11): 28 channels of 11 s at 25.6 kHz, the speed tracked from the mesh, analysed in
under 5 s on 2 cores (``gearvib.signal.analyze_channels``: a reference channel chosen, its speed
tracked once, the channels analysed in threads). Baseline in the same run: every channel
analysed on its own, one after another, each tracking its own speed (``analyze_signal`` in a
loop, what the API offered before). The record is synthetic but shaped like the rig recording
that motivated the target: a 23-tooth pinion at 1999.77 rpm (nominal 2000 rpm), speed wandering
by 0.1 % over the record, sideband families of a local fault, each channel its own gain, phase
and noise. The command line's wall time (``gearvib analyze FILE --channel all``, a fresh
process: imports and reading the file included) is recorded too.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _record import record  # noqa: E402

import gearvib as gv  # noqa: E402

TARGET_S = 5.0
FS, DURATION, CHANNELS, TEETH, RPM, NOMINAL_RPM = 25600.0, 11.0, 28, 23, 1999.77, 2000.0


def rig_record() -> gv.Signal:
    fr = RPM / 60
    t = np.arange(int(DURATION * FS)) / FS
    # the speed wanders by 0.1 % (a slow sinusoid), as revolution-to-revolution on a rig
    theta = 2 * np.pi * fr * (t + 1e-3 * DURATION / (2 * np.pi) * np.sin(2 * np.pi * t / DURATION))
    mod = 1 + 0.2 * np.cos(theta) + 0.08 * np.cos(2 * theta) + 0.04 * np.cos(3 * theta)
    rng = np.random.default_rng(11)
    cols = []
    for _ in range(CHANNELS):
        g, p = rng.uniform(0.3, 1.0), rng.uniform(0, 2 * np.pi)
        mesh = sum(a * np.cos(k * TEETH * theta + k * p) for k, a in enumerate((1.0, 0.5, 0.3), 1))
        cols.append(g * mesh * mod + 0.3 * rng.normal(size=t.size))
    names = tuple(f"Input{c + 1}(t)" for c in range(CHANNELS))
    return gv.Signal(np.column_stack(cols), FS, names, ("m/s^2",) * CHANNELS)


def timed(fn, repeats: int) -> tuple[list[float], object]:
    out = fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    sig = rig_record()
    nominal = NOMINAL_RPM / 60

    def ours():
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gv.signal.SpeedWarning)
            return gv.signal.analyze_channels(sig, teeth=TEETH, channels="all", shaft_hz=nominal)

    def baseline():
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gv.signal.SpeedWarning)
            return [
                gv.analyze_signal(sig.data[:, c], FS, teeth=TEETH, shaft_hz=nominal)
                for c in range(CHANNELS)
            ]

    t_ours, rec = timed(ours, args.repeats)
    t_base, base = timed(baseline, args.repeats)
    speeds = [r.shaft_hz for r in base]
    agree = max(abs(s / rec.speed.shaft_hz - 1) for s in speeds)
    # the CLI end to end: a fresh process reading a MAT file
    with tempfile.TemporaryDirectory() as tmp:
        import scipy.io

        path = Path(tmp) / "rig.mat"
        scipy.io.savemat(path, {"Data1": sig.data, "SampFreq": FS})
        cmd = [sys.executable, "-m", "gearvib", "analyze", str(path), "--teeth", str(TEETH),
               "--shaft-hz", f"{NOMINAL_RPM:g}rpm", "--channel", "all", "--no-plot", "--json"]  # fmt: skip
        t_cli = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            done = subprocess.run(cmd, capture_output=True, text=True)
            t_cli.append(time.perf_counter() - t0)
            if done.returncode:
                print(done.stderr)
                return 2
    probe = (
        "import time; t = time.perf_counter(); import scipy.signal; print(time.perf_counter() - t)"
    )
    t_import = [
        float(subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True).stdout)
        for _ in range(args.repeats)
    ]
    med = statistics.median(t_ours)
    ok = med < TARGET_S
    data = {
        "record": {"channels": CHANNELS, "duration_s": DURATION, "fs": FS, "teeth": TEETH},
        "analyze_channels_s": t_ours,
        "baseline_per_channel_tracking_s": t_base,
        "speedup_median": statistics.median(t_base) / med,
        "cli_wall_s": t_cli,
        "import_scipy_signal_s": t_import,
        "tracked_shaft_hz": rec.speed.shaft_hz,
        "true_mean_shaft_hz": RPM / 60,
        "reference": rec.reference,
        "largest_speed_difference_of_the_baseline": agree,
        "target_s": TARGET_S,
        "pass": ok,
    }

    def span(ts):
        return f"{statistics.median(ts):.2f} s ({min(ts):.2f} .. {max(ts):.2f})"

    md = f"""## Measured record, 28 channels (`python benchmarks/bench_measured.py`)

{CHANNELS} channels of {DURATION:g} s at {FS:g} Hz (synthetic, shaped like a rig record: 23-tooth
pinion at {RPM} rpm, nominal {NOMINAL_RPM:g} rpm), every channel analysed (TSA, spectra,
sidebands, 17 indicators, speed report), the speed tracked from the mesh. Median of
{args.repeats} after a warm-up, with the range; both rows in the same run.

| | wall time |
|---|---|
| `analyze_channels`: one reference speed, channels in threads | {span(t_ours)} (target < {TARGET_S:g} s) |
| baseline: `analyze_signal` per channel, each tracking its own speed, in turn | {span(t_base)} |
| `gearvib analyze FILE --channel all` (fresh process: imports, reading the MAT file) | {span(t_cli)} |

Of the command's time, importing `scipy.signal` in a fresh process alone takes
{span(t_import)}. Speed-up over the baseline {statistics.median(t_base) / med:.2f}x. Tracked speed
{rec.speed.shaft_hz:.6f} Hz on {rec.reference} (true mean {RPM / 60:.6f} Hz); the baseline's 28
speeds agree with it within {agree:.1e}. {"PASS" if ok else "FAIL"}.
"""
    record("measured", data, md)
    print(md)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
