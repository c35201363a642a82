"""``gearvib simulate``: files, JSON summary, faults, config, one-line errors."""

from __future__ import annotations

import json
import math

import pytest
import xarray as xr


def test_default_run_writes_signals_figure_and_json(tmp_path, cli):
    code, out, _ = cli("simulate", "--duration", "0.05s", "--json", "--csv", "-o", str(tmp_path))
    assert code == 0
    s = json.loads(out)
    assert s["channel"] == "dte" and s["rms"] > 0 and s["kurtosis"] > 1
    assert s["dominant_frequencies"][0] == pytest.approx(690.0, abs=20)
    ds = xr.open_dataset(tmp_path / "response.nc")
    assert ds.sizes["time"] == 2560 and ds.sizes["dof"] == 6
    ds.close()
    assert (tmp_path / "simulate.png").stat().st_size > 1000
    assert (tmp_path / "response.csv").is_file()


def test_fault_speed_torque_zarr(tmp_path, cli):
    code, out, _ = cli(
        "simulate",
        "--fault",
        "crack:depth=1mm,angle=45deg",
        "--speed",
        "1200rpm",
        "--torque",
        "30N*m",
        "--duration",
        "0.06s",
        "--fs",
        "20kHz",
        "--format",
        "zarr",
        "--channel",
        "acc_y_p",
        "--json",
        "--no-plot",
        "-o",
        str(tmp_path),
    )
    assert code == 0
    s = json.loads(out)
    assert s["speed_rpm"] == pytest.approx(1200) and s["torque"] == pytest.approx(30)
    assert s["unit"] == "m/s^2" and len(s["faults"]) == 1
    assert (tmp_path / "response.zarr").is_dir()


def test_config_simulation_section(tmp_path, cli):
    cfg = tmp_path / "c.toml"
    cfg.write_text(
        '[simulation]\nspeed = "900rpm"\nduration = "0.07s"\nfriction = 0.0\nfs = "10kHz"\n'
        "oversample = 8\n"
    )
    code, out, _ = cli("simulate", "--config", str(cfg), "--json", "--no-plot", "-o", str(tmp_path))
    assert code == 0
    s = json.loads(out)
    assert s["speed_rpm"] == pytest.approx(900) and s["samples"] == 700
    ds = xr.open_dataset(tmp_path / "response.nc")
    assert ds.attrs["antialias"].startswith("8x triangle averages")
    ds.close()


@pytest.mark.parametrize(
    ("args", "word"),
    [
        (["--speed", "-100rpm"], "--speed"),
        (["--duration", "0.01s"], "duration"),
        (["--step", "1e-4s"], "step"),
        (["--fault", "nosuchfault"], "--fault"),
        (["--channel", "nosuch", "--duration", "0.04s"], "--channel = 'nosuch'"),
        (["--format", "hdf9"], "--format"),
        (["--oversample", "3"], "oversample"),
        (["--oversample", "abc"], "--oversample = 'abc'"),
        (["--backlash", "-1um"], "--backlash"),
        (["--tip-relief", "5xx"], "--tip-relief = '5xx'"),
        (["--tip-relief", "2mm"], "--tip-relief = '2mm'"),
        (["--contact-windows", "wide"], "--contact-windows = 'wide'"),
        (["--contact-windows", "extended"], "--contact-windows"),  # needs a backlash
    ],
)
def test_bad_input_fails_with_one_line(tmp_path, cli, args, word):
    code, out, err = cli("simulate", "-o", str(tmp_path), "--no-plot", *args)
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and word in lines[0]
    assert not (tmp_path / "response.nc").exists()


def test_sampling_that_cannot_resolve_the_mesh_frequency_is_refused(cli, tmp_path):
    # anti-aliased: the 690 Hz mesh frequency must lie in the flat band, below 0.45 fs
    code, _, err = cli("simulate", "--fs", "1400Hz", "--no-plot", "--out", str(tmp_path))
    assert code == 2 and "fs = 1400" in err and "1533.33" in err
    # point samples: above twice it
    code, _, err = cli(
        "simulate", "--fs", "1300Hz", "--no-antialias", "--no-plot", "--out", str(tmp_path)
    )
    assert code == 2 and "fs = 1300" in err and "1380" in err


def test_a_bare_speed_is_rpm(cli, tmp_path):
    code, out, _ = cli(
        "simulate", "--speed", "900", "--duration", "0.07s", "--json", "--no-plot",
        "-o", str(tmp_path),
    )  # fmt: skip
    assert code == 0 and json.loads(out)["speed_rpm"] == pytest.approx(900.0)
    code, out, _ = cli(
        "simulate", "--speed", "15Hz", "--duration", "0.07s", "--json", "--no-plot",
        "-o", str(tmp_path),
    )  # fmt: skip
    assert code == 0 and json.loads(out)["speed_rpm"] == pytest.approx(900.0)


