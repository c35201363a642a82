"""``gearvib database``: run, summary (--table3, --failed), export, cases; one-line errors."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("zarr")

SPEC = """name = "cli"
seed = 2
[record]
duration = "0.2s"
fs = "25600Hz"
points_per_mesh = 32
[[faults]]
type = "healthy"
[[faults]]
type = "crack"
values = ["1mm", "2mm"]
"""


@pytest.fixture
def spec_file(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text(SPEC)
    return p


def test_run_summary_and_export(cli, spec_file, tmp_path):
    out = tmp_path / "db"
    code, stdout, stderr = cli("database", "run", spec_file, "--out", out, "--workers", "1")
    assert code == 0, stderr
    assert "3 cases, 0 already done, 3 run (0 failed)" in stdout
    code, stdout, _ = cli("database", "run", spec_file, "--out", out, "--workers", "1")
    assert code == 0 and "3 already done, 0 run" in stdout
    code, stdout, _ = cli("database", "summary", out)
    assert code == 0
    lines = stdout.splitlines()
    assert lines[0].split()[:4] == ["fault", "severity", "cases", "failed"]
    assert [ln.split()[0] for ln in lines[2:]] == ["healthy", "crack", "crack"]
    code, stdout, _ = cli("database", "summary", out, "--table3")
    assert code == 0 and "RMS incr. %" in stdout and "(study)" in stdout
    code, stdout, _ = cli("database", "summary", out, "--table3", "--json")
    rows = json.loads(stdout)
    assert [r["severity"] for r in rows] == ["-", "1 mm", "2 mm"]
    assert rows[2]["sideband_db"] > rows[1]["sideband_db"]
    code, stdout, _ = cli("database", "export", out, tmp_path / "db.nc")
    assert code == 0 and (tmp_path / "db.nc").stat().st_size > 0
    code, stdout, _ = cli("database", "cases", spec_file, "--json")
    assert code == 0 and len(json.loads(stdout)) == 3


@pytest.mark.parametrize(
    "text, name",
    [
        ('[[faults]]\ntype = "scuffing"\n', "faults[0].type"),
        ('[[faults]]\ntype = "crack"\nvalues = ["9mm"]\n', "faults[0].values[0]"),
        ('[operating]\nspeeds = ["1800rpm"]\n', "key operating.speeds"),
    ],
)
def test_a_wrong_spec_fails_before_any_case_runs(cli, tmp_path, text, name):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    out = tmp_path / "never"
    code, stdout, stderr = cli("database", "run", spec, "--out", out)
    assert code == 2
    assert stderr.count("\n") == 1 and name in stderr and "Traceback" not in stderr
    assert not out.exists()


def test_errors_of_the_folders(cli, spec_file, tmp_path):
    code, _, stderr = cli("database", "summary", tmp_path)
    assert code == 2 and "a gearvib database folder" in stderr
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "other.txt").write_text("x")
    code, _, stderr = cli("database", "run", spec_file, "--out", tmp_path / "full")
    assert code == 2 and "a new or empty folder" in stderr


def test_a_wrong_worker_count_is_named(cli, spec_file, tmp_path):
    code, _, stderr = cli("database", "run", spec_file, "--out", tmp_path / "w", "--workers", "0")
    assert code == 2 and "--workers = 0" in stderr and "[1, 4096]" in stderr
    assert not (tmp_path / "w").exists()
