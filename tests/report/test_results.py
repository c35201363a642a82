"""``gearvib report``: the report of a database and of a simulated response."""

from __future__ import annotations

import re

import pytest

pytest.importorskip("jinja2")
pytest.importorskip("zarr")

SPEC = """name = "report test"
[record]
duration = "0.2s"
fs = "25600Hz"
points_per_mesh = 16
[[faults]]
type = "healthy"
[[faults]]
type = "crack"
values = ["1mm", "2mm", "3mm"]
"""


def test_report_of_a_database_and_a_response(cli, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    code, _, err = cli("database", "run", spec, "--out", tmp_path / "db", "--workers", "1")
    assert code == 0, err
    code, _, err = cli("simulate", "--duration", "0.2", "-f", "crack:depth=2mm",
                       "--out", tmp_path / "sim")  # fmt: skip
    assert code == 0, err
    page = tmp_path / "r.html"
    code, out, err = cli("report", tmp_path / "db", tmp_path / "sim", "-o", page)
    assert code == 0, err
    html = page.read_text(encoding="utf-8")
    assert "<h2>Database: report test</h2>" in html and "<h2>Simulated response: sim</h2>" in html
    assert len(re.findall(r'src="data:image/png;base64,', html)) == 3
    # the trend table's crack rows: the sideband level grows with the depth
    rows = re.findall(
        r"<tr><td>crack</td><td>(\d) mm</td><td>1</td><td>[^<]+</td><td>[^<]+</td><td>([^<]+)</td>",
        html,
    )
    side = [float(v) for _, v in rows[:3]]
    assert len(side) == 3 and side[0] < side[1] < side[2], rows
    assert "&#34;name&#34;: &#34;report test&#34;" in html  # the spec, in the parameters


def test_report_names_what_it_cannot_read(cli, tmp_path):
    code, _, err = cli("report", tmp_path / "nothing", "-o", tmp_path / "r.html")
    assert code == 2 and "RESULTS" in err and err.count("\n") == 1
