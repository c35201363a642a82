"""Bad and hostile input, as a user meets it: each case checks the exit status, that the error is
one line naming the parameter or file, that no traceback and no NaN reaches the output, and that
nothing is left behind. Grow it with every bug found."""

from __future__ import annotations

import errno
import json
import math
import re

import numpy as np
import pytest

import gearvib as gv
from gearvib.cli import _output

NAN = re.compile(r"\bnan\b", re.IGNORECASE)


def _strict_json(text: str):
    """Parse JSON that may not hold NaN or infinities (Python's json would accept them)."""

    def refuse(name):
        raise AssertionError(f"{name} in JSON output")

    return json.loads(text, parse_constant=refuse)


def _one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _leftovers(folder):
    return sorted(
        p.name for p in folder.rglob("*") if ".part" in p.name or p.name.endswith(".probe")
    )


# -- the command line's first run ---------------------------------------------------------------


def test_version_and_short_help(cli):
    code, out, err = cli("--version")
    assert code == 0 and out.strip() == f"gearvib {gv.__version__}" and not err
    code, out, _ = cli("-h")
    assert code == 0 and "Usage" in out and "simulate" in out
    code, out, _ = cli("simulate", "-h")
    assert code == 0 and "--channel" in out


# -- the output location, checked before any work -------------------------------------------------


def _no_work(monkeypatch):
    """Make the simulation and the mesh stiffness fail loudly if they are reached."""

    def too_late(*args, **kwargs):
        raise AssertionError("computed before the output folder was checked")

    import gearvib.dynamics
    import gearvib.signal.analysis
    import gearvib.stiffness

    monkeypatch.setattr(gearvib.dynamics, "simulate", too_late)
    monkeypatch.setattr(gearvib.stiffness, "mesh_stiffness", too_late)
    monkeypatch.setattr(gearvib.signal.analysis, "analyze_signal", too_late)


@pytest.mark.parametrize("command", ["simulate", "stiffness", "analyze"])
@pytest.mark.parametrize("where", ["a_file", "a_file/sub"])
def test_an_output_folder_that_cannot_be_made_fails_before_the_work(
    tmp_path, cli, monkeypatch, command, where
):
    (tmp_path / "a_file").write_text("not a folder")
    _no_work(monkeypatch)
    code, out, err = cli(command, "-o", tmp_path / where)
    assert code == 2
    line = _one_line(err)
    assert "--out" in line and where in line and "expected a folder" in line


def test_an_unwritable_output_folder_is_one_line(tmp_path, cli, monkeypatch):
    _no_work(monkeypatch)

    def denied(self, data):
        raise PermissionError(errno.EACCES, "Permission denied", str(self))

    monkeypatch.setattr(type(tmp_path), "write_bytes", denied)
    code, _, err = cli("stiffness", "-o", tmp_path / "out")
    assert code == 2
    assert "--out" in _one_line(err) and "Permission denied" in err


@pytest.mark.parametrize(
    "args",
    [
        ("database", "run", "reference-table3", "--out", "{where}"),
        ("demo", "--out", "{where}"),
        ("report", "{results}", "-o", "{where}/r.html"),
    ],
    ids=["database run", "demo", "report"],
)
@pytest.mark.parametrize("where", ["a_file", "a_file/sub"])
def test_the_new_commands_name_an_output_that_cannot_be_made(tmp_path, cli, args, where):
    (tmp_path / "a_file").write_text("not a folder")
    results = tmp_path / "response.nc"
    results.write_bytes(b"")
    if args[0] == "report" and where == "a_file":
        where = "a_file/sub"  # a_file/r.html: its folder is a file
    argv = [a.format(where=tmp_path / where, results=results) for a in args]
    code, _, err = cli(*argv)
    assert code == 2
    line = _one_line(err)
    assert ("--out" in line or "--output" in line) and "expected a folder" in line, line
    assert _leftovers(tmp_path) == []


# -- files are whole or absent --------------------------------------------------------------------


