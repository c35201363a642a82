"""The compiled integrator (:mod:`gearvib.dynamics.integrate`): grid, convergence, drift,
divergence."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gearvib.dynamics import (
    IntegrationError,
    build_model,
    simulate,
    simulate_model,
)
from gearvib.dynamics.integrate import DEFAULT_STEP_FACTOR, make_schedule
from gearvib.errors import ParameterError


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
