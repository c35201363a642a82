"""``gearvib info``: format, channels, units, the rate and where it came from, skipped variables;
``--json``; a file without a rate listed as unknown; one-line errors."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np
import pytest
import scipy.io

import gearvib as gv

FS = 25600.0


@pytest.fixture
def daq_file(tmp_path):
    """A DAQ's MAT v5 file: ``Head_1`` (rate, names, units), a zero-filled ``Data1`` and then
    the real ``Data1`` (two variables of one name, written as two savemat outputs joined)."""
    x = np.random.default_rng(3).normal(size=(2048, 2))
    head = {
        "SampFreq": FS,
        "XInc": 1 / FS,
        "Name": np.array(["Input1(t)", "Input2(t)"], dtype=object),
        "Unit": np.array(["g", "g"], dtype=object),
    }
    blobs = []
    for variables in ({"Head_1": head, "Data1": np.zeros_like(x)}, {"Data1": x}):
        buf = io.BytesIO()
        scipy.io.savemat(buf, variables)
        blobs.append(buf.getvalue())
    path = tmp_path / "daq.mat"
    path.write_bytes(blobs[0] + blobs[1][128:])
    return path


@pytest.fixture
def norate_file(tmp_path):
    path = tmp_path / "norate.csv"
    np.savetxt(path, np.ones((100, 3)), delimiter=",", header="a,b,c", comments="")
    return path


def test_table_names_the_rate_its_origin_and_what_was_skipped(cli, daq_file):
    code, out, err = cli("info", daq_file)
    assert code == 0, err
    assert "MATLAB v5" in out
    assert "fs 25600 Hz (file: Head_1.SampFreq)" in out
    assert "2048 samples, duration 0.08 s" in out
    assert "Input1(t)  [g]" in out and "Input2(t)  [g]" in out
    assert "Data1 (1st of 2): all zeros; the 2nd is read" in out


def test_json_matches_the_reader(cli, daq_file):
    code, out, err = cli("info", daq_file, "--json")
    assert code == 0, err
    s = json.loads(out)
    sig = gv.read_signal(daq_file)
    assert s["format"] == "mat-v5" and s["fs"] == sig.fs == FS
    assert s["fs_source"] == "file" and s["fs_origin"] == "Head_1.SampFreq"
    assert s["channels"] == [{"name": "Input1(t)", "unit": "g"}, {"name": "Input2(t)", "unit": "g"}]
    assert s["n_samples"] == 2048 and s["duration_s"] == pytest.approx(2048 / FS)
    assert s["skipped"] == sig.metadata["skipped"]
    assert s["units"]["fs"] == "Hz" and s["undefined"] == {}


def test_a_file_without_a_rate_is_listed_with_the_rate_unknown(cli, norate_file, daq_file):
    code, out, err = cli("info", norate_file)
    assert code == 0, err
    assert "fs unknown" in out and "duration unknown" in out and "100 samples" in out
    code, out, err = cli("info", norate_file, daq_file, "--json")
    assert code == 0, err
    first, second = json.loads(out)
    assert first["fs"] is None and first["fs_source"] == "unknown"
    assert first["duration_s"] is None and "fs" in first["undefined"]
    assert [c["name"] for c in first["channels"]] == ["a", "b", "c"]
    assert second["fs"] == FS


def test_fs_option_with_units(cli, norate_file, daq_file):
    code, out, err = cli("info", norate_file, "--fs", "2khz", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["fs"] == 2000.0 and s["fs_source"] == "argument" and s["duration_s"] == 0.05
    code, out, err = cli("info", daq_file, "--fs", "25.6khz", "--json")
    assert code == 0 and json.loads(out)["fs_source"] == "file"


@pytest.mark.parametrize(
    "args, message",
    [
        (("--fs", "51200"), "fs = 51200 Hz given, but the file says 25600 Hz (Head_1.SampFreq)"),
        (("--fs", "-3"), "fs"),
        (("--fs", "fast"), "fs"),
    ],
)
def test_one_line_errors(cli, daq_file, args, message):
    code, out, err = cli("info", daq_file, *args)
    assert code == 2 and not out
    assert err.count("\n") == 1 and message in err and "Traceback" not in err


def test_missing_and_corrupt_files_are_one_line(cli, tmp_path):
    code, _, err = cli("info", tmp_path / "missing.mat")
    assert code == 2 and err.count("\n") == 1 and "missing.mat" in err
    bad = tmp_path / "bad.mat"
    bad.write_bytes(b"not a mat file" * 20)
    code, _, err = cli("info", bad)
    assert code == 2 and err.count("\n") == 1 and "not a readable MATLAB" in err
    code, _, err = cli("info")
    assert code == 2 and err.count("\n") == 1


# -- the SpectraQuest recordings (measured; no documented sampling rate), when present ---------

FOLDER = "gfd_spectraquest_broken_tooth"


def _data_dir() -> Path | None:
    """As tests/signal/test_real_data.py finds the folder: ``$GEARVIB_DATA`` when set, else
    ``../shared/data/<FOLDER>`` beside the repository."""
    env = os.environ.get("GEARVIB_DATA")
    if env:
        candidates = [Path(env) / FOLDER, Path(env)]
    else:
        candidates = [Path(__file__).resolve().parents[2].parent / "shared" / "data" / FOLDER]
    return next((c for c in candidates if (c / "h30hz0.csv.gz").is_file()), None)


DATA = _data_dir()


@pytest.mark.skipif(DATA is None, reason=f"{FOLDER} not found (set GEARVIB_DATA)")
def test_real_recording_has_four_channels_and_no_rate(cli):
    code, out, err = cli("info", DATA / "h30hz0.csv.gz", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert [c["name"] for c in s["channels"]] == ["a1", "a2", "a3", "a4"]
    assert all(c["unit"] == "" for c in s["channels"])
    assert s["fs"] is None and s["fs_source"] == "unknown" and s["n_samples"] > 80000
    code, out, err = cli("info", DATA / "b30hz0.csv.gz")
    assert code == 0 and "fs unknown" in out and "4 channels" in out