def test_a_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "result.csv"
    for error in (OSError(errno.EIO, "I/O error"), KeyboardInterrupt()):

        def half_written(tmp, error=error):
            tmp.write_text("half")
            raise error

        with pytest.raises(type(error)):
            _output.write(target, half_written)
        assert not target.exists() and _leftovers(tmp_path) == []
    # a whole write replaces the file in one rename
    _output.write(target, lambda tmp: tmp.write_text("whole"))
    assert target.read_text() == "whole" and _leftovers(tmp_path) == []


def test_a_full_disk_is_one_line_and_leaves_no_part_file(tmp_path, cli, monkeypatch):
    from pathlib import Path

    real = Path.write_bytes

    def full(self, data):
        if ".part" not in self.name:
            return real(self, data)
        real(self, data[:100])  # as far as the disk went
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", full)
    code, _, err = cli("simulate", "--duration", "0.04s", "--no-plot", "-o", tmp_path)
    assert code == 2
    line = _one_line(err)
    assert "no space left" in line and "response.nc" in line
    assert _leftovers(tmp_path) == [] and not (tmp_path / "response.nc").exists()


def test_a_real_file_size_limit_is_one_line_and_no_crash(tmp_path):
    """``ulimit -f`` as a stand-in for a full disk: the HDF5 library used to print its error
    and crash the process (segmentation fault) at exit, leaving the partial file."""
    import os
    import resource
    import subprocess
    import sys

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (50_000, 50_000))

    args = [sys.executable, "-m", "gearvib", "simulate", "--duration", "0.2s", "--no-plot"]
    out = subprocess.run(
        [*args, "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        preexec_fn=limit,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert out.returncode == 2, (out.returncode, out.stderr[-500:])
    assert "no space left" in _one_line(out.stderr)
    assert list((tmp_path / "out").iterdir()) == []


def test_a_bad_second_file_writes_no_figure_of_the_first(tmp_path, cli):
    t = np.arange(25600) / 25600.0
    good = tmp_path / "good.csv"
    gv.io.write_csv(good, gv.Signal(np.sin(2 * np.pi * 690 * t), 25600.0, ("acc",)))
    bad = tmp_path / "bad.csv"
    bad.write_text("# fs = 25600\nacc\n1.0\nnot a number\n")
    out = tmp_path / "out"
    code, stdout, err = cli("analyze", good, bad, "--teeth", "23", "--shaft-hz", "30", "-o", out)
    assert code == 2 and "bad.csv" in _one_line(err)
    assert not list(out.glob("*.png")) and _leftovers(out) == []


# -- no NaN in any output -------------------------------------------------------------------------


def test_simulate_json_has_no_nan_and_names_what_is_undefined(tmp_path, cli):
    code, out, _ = cli(
        "simulate", "--torque", "0", "--duration", "0.04s", "--no-plot", "--json", "-o", tmp_path
    )
    assert code == 0
    summary = _strict_json(out)
    assert summary["kurtosis"] is None
    assert "kurtosis" in summary["undefined"]
    code, text, _ = cli(
        "simulate", "--torque", "0", "--duration", "0.04s", "--no-plot", "-o", tmp_path
    )
    assert code == 0 and not NAN.search(text) and "undefined" in text


def test_analyze_json_has_no_nan_and_names_what_is_undefined(tmp_path, cli):
    code, out, _ = cli("analyze", "--teeth", "1", "--json", "--no-plot", "-o", tmp_path)
    assert code == 0
    summary = _strict_json(out)
    nulls = [k for k, v in summary["indicators"].items() if v is None]
    assert nulls, "the 1-tooth case leaves the mesh-based indicators undefined"
    assert all(f"indicators.{k}" in summary["undefined"] for k in nulls)
    code, text, _ = cli("analyze", "--teeth", "1", "--no-plot", "-o", tmp_path)
    assert code == 0 and not NAN.search(text)


def test_json_text_is_strict_and_keeps_finite_values():
    payload = {"a": 1.5, "b": math.nan, "c": [1.0, math.inf], "d": {"e": np.float64("nan")}}
    payload["f"] = np.float32("nan")
    payload["g"] = np.float32(2.5)
    data = _strict_json(_output.json_text(payload))
    assert data["a"] == 1.5 and data["b"] is None and data["c"] == [1.0, None]
    assert data["g"] == 2.5 and data["f"] is None
    assert set(data["undefined"]) == {"b", "c[1]", "d.e", "f"}
    many = _strict_json(_output.json_text([payload, {"x": 2.0}]))
    assert many[1] == {"x": 2.0, "undefined": {}}


# -- the API: wrong types, impossible requests, errors in the user's terms ------------------------


def _error(call) -> str:
    with pytest.raises(gv.ParameterError) as info:
        call()
    return str(info.value)


def test_mesh_stiffness_refuses_what_is_not_a_pair(pair):
    assert _error(lambda: gv.mesh_stiffness("pair")).startswith("pair = 'str'")
    assert "sequence of faults" in _error(lambda: gv.mesh_stiffness(pair, faults=3))


def test_one_fault_need_not_be_in_a_list(pair):
    crack = gv.RootCrack(depth=1e-3)
    one = gv.mesh_stiffness(pair, faults=crack, points_per_mesh=16)
    listed = gv.mesh_stiffness(pair, faults=[crack], points_per_mesh=16)
    assert np.array_equal(one.stiffness, listed.stiffness) and one.faults == (crack,)


def test_faults_that_leave_no_tooth_in_contact_are_refused(pair):
    every = [gv.MissingTooth(tooth=i) for i in range(pair.pinion.teeth)]
    message = _error(lambda: gv.mesh_stiffness(pair, faults=every, points_per_mesh=16))
    assert message.startswith("faults = '23 faults'") and "no tooth ever carries load" in message


@pytest.mark.parametrize(
    ("kwargs", "hint"),
    [({"module": 2.0}, "2 mm is 0.002"), ({"module": 2e-3, "pressure_angle": 20}, "20 deg is")],
)
def test_a_value_given_in_the_shown_unit_gets_an_si_hint(kwargs, hint):
    message = _error(lambda: gv.Gear(teeth=23, **kwargs))
    assert "a bare number is in SI units" in message and hint in message


def test_a_value_out_of_range_in_si_gets_no_hint():
    assert "SI units" not in _error(lambda: gv.Gear(teeth=23, module=1e3))


def test_a_huge_resampling_is_refused_up_front_with_the_memory_it_needs():
    x = np.random.default_rng(0).standard_normal(51200)
    message = _error(
        lambda: gv.time_synchronous_average(x, 51200.0, shaft_hz=30.0, points_per_rev=10**8)
    )
    assert message.startswith("points_per_rev = 100000000") and "GiB" in message


def test_mesh_order_of_a_constant_signal_is_refused():
    assert _error(
        lambda: gv.signal.estimate_mesh_order(np.zeros(51200), 51200.0, 690.0)
    ).startswith("x = 'a constant signal'")


def test_too_many_teeth_names_teeth(cli, tmp_path):
    code, _, err = cli("analyze", "--teeth", "100000", "--no-plot", "-o", tmp_path)
    assert code == 2 and _one_line(err).startswith("gearvib: error: --teeth = 100000")


def test_a_record_too_short_for_the_speed_says_so(tmp_path, cli):
    t = np.arange(50) / 25600.0
    path = tmp_path / "short.csv"
    gv.io.write_csv(path, gv.Signal(np.sin(2 * np.pi * 690 * t), 25600.0, ("acc",)))
    code, _, err = cli("analyze", path, "--teeth", "23", "--no-plot", "-o", tmp_path)
    line = _one_line(err)
    assert code == 2 and "signal = '50 samples" in line and "search_hz" not in line


def test_housing_quantities_take_units(tmp_path, cli):
    config = tmp_path / "pair.toml"
    config.write_text(
        '[simulation]\nduration = "0.04s"\n[simulation.housing]\nmass = "5kg"\n'
        'stiffness = "1e8N/m"\n'
    )
    code, out, err = cli("simulate", "--config", config, "--no-plot", "--json", "-o", tmp_path)
    assert code == 0, err
    assert _strict_json(out)["rms"] > 0
    config.write_text('[simulation.housing]\nmass = "5m"\n')
    code, _, err = cli("simulate", "--config", config, "--no-plot", "-o", tmp_path)
    assert code == 2 and "housing.mass" in _one_line(err)


def test_kernels_import_when_no_cache_folder_can_be_written(tmp_path):
    """As in a container: numba finds no writable cache folder (its locators all refuse); the
    kernels are cached in a temporary folder with a note, and a simulation runs."""
    import subprocess
    import sys

    code = """
import warnings
import numba.core.caching as caching
for name in dir(caching):  # every locator but the one NUMBA_CACHE_DIR gives refuses
    cls = getattr(caching, name)
    if name.endswith("CacheLocator") and "UserProvided" not in name and name != "_CacheLocator":
        cls.from_function = classmethod(lambda cls, f, p: None)
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    from gearvib.dynamics import _kernels
    import gearvib as gv
    r = gv.simulate(duration=0.04, antialias=False)
notes = [str(w.message) for w in caught if "numba can write its cache" in str(w.message)]
print(_kernels.CACHE_FALLBACK is not None, len(notes), r.dte.size)
"""
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": ""}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["True", "1", "2048"]


@pytest.mark.parametrize(
    "command",
    ["", "stiffness", "simulate", "analyze", "demo", "report", "compare", "database",
     "database run", "database summary"],
)  # fmt: skip
def test_help_fits_80_columns_uncut_and_without_markup(command):
    import os
    import subprocess
    import sys

    env = {**os.environ, "COLUMNS": "80", "TERM": "xterm"}
    args = [sys.executable, "-m", "gearvib", *command.split(), "--help"]
    out = subprocess.run(args, capture_output=True, text=True, env=env, check=True).stdout
    assert "Usage" in out
    for line in out.splitlines():
        assert len(line) <= 80, line
    assert "…" not in out, "help text cut"
    for markup in ("``", ":func:", ":class:", ":mod:", ":meth:"):
        assert markup not in out, markup
    if command == "stiffness":
        # the fault syntax is shown whole
        assert "pitting:area_fraction=0.15" in out.replace("\n", "").replace("│", "").replace(
            " ", ""
        )


def test_json_and_csv_carry_units(tmp_path, cli):
    code, out, _ = cli(
        "simulate", "--duration", "0.04s", "--no-plot", "--csv", "--json", "-o", tmp_path
    )
    summary = _strict_json(out)
    assert code == 0 and summary["units"]["rms"] == "m" and summary["units"]["wall_time"] == "s"
    header = (tmp_path / "response.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time [s]" and "mesh_force [N]" in header and "acc_y_p [m/s^2]" in header
    back = gv.read_signal(tmp_path / "response.csv")
    assert back.units[back.index("mesh_force")] == "N"
    code, out, _ = cli("stiffness", "--json", "--no-plot", "-o", tmp_path)
    assert _strict_json(out)["units"]["mean_stiffness"] == "N/m"
    code, out, _ = cli("analyze", "--json", "--no-plot", "-o", tmp_path)
    units = _strict_json(out)["units"]
    assert units["fs"] == "Hz" and units["indicators.kurtosis"] == ""


def test_a_channel_that_is_no_tacho_is_named(tmp_path, cli):
    rng = np.random.default_rng(2)
    fs = 25600.0
    t = np.arange(int(2 * fs)) / fs
    x = np.sin(2 * np.pi * 690 * t) + 0.1 * rng.standard_normal(t.size)
    path = tmp_path / "two.csv"
    gv.io.write_csv(
        path, gv.Signal(np.column_stack([x, rng.standard_normal(t.size)]), fs, ("acc", "noise"))
    )
    code, _, err = cli(
        "analyze",
        path,
        "--teeth",
        "23",
        "--tacho",
        "noise",
        "--channel",
        "acc",
        "--no-plot",
        "-o",
        tmp_path,
    )
    line = _one_line(err)
    assert code == 2 and line.startswith("gearvib: error: --tacho = ") and "right channel" in line


def test_run_variances_are_named_as_given():
    x = np.random.default_rng(3).standard_normal(51200)
    message = _error(
        lambda: gv.analyze_signal(x, 51200.0, teeth=23, shaft_hz=30.0, residual_variances=[np.nan])
    )
    assert message.startswith("residual_variances[0] = nan")


def test_undefined_indicators_say_why():
    constant = gv.indicators(np.ones(51200), 51200.0, teeth=23, shaft_hz=30.0)
    assert math.isnan(constant["kurtosis"]) and constant["rms"] == 1.0
    assert "constant" in constant.undefined["kurtosis"]
    assert set(constant.undefined) == {k for k, v in constant.items() if not math.isfinite(v)}
    noise = gv.indicators(
        np.random.default_rng(0).standard_normal(51200), 51200.0, teeth=23, shaft_hz=30.0
    )
    assert noise.undefined == {} and all(math.isfinite(v) for v in noise.values())
    one = gv.analyze_signal(
        gv.signal.synthetic_gear_signal(fs=25600.0, duration=1.0, teeth=1, shaft_hz=30.0),
        25600.0,
        teeth=1,
        shaft_hz=30.0,
    )
    assert "difference signal is zero" in one.indicators.undefined["FM4"]
    assert one.summary()["undefined"]["indicators.FM4"] == one.indicators.undefined["FM4"]


def test_large_requests_are_refused_up_front_with_the_memory_they_need(pair, cli, tmp_path):
    message = _error(lambda: gv.simulate(pair, duration=3e4, fs=1e6))
    assert message.startswith("duration = 30000.0") and "GiB" in message
    message = _error(lambda: gv.mesh_stiffness(pair, points_per_mesh=100000, revolutions=100))
    assert message.startswith("points_per_mesh = 100000") and "GiB" in message
    code, _, err = cli("analyze", "--points-per-rev", "100000000", "--no-plot", "-o", tmp_path)
    assert code == 2 and _one_line(err).startswith("gearvib: error: --points-per-rev = 100000000")


@pytest.mark.parametrize("value", ["nan", "1kg", "-1mm"])
def test_a_bad_backlash_names_the_flag(cli, tmp_path, value):
    code, _, err = cli("simulate", "--backlash", value, "--no-plot", "-o", tmp_path)
    assert code == 2 and _one_line(err).startswith("gearvib: error: --backlash = ")


def test_an_unknown_housing_key_lists_the_keys(cli, tmp_path):
    config = tmp_path / "pair.toml"
    config.write_text("[simulation.housing]\nmas = 5\n")
    code, _, err = cli("simulate", "--config", config, "--no-plot", "-o", tmp_path)
    line = _one_line(err)
    assert code == 2 and "housing.mas" in line and "mass, stiffness, damping" in line


@pytest.mark.parametrize("value", [-1.0, 0.0, math.nan])
def test_a_bad_baseline_variance_is_refused(value):
    x = np.random.default_rng(5).standard_normal(51200)
    message = _error(
        lambda: gv.indicators(x, 51200.0, teeth=23, shaft_hz=30.0, baseline_variance=value)
    )
    assert message.startswith("baseline_variance = ")


def test_zarr_output_is_whole_or_absent(tmp_path, cli, monkeypatch):
    pytest.importorskip("zarr")
    code, _, err = cli(
        "simulate", "--duration", "0.04s", "--no-plot", "--format", "zarr", "-o", tmp_path
    )
    assert code == 0, err
    assert (tmp_path / "response.zarr").is_dir() and _leftovers(tmp_path) == []
    import xarray as xr

    def broken(self, store, *args, **kwargs):
        (store / "partial").mkdir(parents=True)
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_zarr", broken)
    code, _, err = cli(
        "simulate", "--duration", "0.04s", "--no-plot", "--format", "zarr", "-o", tmp_path
    )
    assert code == 2 and "no space left" in _one_line(err)
    assert _leftovers(tmp_path) == [] and (tmp_path / "response.zarr").is_dir()  # the old one kept


def test_a_step_too_small_is_refused_before_it_exhausts_the_memory(pair, healthy):
    for kw, name in (({"step_factor": 1e-9}, "step_factor"), ({"step": 1e-15}, "step")):
        message = _error(lambda kw=kw: gv.simulate(pair, mesh=healthy, duration=0.04, **kw))
        assert message.startswith(f"{name} = ") and "steps per mesh period" in message


def test_a_one_channel_csv_with_a_unit_reads_back(tmp_path):
    path = tmp_path / "one.csv"
    gv.io.write_csv(path, gv.Signal(np.arange(10.0), 100.0, ("acc",), ("m/s^2",)))
    back = gv.read_signal(path)
    assert back.channels == ("acc",) and back.units == ("m/s^2",) and back.n_samples == 10


def test_no_si_hint_when_the_user_typed_the_unit(cli, tmp_path):
    code, _, err = cli("stiffness", "--fault", "crack:depth=100mm", "--no-plot", "-o", tmp_path)
    line = _one_line(err)
    assert code == 2 and line.startswith("gearvib: error: --fault crack.depth") and "SI" not in line
    code, _, err = cli("stiffness", "--fault", "crack:depth=2", "--no-plot", "-o", tmp_path)
    assert code == 2 and "a bare number is in SI units: 2 mm is 0.002" in _one_line(err)


def test_simulate_and_indicators_refuse_wrong_types(pair):
    crack = gv.RootCrack(depth=1e-3)
    assert gv.simulate(pair, faults=crack, duration=0.04, points_per_mesh=16).dte.size == 2048
    assert _error(lambda: gv.simulate(pair, faults=5, duration=0.04)).startswith("faults = 5")
    assert _error(lambda: gv.simulate(pair, parameters="x")).startswith("parameters = 'str'")
    assert _error(lambda: gv.mesh_stiffness(pair, faults="crack")).startswith("faults = 'crack'")
    x = np.random.default_rng(6).standard_normal(51200)
    for kw, start in (
        ({"residual_variances": 1.0}, "residual_variances = 1.0"),
        ({"residual_variances": [math.nan]}, "residual_variances[0] = nan"),
        ({"pulse_times": "abc"}, "pulse_times = 'abc'"),
    ):
        args = {"shaft_hz": 30.0} if "pulse_times" not in kw else {}
        message = _error(lambda kw=kw, args=args: gv.indicators(x, 51200.0, teeth=23, **args, **kw))
        assert message.startswith(start), message


def test_flags_are_named_and_no_infinity_is_printed(tmp_path, cli):
    code, _, err = cli("stiffness", "--points-per-mesh", "3", "--no-plot", "-o", tmp_path)
    assert code == 2 and _one_line(err).startswith("gearvib: error: --points-per-mesh = 3")
    path = tmp_path / "zero.csv"
    gv.io.write_csv(path, gv.Signal(np.zeros(51200), 25600.0, ("acc",)))
    code, _, err = cli(
        "analyze", path, "--teeth", "23", "--tacho", "nope", "--no-plot", "-o", tmp_path
    )
    assert code == 2 and _one_line(err).startswith("gearvib: error: --tacho = 'nope'")
    code, text, _ = cli(
        "analyze", path, "--teeth", "23", "--shaft-hz", "30", "--fixed-speed", "--no-plot",
        "-o", tmp_path,
    )  # fmt: skip
    assert code == 0 and not NAN.search(text) and not re.search(r"\binf\b", text, re.IGNORECASE)
    assert "undefined: the time-synchronous average is constant" in text


def test_too_many_teeth_for_a_record_names_teeth(tmp_path, cli):
    fs = 25600.0
    t = np.arange(int(2 * fs)) / fs
    path = tmp_path / "m.csv"
    gv.io.write_csv(path, gv.Signal(np.sin(2 * np.pi * 690 * t), fs, ("acc",)))
    code, _, err = cli("analyze", path, "--teeth", "100000", "--no-plot", "-o", tmp_path)
    assert code == 2 and _one_line(err).startswith("gearvib: error: --teeth = 100000")


def test_a_step_must_be_a_number_and_oversample_an_integral_one(pair, healthy, cli, tmp_path):
    assert _error(lambda: gv.simulate(pair, mesh=healthy, duration=0.04, step="1e-6")).startswith(
        "step = '1e-6'"
    )
    code, _, _ = cli(
        "simulate", "--duration", "0.04s", "--oversample", "8.0", "--no-plot", "-o", tmp_path
    )
    assert code == 0
    code, _, err = cli(
        "simulate", "--duration", "0.04s", "--oversample", "8.5", "--no-plot", "-o", tmp_path
    )
    assert code == 2 and _one_line(err).startswith("gearvib: error: --oversample = '8.5'")


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (("stiffness", "--method", "bem"), "--method"),
        (("stiffness", "--foundation", "winkler"), "--foundation"),
        (("stiffness", "--method", "fe", "--foundation", "fe"), "--foundation"),
        (("simulate", "--foundation", "winkler"), "--foundation"),
        (("report", "--supports", "{tmp}/s.toml"), "--supports"),
        (("report", "--frf", "{tmp}/missing.nc"), "--frf"),
        (("report",), "RESULTS"),
    ],
    ids=["method", "foundation", "fe twice", "simulate foundation", "supports alone",
         "missing frf", "nothing to report"],
)  # fmt: skip
def test_the_fe_and_calibration_flags_name_themselves(cli, tmp_path, args, named):
    args = [a.format(tmp=tmp_path) for a in args]
    code, _, err = cli(*args, "-o", tmp_path / ("r.html" if args[0] == "report" else "out"))
    assert code == 2 and named in _one_line(err)
    assert _leftovers(tmp_path) == [] and not (tmp_path / "r.html").exists()


def test_a_crack_the_fe_model_cannot_mesh_is_one_line(cli, tmp_path):
    pytest.importorskip("skfem")
    pytest.importorskip("triangle")
    code, _, err = cli("stiffness", "--method", "fe", "--points-per-mesh", "8", "--no-plot",
                       "-f", "crack:depth=0.5mm,start=1", "-o", tmp_path)  # fmt: skip
    assert code == 2 and "crack.start" in _one_line(err)


def test_what_a_simulation_records_is_checked_and_named():
    """``outputs`` is checked before any work; a lean response names what it lacks."""
    message = _error(lambda: gv.simulate(duration=0.05, outputs="everything"))
    assert message.startswith("outputs = 'everything'") and "'all' or 'acceleration'" in message
    assert "\n" not in message
    lean = gv.simulate(duration=0.05, outputs="acceleration")
    message = _error(lambda: lean.channel("mesh_force"))
    assert message.startswith("channel = 'mesh_force'") and "outputs='all'" in message
    assert "\n" not in message


def test_a_model_that_would_settle_for_hours_is_refused_naming_its_decay(grounded):
    """A custom model with torsional springs to the ground and no damping on that motion: its
    slowest mode decays at 7e-5 1/s, so an automatic settle to 1e-6 would integrate 1.9e5 s.
    The run is refused at once, naming the decay and what to give instead; that advice works."""
    from gearvib.dynamics import simulate_model
    from gearvib.dynamics.steady import MAX_AUTO_SETTLE

    model = grounded
    rate = model.decay_rate()
    assert 0 < rate and math.log(1e6) / rate > MAX_AUTO_SETTLE
    message = _error(lambda: simulate_model(model, duration=0.04, start="static"))
    assert message.startswith("settle_tolerance = 1e-06") and "\n" not in message
    assert f"{rate:.3g} 1/s" in message and "give settle" in message
    # the tolerances it would reach within the limit: exp(-rate * limit) and above
    assert f"[{math.exp(-rate * MAX_AUTO_SETTLE):.3g}, 1)" in message
    r = simulate_model(model, duration=0.04, start="static", settle=0.05)
    assert r.settling_time >= 0.05 and np.all(np.isfinite(r.acceleration))


def test_a_mode_without_damping_is_refused_naming_the_damping_to_give():
    """No support damping leaves a bearing mode undamped (its decay rate is 0): a cracked
    pinion's run, which settles its fault's response, is refused at once."""
    message = _error(
        lambda: gv.simulate(duration=0.04, support_damping=0.0, faults=[gv.RootCrack(depth=1.5e-3)])
    )
    assert message.startswith("settle_tolerance = 1e-06") and "\n" not in message
    assert "does not decay" in message and "support_damping" in message
