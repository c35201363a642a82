"""The fault cases of the study (*Modeling and Fault Analysis of Spur Gear Dynamics*): one
figure per group and a table of the stiffness changes.

    python examples/reference_faults.py [OUTPUT_FOLDER]

Writes ``crack_depth.png``, ``pit_length.png``, ``pit_width.png`` and ``fault_table.md`` (default
folder: ``docs/figures``). The table gives, for each case, the minimum and the mean mesh
stiffness over the faulty tooth's contact interval (the angles at which pinion tooth 0 is in
contact), against the healthy pair over the same angles.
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


def main(out: Path) -> None:
    warnings.simplefilter("ignore", gv.FittedRangeWarning)
    out.mkdir(parents=True, exist_ok=True)
    pair = gv.examples.reference_pair()
    healthy = gv.mesh_stiffness(pair, points_per_mesh=128)
    cases = gv.examples.reference_fault_cases()
    rows = []
    for group, faults in cases.items():
        fig, ax = plt.subplots(figsize=(7.5, 3.6), layout="constrained")
        interval = healthy.contact_interval()
        n_mesh = 128
        first = int(np.flatnonzero(interval)[0])
        offset = np.arange(-n_mesh, 3 * n_mesh)
        idx = np.mod(first + offset, healthy.stiffness.size)
        ang = np.degrees(offset * (healthy.angle[1] - healthy.angle[0]))
        ax.step(
            ang, healthy.stiffness[idx] / 1e8, where="post", color="0.35", lw=1.3, label="healthy"
        )
        for i, fault in enumerate(faults):
            ms = gv.mesh_stiffness(pair, faults=[fault], points_per_mesh=128)
            rows.append((group, fault, ms.contact_interval_summary(healthy)))
            ax.step(
                ang,
                ms.stiffness[idx] / 1e8,
                where="post",
                lw=1.2,
                color=f"C{i + 1}",
                label=fault.label(),
            )
        ax.axvspan(0, np.degrees(pair.contact_ratio * pair.mesh_angle), color="C3", alpha=0.06)
        ax.set_xlabel("pinion angle from the faulty tooth's entry into contact [deg]")
        ax.set_ylabel(r"$k_m$ [$10^8$ N/m]")
        ax.set_title(
            f"Reference pair 23/84, {group} (shaded: faulty tooth in contact)", fontsize=10
        )
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="center right")
        fig.savefig(out / f"{group.replace(' ', '_')}.png", dpi=130)
        plt.close(fig)
    lines = [
        "| case | fault | min k_m [N/m] | change | mean k_m [N/m] | change |",
        "|---|---|---|---|---|---|",
    ]
    h = rows[0][2]
    lines.append(f"| healthy | | {h['healthy_min']:.4e} | | {h['healthy_mean']:.4e} | |")
    for group, fault, r in rows:
        lines.append(
            f"| {group} | {fault.label()} | {r['min']:.4e} | {r['min_change']:+.2%} | "
            f"{r['mean']:.4e} | {r['mean_change']:+.2%} |"
        )
    (out / "fault_table.md").write_text(
        "Minimum and mean mesh stiffness over pinion tooth 0's contact interval (reference pair, "
        "128 positions per mesh period; `python examples/reference_faults.py`).\n\n"
        + "\n".join(lines)
        + "\n"
    )
    print("\n".join(lines))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/figures"))
