"""The compiled integrator: grid, convergence, steady state, errors, batch, drift."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from gearvib.dynamics import (
    IntegrationError,
    build_model,
    simulate,
    simulate_batch,
    simulate_model,
    warmup,
)
from gearvib.dynamics.integrate import DEFAULT_STEP_FACTOR, make_schedule
from gearvib.errors import ParameterError


def test_warmup_compiles_or_loads_from_cache():
    assert warmup() > 0


def test_grid_has_every_jump_on_a_step_boundary(pair, healthy):
    m = build_model(pair, healthy)
    s = make_schedule(m)
    starts = s.phi0
    ends = s.phi0 + s.dphi
    assert np.allclose(ends[:-1], starts[1:])
    for b in m.mesh.break_angles():
        assert np.min(np.abs(ends - b) % m.mesh.mesh_angle) < 1e-12 or b == 0
    ppm = round(m.mesh.mesh_angle / m.mesh.delta)
    for node in np.arange(ppm) * m.mesh.delta:
        assert np.min(np.abs(starts - node)) < 1e-12
    # the step keeps omega_max h at or below the factor
    assert s.omega_max * s.max_step <= DEFAULT_STEP_FACTOR * (1 + 1e-9)


@pytest.mark.parametrize("which", ["healthy", "cracked"])
def test_halving_the_step_changes_dte_by_less_than_1e_4(pair, which, request):
    """Convergence: with the default step, halving it changes the DTE by < 1e-4 of its range
    (max abs difference), and the change falls with about the fourth power of the step."""
    ms = request.getfixturevalue(which)
    r1 = simulate(pair, mesh=ms, duration=0.04, step_factor=DEFAULT_STEP_FACTOR)
    r2 = simulate(pair, mesh=ms, duration=0.04, step_factor=DEFAULT_STEP_FACTOR / 2)
    r4 = simulate(pair, mesh=ms, duration=0.04, step_factor=DEFAULT_STEP_FACTOR / 4)
    p2p = np.ptp(r4.dte)
    e1 = np.max(np.abs(r1.dte - r2.dte)) / p2p
    e2 = np.max(np.abs(r2.dte - r4.dte)) / p2p
    assert e1 < 1e-3
    assert e2 < 1e-4
    assert 8 < e1 / e2 < 32  # observed order between 3 and 5


def test_user_step_too_large_is_refused(pair, healthy):
    with pytest.raises(ParameterError, match="step") as info:
        simulate(pair, mesh=healthy, duration=0.04, step=1e-4)
    assert "unstable" in str(info.value)
    r = simulate(pair, mesh=healthy, duration=0.04, step=3e-6)
    assert r.metadata["step_max"] <= 3e-6


def test_periodic_start_is_steady_and_matches_a_settled_static_start(pair, healthy):
    rp = simulate(pair, mesh=healthy, duration=0.04)
    assert rp.settling_time == 0.0
    assert rp.periodicity_error < 1e-6
    rs = simulate(pair, mesh=healthy, duration=0.04, start="static", settle_tolerance=1e-8)
    assert rs.settling_time > 0.01
    assert np.max(np.abs(rs.dte - rp.dte)) < 1e-5 * np.ptp(rp.dte)


def test_faulty_start_settles_before_recording(pair, cracked):
    r = simulate(pair, mesh=cracked, duration=0.04)
    assert 0 < r.settling_time <= 1 / 30 + 1e-12
    assert r.periodicity_error < 1e-5


def test_no_drift_of_the_rigid_body_rotation(pair, healthy):
    r = simulate(pair, mesh=healthy, duration=0.2, friction=0.1, fs=51_000)
    n = 1700  # one revolution
    ip, ig = r.dofs.index("theta_p"), r.dofs.index("theta_g")
    for i in (ip, ig):
        first = r.displacement[:n, i].mean()
        last = r.displacement[-n:, i].mean()
        assert abs(last - first) < 1e-8 * abs(first)
    # the rigid-body coordinate stays at zero
    rigid = r.model.rigid_mode @ r.model.mass @ r.displacement.T
    scale = np.abs(r.model.mass[ip, ip] * r.displacement[:, ip] / r.model.mesh.base_radius_pinion)
    assert np.max(np.abs(rigid)) < 1e-9 * scale.max()


def test_divergence_stops_with_the_time_and_a_cause(pair, healthy):
    m = build_model(pair, healthy)
    bad = dataclasses.replace(m, damping=m.damping - 5e5 * np.eye(m.n))
    with pytest.raises(IntegrationError, match=r"t = [0-9.e-]+ s") as info:
        simulate_model(bad, duration=0.04, start="static", settle=0.0)
    assert "likely causes" in str(info.value)


def test_bad_inputs_fail_clearly(pair, healthy):
    with pytest.raises(ParameterError, match="duration"):
        simulate(pair, mesh=healthy, duration=0.01)
    with pytest.raises(ParameterError, match="speed_rpm"):
        simulate(pair, mesh=healthy, speed_rpm=-1)
    with pytest.raises(ParameterError, match="fs"):
        simulate(pair, mesh=healthy, fs=0)
    with pytest.raises(ParameterError, match="frictoin"):
        simulate(pair, mesh=healthy, frictoin=0.1)
    with pytest.raises(ParameterError, match="start"):
        simulate(pair, mesh=healthy, duration=0.04, start=np.zeros(3))


def test_batch_equals_single_runs(pair, healthy, cracked):
    cases = [
        {"mesh": healthy, "torque": 10.0},
        {"mesh": cracked, "torque": 30.0},
        {"mesh": healthy, "speed_rpm": 1200.0},
    ]
    out = simulate_batch(cases, pair=pair, duration=0.05, workers=2)
    assert len(out) == 3
    for c, r in zip(cases, out, strict=True):
        single = simulate(pair, duration=0.05, **c)
        assert np.array_equal(single.dte, r.dte)


def test_response_object(pair, healthy, tmp_path):
    r = simulate(pair, mesh=healthy, duration=0.04, fs=20000)
    assert r.time.size == 800 and r.time[1] == pytest.approx(5e-5)
    assert r.displacement.shape == (800, 6)
    ds = r.to_xarray()
    assert set(ds.data_vars) >= {
        "displacement",
        "velocity",
        "acceleration",
        "mesh_force",
        "dte",
        "contact_loss",
    }
    ds.to_netcdf(tmp_path / "r.nc")
    s = r.summary("acc_y_p")
    assert s["unit"] == "m/s^2" and s["rms"] > 0
    f, a = r.spectrum("mesh_force")
    order = f[np.argmax(a)] / 690.0  # the strongest line is a mesh harmonic
    assert abs(order - round(order)) * 690 <= 25 and round(order) >= 1
    sig = r.to_signal(["dte", "sensor"])
    assert sig.channels == ("dte", "acc_y_p")
    with pytest.raises(ParameterError, match="channel"):
        r.channel("nope")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        axes = r.plot("dte")
    assert len(axes) == 2


def test_velocity_and_acceleration_are_derivatives(pair, healthy):
    r = simulate(pair, mesh=healthy, duration=0.04, fs=400_000)
    i = r.dofs.index("y_g")
    dt = 1 / r.fs
    vd = np.gradient(r.displacement[:, i], dt)
    ad = np.gradient(r.velocity[:, i], dt)
    sl = slice(5, -5)
    # central differences are poor only next to the stiffness jumps (kinks of the velocity)
    assert np.percentile(np.abs(vd - r.velocity[:, i])[sl], 99) < 5e-3 * np.ptp(r.velocity[:, i])
    assert np.median(np.abs(ad - r.acceleration[:, i])[sl]) < 5e-3 * np.ptp(r.acceleration[:, i])


def test_batch_writes_each_case_and_resumes(tmp_path, pair):
    """A batch with ``out`` writes every finished case at once and skips it on a rerun."""
    import xarray as xr

    from gearvib.dynamics import simulate_batch

    cases = [{"speed_rpm": rpm} for rpm in (1500.0, 1800.0, 2100.0)]
    paths = simulate_batch(cases, out=tmp_path, pair=pair, duration=0.05, workers=2)
    assert [p.name for p in paths] == ["case-00000.nc", "case-00001.nc", "case-00002.nc"]
    assert not list(tmp_path.glob(".*.part"))
    with xr.open_dataset(paths[1]) as ds:
        assert ds.attrs["case"] == 1 and ds.sizes["time"] > 0
    stamp = paths[0].stat().st_mtime_ns
    paths[2].unlink()  # as if the batch had been stopped before the last case
    again = simulate_batch(cases, out=tmp_path, pair=pair, duration=0.05, workers=2)
    assert again == paths and paths[2].exists()
    assert paths[0].stat().st_mtime_ns == stamp  # finished cases are not recomputed
    # another batch into the same folder is refused, not answered with the old files
    other = [{"speed_rpm": rpm, "torque": 99.0} for rpm in (1500.0, 1800.0, 2100.0)]
    with pytest.raises(ParameterError, match="case-00000.nc there holds case 0 with other"):
        simulate_batch(other, out=tmp_path, pair=pair, duration=0.05, workers=1)
    with pytest.raises(ParameterError, match="other parameters"):
        simulate_batch(cases, out=tmp_path, pair=pair, duration=0.06, workers=2)


def test_case_key_follows_every_input(pair, healthy, cracked):
    from gearvib.dynamics.simulation import case_key

    base = {"pair": pair, "mesh": healthy, "speed_rpm": 1800.0}
    assert case_key(base) == case_key(dict(base))
    assert case_key(base) != case_key({**base, "speed_rpm": 1801.0})
    assert case_key(base) != case_key({**base, "mesh": cracked})
    assert case_key(base) != case_key({**base, "friction": 0.0})


def test_assembled_model_also_refuses_fs_below_twice_the_mesh_frequency(pair):
    from gearvib import mesh_stiffness
    from gearvib.dynamics import simulate_model
    from gearvib.dynamics.model import build_model

    model = build_model(pair, mesh_stiffness(pair), speed_rpm=1800, torque=20)
    with pytest.raises(ParameterError, match="fs = 100"):
        simulate_model(model, fs=100.0)


def test_faults_are_recorded_as_json(pair):
    import json

    import gearvib as gv

    faults = [gv.RootCrack(depth=1.5e-3), gv.Pitting(area_fraction=0.05, seed=3)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate(pair, faults=faults, duration=0.05)
    got = json.loads(r.metadata["faults_json"])
    assert [d["type"] for d in got] == [f.kind for f in faults]
    assert got[0]["depth"] == 1.5e-3 and got[1]["seed"] == 3 and got[1]["area_fraction"] == 0.05
    assert json.loads(r.to_xarray().attrs["faults_json"]) == got
    assert json.loads(simulate(pair, duration=0.05).metadata["faults_json"]) == []
