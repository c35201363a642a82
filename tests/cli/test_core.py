"""The command line's own behaviour: help, usage errors and missing optional dependencies."""

from __future__ import annotations

import subprocess
import sys

import pytest

from gearvib.errors import GearvibError, ParameterError


def test_no_arguments_shows_help(cli):
    code, out, _ = cli()
    assert code == 0 and "stiffness" in out and "simulate" in out and "analyze" in out


def test_unknown_option_is_one_line(cli):
    code, _, err = cli("stiffness", "--bogus")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--bogus" in err


def test_missing_optional_dependency_names_the_extra(tmp_path, cli, monkeypatch):
    monkeypatch.setitem(sys.modules, "zarr", None)  # as if the data extra were not installed
    code, _, err = cli(
        "simulate",
        "--duration",
        "0.05s",
        "--format",
        "zarr",
        "--no-plot",
        "--out",
        str(tmp_path),
    )
    assert code == 2
    line = err.strip()
    assert len(line.splitlines()) == 1 and "gearvib[data]" in line and "Traceback" not in err


#: A function each command calls, to make fail: (command and its arguments, the function).
COMMAND_INTERNALS = [
    (("stiffness", "--no-plot"), "gearvib.stiffness.mesh_stiffness"),
    (("simulate", "--no-plot"), "gearvib.cli.simulate._settings"),
    (("analyze", "--no-plot"), "gearvib.signal.record.analyze_channels"),
]


def _raiser(exc):
    def boom(*args, **kwargs):
        raise exc

    return boom


@pytest.mark.parametrize(("args", "target"), COMMAND_INTERNALS)
@pytest.mark.parametrize("error", [ValueError, TypeError, IndexError])
def test_a_bug_propagates(tmp_path, cli, monkeypatch, args, target, error):
    """A plain ValueError (or TypeError ...) from inside a command is a bug, not a user error:
    it is not turned into a one-line message."""
    monkeypatch.setattr(target, _raiser(error("boom")))
    with pytest.raises(error, match="boom"):
        cli(*args, "--out", tmp_path)


@pytest.mark.parametrize(("args", "target"), COMMAND_INTERNALS)
@pytest.mark.parametrize(
    "error",
    [
        ParameterError("--teeth", 0, "an integer >= 5"),
        GearvibError("a gearvib error"),
        FileNotFoundError(2, "No such file or directory", "rig.csv"),
        NotADirectoryError(20, "Not a directory", "out/x"),
        PermissionError(13, "Permission denied", "out"),
    ],
    ids=lambda e: type(e).__name__,
)
def test_a_user_error_is_one_line(tmp_path, cli, monkeypatch, args, target, error):
    monkeypatch.setattr(target, _raiser(error))
    code, _, err = cli(*args, "--out", tmp_path)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0] == f"gearvib: error: {error}", err


def test_an_interrupt_exits_with_130(tmp_path, cli, monkeypatch):
    monkeypatch.setattr("gearvib.stiffness.mesh_stiffness", _raiser(KeyboardInterrupt()))
    code, _, err = cli("stiffness", "--no-plot", "--out", tmp_path)
    assert code == 130 and "interrupted" in err


def test_a_missing_part_of_a_required_dependency_is_a_bug(tmp_path, cli, monkeypatch):
    missing = ModuleNotFoundError("No module named 'scipy.nosuch'", name="scipy.nosuch")
    monkeypatch.setattr("gearvib.stiffness.mesh_stiffness", _raiser(missing))
    with pytest.raises(ModuleNotFoundError):
        cli("stiffness", "--no-plot", "--out", tmp_path)


def test_the_console_script_shows_a_bugs_traceback(tmp_path):
    """Run as ``python -m gearvib``: a bug prints its traceback and exits with status 1, a
    ParameterError prints one line and exits with status 2."""
    script = (
        "import sys, runpy, gearvib.stiffness as s\n"
        "from gearvib.errors import ParameterError\n"
        "def boom(*a, **k):\n"
        "    raise {error}\n"
        "s.mesh_stiffness = boom\n"
        "sys.argv = ['gearvib', 'stiffness', '--no-plot', '--out', sys.argv[1]]\n"
        "runpy.run_module('gearvib', run_name='__main__')\n"
    )
    bug = subprocess.run(
        [sys.executable, "-c", script.format(error="ValueError('boom')"), str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert bug.returncode == 1
    assert "Traceback (most recent call last)" in bug.stderr
    assert bug.stderr.strip().splitlines()[-1] == "ValueError: boom"
    user = subprocess.run(
        [
            sys.executable,
            "-c",
            script.format(error="ParameterError('--teeth', 0, 'an integer >= 5')"),
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
    )
    assert user.returncode == 2
    assert user.stderr.strip() == (
        "gearvib: error: --teeth = 0 is not allowed: expected an integer >= 5"
    )
