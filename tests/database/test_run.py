"""Running a database: the same arrays whatever the workers, resumable, failures recorded."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import gearvib.database as gdb
from gearvib.database import store
from gearvib.errors import ParameterError


def _arrays(folder):
    ds = gdb.open(folder)
    return ds["signals"].values, ds["case"].values


def _indicators(folder):
    df = store._table(Path(folder))
    return (
        df.drop(columns=["wall_time", "cpu_time", "pid"]).sort_values("case").reset_index(drop=True)
    )


def test_a_case_is_simulated_measured_and_labelled(small_db, small_spec):
    ds = gdb.open(small_db)
    assert ds["signals"].dims == ("case", "channel", "sample")
    assert ds["signals"].shape == (4, 2, 5120)
    assert list(ds["channel"].values) == ["acc_pinion_y", "acc_gear_x"]
    assert ds["time"].values[1] == pytest.approx(1 / 25600)
    assert list(ds["fault_type"].values) == ["healthy", "crack", "crack", "pitting"]
    x = ds["signals"].values
    assert np.all(np.isfinite(x)) and np.all(x.std(axis=2) > 0)
    # the stored signal is the case's measured channel (float32): rerun case 2 here
    spec_json = small_spec.to_json()
    from gearvib.database.runner import _simulate_case

    sig, _ = _simulate_case(small_spec, spec_json, small_spec.cases()[2])
    np.testing.assert_array_equal(x[2, 0], sig.data[:, 0].astype(np.float32))
    # the indicators are in the table and as coordinates
    df = store._table(Path(small_db))
    assert (df["status"] == "ok").all()
    # each case's time: its thread's CPU time within its wall time (the commit is in neither)
    assert (df["cpu_time"] > 0).all() and (df["cpu_time"] <= df["wall_time"] + 2e-3).all()
    assert df["acc_pinion_y.raw_rms"].to_numpy() == pytest.approx(
        np.sqrt(np.mean(x[:, 0].astype(float) ** 2, axis=1)), rel=1e-5
    )
    assert float(ds["acc_pinion_y.FM4"][0]) > 0
    manifest = json.loads((small_db / "manifest.json").read_text())
    assert manifest["spec_key"] == small_spec.key and manifest["gearvib_version"]


def test_two_workers_give_the_same_arrays_as_one(small_db, small_spec, tmp_path):
    out = tmp_path / "two"
    summary = gdb.run(small_spec, out, workers=2)
    assert summary["ran"] == 4 and summary["failed"] == 0
    a, ca = _arrays(small_db)
    b, cb = _arrays(out)
    np.testing.assert_array_equal(ca, cb)
    np.testing.assert_array_equal(a, b)
    i, j = _indicators(small_db), _indicators(out)
    assert i.equals(j)


def test_a_rerun_repeats_no_finished_case(small_spec, small_db, tmp_path):
    out = tmp_path / "resumed"
    first = gdb.run(small_spec, out, workers=1, max_cases=2)
    assert first["ran"] == 2
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "cases").glob("*.json")}
    second = gdb.run(small_spec, out, workers=1)
    assert second["done"] == 2 and second["ran"] == 2
    for name, t in stamps.items():  # the finished cases were not written again
        assert (out / "cases" / name).stat().st_mtime_ns == t
    third = gdb.run(small_spec, out, workers=1)
    assert third["ran"] == 0
    np.testing.assert_array_equal(_arrays(out)[0], _arrays(small_db)[0])


def test_a_folder_of_another_spec_is_refused(small_db, small_tables):
    other = gdb.parse_spec({**small_tables, "seed": 8})
    with pytest.raises(ParameterError, match="another spec"):
        gdb.run(other, small_db, workers=1)


def test_a_failed_case_is_recorded_and_the_others_go_on(small_spec, tmp_path, monkeypatch):
    from gearvib.database import runner as run_module

    real = run_module._simulate_case

    def flaky(spec, spec_json, case):
        if case.index == 1:
            raise RuntimeError("the solver gave up\nsecond line")
        return real(spec, spec_json, case)

    monkeypatch.setattr(run_module, "_simulate_case", flaky)
    out = tmp_path / "flaky"
    summary = gdb.run(small_spec, out, workers=1)
    assert summary["ran"] == 4 and summary["failed"] == 1
    df = store._table(out)
    bad = df[df["status"] != "ok"]
    assert list(bad["case"]) == [1]
    assert bad["error"].iloc[0] == "RuntimeError: the solver gave up"
    assert len(gdb.open(out)["case"]) == 3  # only the good ones
    assert len(gdb.open(out, failed=True)["case"]) == 4
    # a rerun leaves it, --retry-failed runs it again
    monkeypatch.setattr(run_module, "_simulate_case", real)
    assert gdb.run(small_spec, out, workers=1)["ran"] == 0
    again = gdb.run(small_spec, out, workers=1, retry_failed=True)
    assert again["ran"] == 1 and again["failed"] == 0
    assert len(gdb.open(out)["case"]) == 4


@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGINT], ids=["SIGKILL", "Ctrl-C"])
def test_a_killed_run_resumes_with_every_case_once_and_identical(tmp_path, small_tables, how):
    """SIGKILL (or Ctrl-C's SIGINT) to the whole run, driver and workers, mid-sweep; then the
    same command again."""
    spec = {**small_tables, "name": "kill", "sampling": {"repeats": 4}}
    spec["operating"] = {**small_tables["operating"], "grade": [6]}  # errors on both gears: stepped
    path = tmp_path / "kill.toml"
    path.write_text(_toml(spec))
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "gearvib", "database", "run", str(path), "--out", str(out),
           "--workers", "2"]  # fmt: skip
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen(
        cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env
    )
    n_total = 16
    deadline = time.monotonic() + 240
    killed_at = None
    while time.monotonic() < deadline and proc.poll() is None:
        n = len(list((out / "cases").glob("*.json"))) if (out / "cases").is_dir() else 0
        if n >= 2:
            os.killpg(proc.pid, how)
            killed_at = n
            break
        time.sleep(0.01)
    proc.wait(timeout=60)
    err = proc.stderr.read().decode()
    assert killed_at is not None, err[-2000:]
    if how == signal.SIGINT:  # one line saying what is kept, and the interrupted status
        assert proc.returncode == 130, err[-2000:]
        assert "run the same command again to resume" in err and "Traceback" not in err
    time.sleep(0.5)  # nothing is left running that writes
    after_kill = sorted((out / "cases").glob("*.json"))
    assert 2 <= len(after_kill) < n_total
    # what was committed before the kill is whole: compare it with an uninterrupted run
    ref = tmp_path / "reference"
    gdb.run(gdb.load_spec(path), ref, workers=1)
    ref_x = gdb.open(ref)["signals"].values
    partial = gdb.open(out)
    np.testing.assert_array_equal(partial["signals"].values, ref_x[partial["case"].values])
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    assert f"{len(after_kill)} already done" in done.stdout
    recs = sorted(int(p.stem) for p in (out / "cases").glob("*.json"))
    assert recs == list(range(n_total))
    np.testing.assert_array_equal(gdb.open(out)["signals"].values, ref_x)
    assert _indicators(out).equals(_indicators(ref))
    shutil.rmtree(ref)


def _toml(d: dict, prefix: str = "") -> str:
    lines, tables, arrays = [], [], []
    for k, v in d.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            arrays.append((k, v))
        else:
            lines.append(f"{k} = {json.dumps(v)}")
    out = "\n".join(lines) + "\n"
    for k, v in tables:
        out += f"[{prefix}{k}]\n" + _toml(v)
    for k, items in arrays:
        for item in items:
            out += f"[[{prefix}{k}]]\n" + _toml(item)
    return out


def test_a_case_that_kills_its_process_is_recorded_and_the_run_goes_on(
    small_spec, small_db, tmp_path, monkeypatch
):
    """A worker that dies (out of memory, a crash) breaks the pool; the run restarts it, runs
    the cases it held again one at a time and commits the one that kills it as failed."""
    from gearvib.database import runner as run_module

    real = run_module._simulate_case

    def deadly(spec, spec_json, case):
        if case.index == 1:
            os._exit(3)
        return real(spec, spec_json, case)

    monkeypatch.setattr(run_module, "_simulate_case", deadly)  # the forked workers inherit it
    out = tmp_path / "deadly"
    summary = gdb.run(small_spec, out, workers=2)
    assert summary["failed"] == 1 and summary["ran"] == 4
    _only_this_case_died(out, small_db, 1)


def _only_this_case_died(out, ref, case: int) -> None:
    """Case ``case`` of ``out`` is committed as WorkerDied; the others equal ``ref``'s."""
    df = store._table(out)
    assert list(df.loc[df["status"] != "ok", "case"]) == [case]
    assert df.loc[df["case"] == case, "error"].iloc[0].startswith("WorkerDied")
    ok, good = gdb.open(out), gdb.open(ref)
    np.testing.assert_array_equal(ok["signals"].values, good["signals"].values[ok["case"].values])


def _deadly(monkeypatch, log, kill: int, fail=()):
    """Cases that log their start (from every process) to ``log``; case ``kill`` ends its
    process and the cases ``fail`` raise. The forked workers inherit the patch."""
    from gearvib.database import runner as run_module

    real = getattr(run_module._simulate_case, "real", run_module._simulate_case)

    def case_(spec_, spec_json, case):
        with open(log, "a") as f:
            f.write(f"{case.index}\n")
        if case.index == kill:
            os._exit(3)
        if case.index in fail:
            raise RuntimeError("transient")
        return real(spec_, spec_json, case)

    case_.real = real  # a second patch wraps the real one, not the first patch
    monkeypatch.setattr(run_module, "_simulate_case", case_)


def _started(log) -> list[int]:
    return [int(v) for v in log.read_text().split()]


def test_a_task_of_several_cases_whose_process_dies_keeps_those_it_committed(
    sixteen, tmp_path, monkeypatch
):
    """A pool task runs several cases; when one kills its process, the cases the task had
    committed are kept (not run again), the rest of the task runs again one case at a time,
    and every case is reported once."""
    from gearvib.database import runner as run_module

    spec, ref = sixteen
    ran = []
    log = tmp_path / "started.txt"
    _deadly(monkeypatch, log, kill=5)
    # the first four tasks (two per worker) take a case each, the next three consecutive cases
    # (12 left for 2 workers): 4..6 is one task, whose process commits case 4 and dies in case 5
    monkeypatch.setattr(run_module, "TASK_SECONDS", 1e9)
    monkeypatch.setattr(run_module, "MAX_CASES_PER_TASK", 3)
    out = tmp_path / "deadly"
    summary = gdb.run(spec, out, workers=2, progress=lambda r: ran.append(r["labels"]["case"]))
    assert sorted(ran) == list(range(16))  # each case reported exactly once
    started = _started(log)
    assert started.count(4) == 1  # committed before its task's process died: not run again
    assert started.count(5) == 2  # in its task, then alone
    assert started.count(6) == 1  # not started in the task: run once, later
    assert summary["ran"] == 16 and summary["failed"] == 1
    _only_this_case_died(out, ref, 5)


def test_a_retried_case_is_not_taken_for_its_old_failed_record(sixteen, tmp_path, monkeypatch):
    """``retry_failed``: when the pool breaks, a failed case's record from before the run is
    not its new commit; the case runs again and the one that kills its process is the failed
    one."""
    from gearvib.database import runner as run_module

    spec, ref = sixteen
    out = tmp_path / "retried"
    _deadly(monkeypatch, tmp_path / "first.txt", kill=-1, fail=range(4, 16))
    first = gdb.run(spec, out, workers=1)
    assert first["failed"] == 12
    log = tmp_path / "started.txt"
    _deadly(monkeypatch, log, kill=9)
    # the retried cases 4..15: four tasks of one case, then 8..9 (8 left for 2 workers): its
    # process commits case 8 and dies in case 9, whose old failed record is still there
    monkeypatch.setattr(run_module, "TASK_SECONDS", 1e9)
    monkeypatch.setattr(run_module, "MAX_CASES_PER_TASK", 3)
    ran = []
    again = gdb.run(spec, out, workers=2, retry_failed=True,
                    progress=lambda r: ran.append(r["labels"]["case"]))  # fmt: skip
    assert sorted(ran) == list(range(4, 16)) and again["ran"] == 12
    assert _started(log).count(8) == 1 and _started(log).count(9) == 2
    assert again["failed"] == 1
    _only_this_case_died(out, ref, 9)


def test_a_pool_that_breaks_while_the_driver_is_busy_loses_no_case(sixteen, tmp_path, monkeypatch):
    """A worker dies while the driver is in a slow progress callback: the next submit finds
    the pool broken; the task it was submitting runs on the next pool."""
    import time as time_

    spec, ref = sixteen
    _deadly(monkeypatch, tmp_path / "started.txt", kill=2)
    ran = []

    def slow(record):
        if not ran:
            time_.sleep(1.0)  # case 2 (submitted at the start) kills its process meanwhile
        ran.append(record["labels"]["case"])

    out = tmp_path / "busy"
    summary = gdb.run(spec, out, workers=2, progress=slow)
    assert sorted(ran) == list(range(16)) and summary["ran"] == 16
    assert summary["failed"] == 1
    _only_this_case_died(out, ref, 2)


def test_gear_faults_missing_teeth_lhs_and_a_tacho(tmp_path):
    spec = gdb.parse_spec(
        {
            "record": {"duration": "0.2s", "fs": "25600Hz", "points_per_mesh": 16},
            "sampling": {"method": "lhs", "samples": 2},
            "operating": {"speed": "1500rpm..1800rpm"},
            "measurement": {"sensors": ["gear-y"], "tacho": "once"},
            "analysis": {"shafts": ["pinion"]},
            "faults": [
                {"type": "healthy"},
                {"type": "crack", "range": ["1mm", "2mm"], "gear": "gear", "tooth": 3},
                {"type": "missing", "tooth": 5},
            ],
        }
    )
    out = tmp_path / "mixed"
    summary = gdb.run(spec, out, workers=1)
    assert summary["failed"] == 0 and summary["ran"] == 6
    ds = gdb.open(out)
    assert list(ds["channel"].values) == ["acc_gear_y", "tacho"]
    tacho = ds["signals"].sel(channel="tacho").values
    assert tacho.max() == pytest.approx(5.0, abs=0.01) and tacho.min() == pytest.approx(
        0.0, abs=0.01
    )
    assert list(ds["fault_gear"].values) == ["", "", "gear", "gear", "pinion", "pinion"]
    assert list(ds["fault_tooth"].values[2:]) == [3, 3, 5, 5]
    t = gdb.table3(out)
    assert np.isfinite(t["rms_increase_pct"]).all()  # a healthy case at every operating point