@pytest.mark.parametrize(
    ("table", "word"),
    [
        ('speed = "-5rpm"', "c.toml: simulation.speed = -5.0"),
        ("friction = 0.9", "c.toml: simulation.friction = 0.9"),
        ("support_stiffness = -1", "c.toml: simulation.support_stiffness = -1.0"),
        ("housing = {mass = -1}", "c.toml: simulation.housing.mass"),
        ('channel = "nosuch"\nduration = "0.05s"', "c.toml: simulation.channel = 'nosuch'"),
        ("housing = {mass = 5, colour = 1}", "c.toml: simulation.housing.colour = 1"),
        ('support_damping = "abc"', "c.toml: simulation.support_damping = 'abc'"),
        ("oversample = 5", "c.toml: simulation.oversample = 5"),
        ('tip_relief = "5um:cubic"', "c.toml: simulation.tip_relief = '5um:cubic'"),
        ('contact_windows = "all"', "c.toml: simulation.contact_windows = 'all'"),
    ],
)
def test_bad_config_values_name_the_file_and_key(tmp_path, cli, table, word):
    cfg = tmp_path / "c.toml"
    cfg.write_text(f"[simulation]\n{table}\n")
    code, _, err = cli("simulate", "--config", str(cfg), "--no-plot", "-o", str(tmp_path))
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and word in lines[0], err


def test_infinite_backlash_and_a_flag_over_the_config(tmp_path, cli):
    code, out, err = cli(
        "simulate", "--backlash", "inf", "--duration", "0.05s", "--json", "--no-plot",
        "-o", str(tmp_path),
    )  # fmt: skip
    assert code == 0, err
    cfg = tmp_path / "c.toml"
    cfg.write_text('[simulation]\nspeed = "-5rpm"\n')
    code, _, err = cli("simulate", "--config", str(cfg), "--speed", "-7rpm", "-o", str(tmp_path))
    assert code == 2 and "--speed = -7.0" in err  # the flag's value is the one refused


def test_the_deprecated_signal_key_still_names_the_channel(tmp_path, cli):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[simulation]\nsignal = "mesh_force"\nduration = "0.05s"\n')
    code, out, err = cli("simulate", "-c", str(cfg), "--json", "--no-plot", "-o", str(tmp_path))
    assert code == 0, err
    assert json.loads(out)["channel"] == "mesh_force"
    assert "c.toml: [simulation] signal is deprecated: write channel = 'mesh_force'" in err


def test_an_output_folder_that_is_a_file_is_refused(tmp_path, cli):
    (tmp_path / "taken").write_text("")
    code, _, err = cli("simulate", "--duration", "0.05s", "-o", str(tmp_path / "taken"))
    assert code == 2 and "--out" in err and len(err.strip().splitlines()) == 1


def test_the_signal_key_of_a_config_is_deprecated():
    from gearvib.config import parse_config
    from gearvib.errors import ParameterError

    with pytest.warns(DeprecationWarning, match="write channel = 'acc_y_p'"):
        cfg = parse_config({"simulation": {"signal": "acc_y_p"}})
    assert cfg.simulation.channel == "acc_y_p"
    with pytest.raises(ParameterError, match="channel only"):
        parse_config({"simulation": {"signal": "acc_y_p", "channel": "dte"}})


def test_the_foundation_fit_is_noted_once_per_run(cli, tmp_path):
    """The reference pair lies outside Sainsot's fitted range (theta_f = 0.131 > 0.12): the
    API warns once per distinct note, on the caller's line, and the CLI prints it once."""
    import json
    import warnings

    import gearvib as gv

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gv.simulate(duration=0.05)
    fitted = [w for w in caught if issubclass(w.category, gv.FittedRangeWarning)]
    assert len(fitted) == 1 and "Sainsot" in str(fitted[0].message)
    assert fitted[0].filename == __file__
    code, out, err = cli("simulate", "--duration", "0.05", "--no-plot", "-o", tmp_path)
    assert code == 0 and err.count("Sainsot") == 1, err
    code, out, _ = cli("simulate", "--duration", "0.05", "--no-plot", "--json", "-o", tmp_path)
    assert code == 0 and len(json.loads(out)["notes"]) == 1


@pytest.mark.parametrize(
    "fault", ["spall:length=2mm,depth=0.5mm", "broken:radius=22.5mm", "missing:tooth=3"]
)
def test_the_help_examples_run_at_the_default_load(cli, tmp_path, fault):
    """The fault examples of the CLI help run at the default 20 N m: a broken or missing tooth
    is carried by its neighbours beyond their windows."""
    import json

    code, out, err = cli(
        "simulate", "-f", fault, "--duration", "0.2", "--no-plot", "--json", "-o", tmp_path
    )
    assert code == 0, err
    summary = json.loads(out)
    assert math.isfinite(summary["rms"]) and summary["rms"] > 0


def test_a_design_tip_relief_calms_the_mesh_force(cli, tmp_path):
    """``--tip-relief design`` sizes the relief for the simulated torque: the mesh force's
    fluctuation at 1800 rpm falls to a fifth or less of the unrelieved pair's."""
    runs = {}
    for name, extra in (("plain", []), ("design", ["--tip-relief", "design"])):
        out_dir = tmp_path / name
        code, out, err = cli(
            "simulate", "--duration", "0.2", "--channel", "mesh_force", "--no-plot", "--json",
            "-o", out_dir, *extra,
        )  # fmt: skip
        assert code == 0, err
        runs[name] = json.loads(out)
    # the mean is the torque's whatever the relief: compare the fluctuation (rms of the
    # deviation, from rms and mean of the same record)
    ds = {n: xr.open_dataset(tmp_path / n / "response.nc") for n in runs}
    std = {n: float(d["mesh_force"].std()) for n, d in ds.items()}
    for d in ds.values():
        d.close()
    assert std["design"] < 0.2 * std["plain"]
    code, out, err = cli(
        "simulate", "--duration", "0.1", "--contact-windows", "extended", "--backlash", "50um",
        "--no-plot", "--json", "-o", tmp_path / "ext",
    )  # fmt: skip
    assert code == 0, err
