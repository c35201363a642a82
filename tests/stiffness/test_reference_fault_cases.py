"""The fault cases of the study (*Modeling and Fault Analysis of Spur Gear Dynamics*,
sections 3.1, 3.2): trends the study reports, and the example script that draws them.

The study gives no numbers for these cases, only that the reduction grows with crack depth and
with pit length and width, and that it is more sensitive to pit width. Regenerate the figures and
table with ``python examples/reference_faults.py``.
"""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest

import gearvib as gv

pytestmark = pytest.mark.filterwarnings("ignore::gearvib.errors.FittedRangeWarning")


@pytest.fixture(scope="module")
def table(pair):
    healthy = gv.mesh_stiffness(pair)
    return {
        group: [
            gv.mesh_stiffness(pair, faults=[f]).contact_interval_summary(healthy) for f in faults
        ]
        for group, faults in gv.examples.reference_fault_cases().items()
    }


def test_cases_are_the_studys(table):
    cases = gv.examples.reference_fault_cases()
    assert [f.depth for f in cases["crack depth"]] == pytest.approx([1e-3, 1.5e-3, 2e-3])
    assert all(f.angle == pytest.approx(0.25 * 3.141592653589793) for f in cases["crack depth"])
    assert [f.length for f in cases["pit length"]] == pytest.approx([0.5e-3, 0.7e-3, 0.9e-3])
    assert [f.width for f in cases["pit width"]] == pytest.approx([4e-3, 8e-3, 12e-3])


@pytest.mark.parametrize("group", ["crack depth", "pit length", "pit width"])
def test_reduction_grows_with_severity(table, group):
    rows = table[group]
    mins = [r["min_change"] for r in rows]
    means = [r["mean_change"] for r in rows]
    assert all(m < 0 for m in mins + means)
    assert mins[0] > mins[1] > mins[2]
    assert means[0] > means[1] > means[2]


def test_more_sensitive_to_pit_width_than_length(table):
    """Section 3.2: 'The reduction is more sensitive to pit width'."""
    length = table["pit length"]
    width = table["pit width"]
    # going from the smallest to the largest case: +80 % length vs +200 % width
    d_len = length[0]["min_change"] - length[-1]["min_change"]
    d_wid = width[0]["min_change"] - width[-1]["min_change"]
    assert d_wid > 5 * d_len


def test_example_script_writes_figures_and_table(tmp_path, monkeypatch):
    script = Path(__file__).parents[2] / "examples" / "reference_faults.py"
    monkeypatch.setattr(sys, "argv", [str(script), str(tmp_path)])
    runpy.run_path(str(script), run_name="__main__")
    for name in ("crack_depth.png", "pit_length.png", "pit_width.png"):
        assert (tmp_path / name).stat().st_size > 10000
    text = (tmp_path / "fault_table.md").read_text()
    assert text.count("\n| ") >= 10 and "crack 2 mm at 45 deg" in text
