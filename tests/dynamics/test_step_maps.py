"""The linear kernel's step maps against the direct kernel.

The step maps (:func:`gearvib.dynamics.integrate.step_maps`) are the direct RK4 kernel's steps
written as matrices; they must reproduce it to rounding, on every signal and with every model
option that stays linear.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

import gearvib as gv
from gearvib.dynamics import (
    Housing,
    IntegrationError,
    StaticTransmissionError,
    build_model,
    simulate,
    simulate_model,
)
from gearvib.dynamics import integrate as itg
from gearvib.dynamics.integrate import kernel_args, make_schedule, run_kernel, step_maps

CASES = {
    "healthy": {},
    "no friction": {"friction": 0.0},
    "transmission error": {"transmission_error": StaticTransmissionError((1e-6, 3e-7))},
    "housing": {"housing": Housing(mass=4.0, stiffness=2e8, damping=1e3)},
    "slow, light": {"speed_rpm": 900.0, "torque": 2.0},
}


def _both(monkeypatch, **kw):
    monkeypatch.setattr(itg, "MAPS_BREAK_EVEN", 0)
    monkeypatch.setattr(itg, "USE_STEP_MAPS", False)
    direct = simulate(**kw)
    monkeypatch.setattr(itg, "USE_STEP_MAPS", True)
    maps = simulate(**kw)
    return direct, maps


def _assert_same(direct, maps, rtol=1e-9):
    assert direct.metadata["kernel"] == "direct"
    assert maps.metadata["kernel"].startswith("step maps")
    for name in ("dte", "mesh_force", "mesh_deflection", "velocity", "acceleration"):
        a = np.asarray(getattr(direct, name))
        b = np.asarray(getattr(maps, name))
        scale = np.ptp(a, axis=0)
        assert np.all(np.abs(b - a) <= rtol * np.maximum(scale, 1e-300)), name
    np.testing.assert_array_equal(direct.contact_loss, maps.contact_loss)


@pytest.mark.parametrize("case", sorted(CASES))
def test_step_maps_reproduce_the_direct_kernel(monkeypatch, pair, healthy, case):
    kw = {"speed_rpm": 1800.0, "torque": 20.0, **CASES[case]}
    direct, maps = _both(monkeypatch, pair=pair, mesh=healthy, duration=0.07, **kw)
    _assert_same(direct, maps)
    assert maps.metadata["kernel"] == "step maps (1 distinct mesh period)"


@pytest.mark.parametrize("which", ["cracked", "pitted"])
def test_step_maps_reproduce_the_direct_kernel_with_a_fault(monkeypatch, pair, which, request):
    ms = request.getfixturevalue(which)
    direct, maps = _both(monkeypatch, pair=pair, mesh=ms, duration=0.07)
    _assert_same(direct, maps)
    # the settling and the periodicity check run through the maps too
    assert maps.settling_time == direct.settling_time > 0
    assert maps.periodicity_error < 1e-5


def test_point_samples_and_explicit_start_through_the_maps(monkeypatch, pair, healthy):
    m = build_model(pair, healthy)
    x0 = np.concatenate([m.static_deflection(0.0), np.zeros(m.n)])
    direct, maps = _both(monkeypatch, pair=pair, mesh=healthy, duration=0.05, start=x0)
    assert direct.metadata["antialias"].startswith("none")
    _assert_same(direct, maps)


def test_step_maps_with_a_fault_on_the_gear(monkeypatch, pair):
    """The hunting period (1932 mesh periods) still has only three distinct ones."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ms = gv.mesh_stiffness(pair, faults=[gv.RootCrack(gear="gear", tooth=5, depth=1e-3)])
    cls, first = build_model(pair, ms).mesh.mesh_period_classes()
    assert cls.size == 1932 and first.size == 3
    direct, maps = _both(monkeypatch, pair=pair, mesh=ms, duration=0.05, step_factor=0.8)
    _assert_same(direct, maps)


def test_step_maps_without_a_rigid_body_mode(monkeypatch, grounded):
    """Torsional springs to the ground on both shafts: no rigid-body mode to correct."""
    model = grounded
    monkeypatch.setattr(itg, "MAPS_BREAK_EVEN", 0)
    out = {}
    for use in (False, True):
        monkeypatch.setattr(itg, "USE_STEP_MAPS", use)
        out[use] = simulate_model(model, duration=0.05, start="static", settle=0.0)
    _assert_same(out[False], out[True])


