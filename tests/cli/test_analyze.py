"""``gearvib analyze``: table, JSON, figures, one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

import gearvib as gv


@pytest.fixture
def rig_file(tmp_path):
    fs, fr, z = 25600.0, 30.0, 23
    x = gv.signal.synthetic_gear_signal(fs=fs, duration=2.0, teeth=z, shaft_hz=fr, noise=0.2)
    t = np.arange(x.size) / fs
    tacho = (np.mod(fr * t, 1.0) < 0.1).astype(float)
    sig = gv.Signal(np.column_stack([x, tacho]), fs, ("acc", "tach"), ("g", "V"))
    path = tmp_path / "rig.csv.gz"
    gv.io.write_csv(path, sig)
    return path


def test_default_run_prints_table_and_writes_figures(cli, tmp_path):
    code, out, err = cli("analyze", "--out", str(tmp_path / "o"))
    assert code == 0, err
    for name in ("FM0", "FM4", "NA4", "M8A", "energy_ratio", "sideband_level_factor"):
        assert name in out
    pngs = sorted(p.name for p in (tmp_path / "o").glob("*.png"))
    assert pngs == [
        "synthetic_raw.png",
        "synthetic_residual.png",
        "synthetic_spectrum.png",
        "synthetic_tsa.png",
    ]


def test_json_with_tacho_matches_api(cli, tmp_path, rig_file):
    code, out, err = cli(
        "analyze",
        str(rig_file),
        "--teeth",
        "23",
        "--tacho",
        "tach",
        "--json",
        "--no-plot",
        "--out",
        str(tmp_path / "o"),
    )
    assert code == 0, err
    summary = json.loads(out)
    assert summary["speed_source"] == "tacho"
    assert summary["channel"] == "acc"
    assert summary["shaft_hz"] == pytest.approx(30.0, rel=1e-4)
    sig = gv.read_signal(rig_file)
    pulses = gv.signal.detect_pulses(sig.channel("tach"), sig.fs)
    api = gv.indicators(sig.channel("acc"), sig.fs, teeth=23, pulse_times=pulses)
    for k, v in api.items():
        assert summary["indicators"][k] == pytest.approx(v, rel=1e-9)
    assert summary["sidebands"]["relative_to"].startswith("dB re")
    assert summary["figures"] == []


def test_nominal_speed_with_units_and_mesh_tracking(cli, tmp_path, rig_file):
    code, out, _ = cli(
        "analyze",
        str(rig_file),
        "-z",
        "23",
        "--shaft-hz",
        "1800rpm",
        "--channel",
        "acc",
        "--json",
        "--no-plot",
    )
    assert code == 0 and json.loads(out)["shaft_hz"] == pytest.approx(30.0)
    code, out, _ = cli(
        "analyze", str(rig_file), "-z", "23", "--channel", "acc", "--json", "--no-plot"
    )
    s = json.loads(out)
    assert code == 0 and s["speed_source"] == "mesh-tracking"
    assert s["shaft_hz"] == pytest.approx(30.0, rel=1e-3)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--teeth", "23", "--channel", "nope"], "channel = 'nope'"),
        (["--teeth", "0", "--shaft-hz", "30"], "teeth = 0"),
        (["--shaft-hz", "30"], "--teeth"),
        (["--teeth", "23", "--shaft-hz", "30", "--tacho", "tach"], "one speed source"),
    ],
)
def test_one_line_errors(cli, rig_file, args, message):
    code, out, err = cli("analyze", str(rig_file), *args, "--no-plot")
    assert code == 2
    assert err.count("\n") == 1 and message in err


def test_missing_sampling_rate_runs_in_cycles_per_sample(cli, tmp_path):
    """Without a rate anywhere the analysis runs at fs = 1 and says so; --fs sets it."""
    fs = 10_000.0
    x = gv.signal.synthetic_gear_signal(fs=fs, duration=2.0, teeth=23, shaft_hz=20.0, noise=0.1)
    p = tmp_path / "norate.csv"
    np.savetxt(p, np.column_stack([x, x]), delimiter=",")
    code, out, err = cli("analyze", str(p), "--teeth", "23", "--json", "--no-plot")
    assert code == 0, err
    s = json.loads(out)
    assert s["fs"] is None and "cycles per sample" in s["undefined"]["fs"]
    assert s["units"]["shaft_hz"] == "cycles/sample"
    assert s["shaft_hz"] == pytest.approx(20.0 / fs, rel=1e-3)
    code, out, err = cli(
        "analyze", str(p), "--teeth", "23", "--fs", "10khz", "--shaft-hz", "20", "--json",
        "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    assert json.loads(out)["fs"] == 10000.0
    code, out, err = cli("analyze", str(p), "--teeth", "23", "-o", str(tmp_path / "o"))
    assert code == 0, err
    assert "fs unknown (cycles per sample)" in out
    assert (tmp_path / "o" / "norate_spectrum.png").is_file()
    # noise has no mesh line: a clear error, not a guess
    np.savetxt(p, np.random.default_rng(0).normal(size=(4096, 2)), delimiter=",")
    code, _, err = cli("analyze", str(p), "--teeth", "23", "--no-plot")
    assert code == 2 and "spectral line" in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "name, content",
    [
        ("bad.csv.gz", b"\x1f\x8b\x08\x00garbage"),
        ("bad.mat", b"garbage\x00\x01"),  # scipy: MatReadError
        ("random.mat", np.random.default_rng(0).integers(0, 256, 100, dtype=np.uint8).tobytes()),
        ("bad.wav", b"RIFF" + bytes(100)),
        ("bad.tdms", b"not a tdms file" * 20),
    ],
)
def test_corrupt_file_is_one_line_exit_2(cli, tmp_path, name, content):
    p = tmp_path / name
    p.write_bytes(content)
    code, _, err = cli("analyze", str(p), "--teeth", "23", "--fs", "1000", "--no-plot")
    assert code == 2, err
    assert err.count("\n") == 1 and name in err and "Traceback" not in err


def test_json_of_a_silent_channel_is_valid(cli, tmp_path):
    # zero sideband amplitudes give -inf dB and the statistics NaN: JSON null, not a crash
    p = tmp_path / "zero.csv"
    gv.io.write_csv(p, gv.Signal(np.zeros((20000, 1)), 10000.0, ("a",)))
    code, out, err = cli(
        "analyze", str(p), "--teeth", "23", "--shaft-hz", "10", "--fixed-speed", "--json",
        "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    s = json.loads(out)
    assert s["indicators"]["kurtosis"] is None and s["indicators"]["rms"] == 0.0
    assert all(r["level_db"] is None for r in s["sidebands"]["rows"])


def test_several_files_are_one_run_for_na4(cli, tmp_path):
    """NA4 of a later record is normalised by the variances of the records before it."""
    fs = 25600.0
    paths, residuals = [], []
    for i, fault in enumerate((0.0, 0.2, 0.6)):
        x = gv.signal.synthetic_gear_signal(fs=fs, duration=1.0, fault=fault, noise=0.2, seed=i)
        path = tmp_path / f"r{i}.csv"
        gv.io.write_csv(path, gv.Signal(x[:, None], fs, ("acc",)))
        paths.append(str(path))
        result = gv.analyze_signal(x, fs, teeth=23, shaft_hz=30.0, track_speed=False)
        residuals.append(result.residual)
    code, out, err = cli(
        "analyze", *paths, "--teeth", "23", "--shaft-hz", "30", "--fixed-speed",
        "--files-are", "run", "--json", "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    records = json.loads(out)
    assert [r["run_position"] for r in records] == [0, 1, 2]
    expected = gv.signal.na4_series(residuals)
    got = [r["indicators"]["NA4"] for r in records]
    np.testing.assert_allclose(got, expected, rtol=1e-6)
    assert got[2] > got[1] > got[0]


def test_channel_options_that_cannot_apply_are_refused(cli, tmp_path):
    code, _, err = cli("analyze", "--channel", "nope", "--no-plot")
    assert code == 2 and "--channel" in err and len(err.strip().splitlines()) == 1
    path = tmp_path / "one.csv"
    gv.io.write_csv(path, gv.Signal(np.arange(64.0)[:, None], 51200.0, ("acc",)))
    code, _, err = cli("analyze", str(path), "--teeth", "23", "--tacho", "acc", "--no-plot")
    assert code == 2 and "--tacho" in err and "Traceback" not in err


def test_analyze_reads_what_simulate_wrote(cli, tmp_path):
    code, _, err = cli("simulate", "--duration", "0.3s", "--no-plot", "-o", str(tmp_path))
    assert code == 0, err
    code, out, err = cli(
        "analyze", str(tmp_path / "response.nc"), "--teeth", "23", "--shaft-hz", "30",
        "--json", "--no-plot", "-o", str(tmp_path / "a"),
    )  # fmt: skip
    assert code == 0, err
    s = json.loads(out)
    assert s["channel"] == "acc_y_p" and s["fs"] == 51_200.0 and s["n_revolutions"] >= 4
