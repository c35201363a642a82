"""The reference pair's simulated vibration, healthy and with the 1.5 mm root crack of the study
(*Modeling and Fault Analysis of Spur Gear Dynamics*).

    python examples/reference_response.py [OUTPUT_FOLDER]

Writes ``crack_response.png`` (default folder: ``docs/figures``): the dynamic transmission
error over two pinion revolutions, its change by the crack (once per revolution, every 33 ms),
and the pinion acceleration's spectrum around the second mesh harmonic (the crack's sidebands
at 30 Hz spacing), at 1800 rpm and 20 N m.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import gearvib as gv  # noqa: E402


def main(out: Path) -> Path:
    warnings.simplefilter("ignore", gv.FittedRangeWarning)
    out.mkdir(parents=True, exist_ok=True)
    pair = gv.examples.reference_pair()
    runs = {
        "healthy": gv.simulate(pair, duration=2.0),
        "root crack 1.5 mm, 45 deg": gv.simulate(
            pair, faults=[gv.RootCrack(depth=1.5e-3, angle=np.deg2rad(45))], duration=2.0
        ),
    }
    fig, (ax_t, ax_d, ax_f) = plt.subplots(
        3, 1, figsize=(8, 8.2), layout="constrained", height_ratios=(1.0, 0.8, 1.2)
    )
    healthy, cracked = runs.values()
    keep = healthy.time < 2 / 30
    ms = healthy.time[keep] * 1e3
    ax_d.plot(ms, (cracked.dte - healthy.dte)[keep] * 1e6, color="C3", lw=0.8)
    ax_d.set_xlabel("time [ms]")
    ax_d.set_ylabel("cracked - healthy [µm]")
    ax_d.set_title("The change of the DTE: the cracked tooth's mesh, every 33.3 ms", fontsize=10)
    for (label, r), colour in zip(runs.items(), ("0.45", "C3"), strict=True):
        ax_t.plot(ms, r.dte[keep] * 1e6, color=colour, lw=0.8, label=label)
        x = r.channel("acc_y_p")
        amp = np.abs(np.fft.rfft(x * np.hanning(x.size))) * 4 / x.size
        f = np.fft.rfftfreq(x.size, 1 / r.fs)
        band = (f > 1380 - 200) & (f < 1380 + 200)
        ax_f.semilogy(f[band], amp[band], color=colour, lw=0.9, label=label)
    ax_t.set_xlabel("time [ms]")
    ax_t.set_ylabel("dynamic transmission error [µm]")
    ax_t.set_title("Reference pair at 1800 rpm, 20 N m: dynamic transmission error", fontsize=10)
    ax_t.legend(loc="upper right", fontsize=8)
    for k in range(-6, 7):
        ax_f.axvline(1380 + 30 * k, color="0.85", lw=0.6, zorder=0)
    ax_f.set_xlabel("frequency [Hz] (grey: second mesh harmonic ± multiples of 30 Hz)")
    ax_f.set_ylabel("pinion acceleration [m/s²]")
    ax_f.set_title("Sidebands at the shaft frequency around the mesh harmonic", fontsize=10)
    ax_f.legend(loc="upper right", fontsize=8)
    path = out / "crack_response.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/figures")))