def test_divergence_is_reported_at_the_same_time_by_both_kernels(monkeypatch, pair, healthy):
    m = build_model(pair, healthy)
    bad = dataclasses.replace(m, damping=m.damping - 5e5 * np.eye(m.n))
    monkeypatch.setattr(itg, "MAPS_BREAK_EVEN", 0)
    messages = []
    for use in (False, True):
        monkeypatch.setattr(itg, "USE_STEP_MAPS", use)
        with pytest.raises(IntegrationError, match=r"at t = [0-9.e-]+ s") as info:
            simulate_model(bad, duration=0.1, start="static", settle=0.0)
        messages.append(str(info.value))
    assert messages[0] == messages[1]


@pytest.mark.parametrize("limit", ["MAX_MAP_CLASSES", "MAX_MAP_BYTES"])
def test_too_many_or_too_large_maps_fall_back_to_the_direct_kernel(
    monkeypatch, pair, cracked, limit
):
    model = build_model(pair, cracked)
    sched = make_schedule(model)
    need = {"MAX_MAP_CLASSES": 3, "MAX_MAP_BYTES": itg.step_map_bytes(model, sched, 3)}[limit]
    monkeypatch.setattr(itg, limit, need)
    maps = step_maps(model, sched)
    assert maps is not None and maps.nbytes == itg.step_map_bytes(model, sched, 3)
    monkeypatch.setattr(itg, limit, need - 1)
    assert step_maps(model, sched) is None
    assert simulate(pair, mesh=cracked, duration=0.2).metadata["kernel"] == "direct"


def test_mesh_period_classes(pair, healthy, cracked):
    cls, first = build_model(pair, healthy).mesh.mesh_period_classes()
    assert first.size == 1 and np.all(cls == 0)
    # a reduced tooth is in contact during two mesh periods (contact ratio between 1 and 2):
    # entering, leaving, and the healthy rest
    model = build_model(pair, cracked)
    cls, first = model.mesh.mesh_period_classes()
    assert first.size == 3
    assert np.bincount(cls).tolist().count(1) == 2
    assert 1 < model.mesh.exit_angle / model.mesh.mesh_angle < 2


def test_no_step_maps_for_the_nonlinear_model(pair, healthy):
    model = build_model(pair, healthy, parameters=gv.DynamicParameters(backlash=1e-5))
    assert step_maps(model, make_schedule(model)) is None
    r = simulate(pair, mesh=healthy, duration=0.1, backlash=1e-5)
    assert r.metadata["kernel"] == "direct"


def test_short_runs_skip_building_the_maps(pair, healthy):
    assert simulate(pair, mesh=healthy, duration=0.04).metadata["kernel"] == "direct"
    assert simulate(pair, mesh=healthy, duration=0.1).metadata["kernel"].startswith("step maps")


def test_step_maps_rows_are_the_kernel_steps(pair, healthy):
    """One step of the maps from a random state equals one direct step of the kernel."""
    model = build_model(pair, healthy)
    sched = make_schedule(model)
    args = kernel_args(model)
    maps = step_maps(model, sched, args)
    rng = np.random.default_rng(1)
    x = np.concatenate([model.static_deflection(0.0), np.zeros(model.n)])
    x = x * (1 + 0.1 * rng.standard_normal(x.size))
    xd = x.copy()
    run_kernel(model, sched, xd, 0, 1, args=args)
    xm = x.copy()
    for i in range(sched.steps_per_mesh):
        xm = maps.pt[0, i].T @ xm + maps.r[0, i]
    scale = np.abs(xd) + 1e-300
    # the rigid-body coordinate is left alone here (the kernel removes its rounding drift)
    v = model.loa_vector
    assert abs(v @ (xm[: model.n] - xd[: model.n])) < 1e-12 * abs(v @ xd[: model.n])
    elastic = np.array([d not in ("theta_p", "theta_g") for d in model.dofs] * 2)
    assert np.all(np.abs(xm - xd)[elastic] < 1e-10 * scale[elastic])
