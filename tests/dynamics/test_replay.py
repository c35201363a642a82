"""The replay of a steady record (gearvib.dynamics.simulation.REPLAY): a linear model at a
constant speed and load, from the periodic start, integrates one period of its samples (after
the start's decay) and repeats it; the record must be the integrated one to rounding, and every
other case must still be integrated."""

from __future__ import annotations

import math
import warnings
from fractions import Fraction

import numpy as np
import pytest

import gearvib as gv
from gearvib.dynamics import Profile
from gearvib.dynamics import simulation as sim

RPM, FS = 1800, 51_200
#: The channels compared, each against its own range.
CHANNELS = (
    "displacement",
    "velocity",
    "acceleration",
    "dte",
    "mesh_force",
    "mesh_deflection",
    "mesh_stiffness",
)


def _run(monkeypatch, replay: bool, **kw):
    monkeypatch.setattr(sim, "REPLAY", replay)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        return gv.simulate(**kw)


@pytest.fixture(scope="module")
def cracked_mesh(pair):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        return gv.mesh_stiffness(pair, faults=[gv.RootCrack(depth=1.5e-3, angle=math.radians(45))])


def _expected_period(rpm, fs, revolutions=1) -> int:
    """Samples after which the record repeats: whole stiffness periods (of ``revolutions``
    pinion revolutions) that are whole samples, the smallest such number."""
    return Fraction(revolutions * 60 * fs, rpm).numerator


@pytest.mark.parametrize("which", ["healthy", "cracked_mesh"])
def test_the_replayed_record_is_the_integrated_one(monkeypatch, pair, which, request):
    ms = request.getfixturevalue(which)
    kw = {"pair": pair, "mesh": ms, "speed_rpm": RPM, "torque": 20.0, "duration": 0.5, "fs": FS}
    integrated = _run(monkeypatch, False, **kw)
    replayed = _run(monkeypatch, True, **kw)
    period = _expected_period(RPM, FS)
    assert period == 5120  # 3 revolutions at 30 Hz, 69 mesh periods
    assert integrated.metadata["replayed_period_samples"] == 0
    assert replayed.metadata["replayed_period_samples"] == period
    start = replayed.metadata["replayed_from_sample"]
    # the periodic start is the steady state to rounding (healthy: every mesh period alike;
    # cracked: Newton over the stiffness period), so the first period repeats
    assert start == 0
    # the samples after the first integrated ones repeat exactly, the integrated ones only to
    # rounding: the record was laid out from one period
    block = replayed.displacement[start : start + period]
    assert np.array_equal(replayed.displacement[start + period : start + 2 * period], block)
    assert not np.array_equal(integrated.displacement[start + period : start + 2 * period], block)
    # observed max differences (of each channel's range): 7.6e-12 healthy, 7.3e-11 cracked
    # (theta_g: the integrated rigid-body rotation drifts by its rounding); 2e-11 or less on
    # the rest
    for name in CHANNELS:
        a = np.asarray(getattr(integrated, name))
        b = np.asarray(getattr(replayed, name))
        assert a.shape == b.shape, name
        scale = np.ptp(a, axis=0)
        assert np.all(np.abs(b - a) <= 1e-9 * np.maximum(scale, 1e-300)), name
    np.testing.assert_array_equal(integrated.contact_loss, replayed.contact_loss)
    np.testing.assert_array_equal(integrated.time, replayed.time)
    assert replayed.periodicity_error == pytest.approx(integrated.periodicity_error, rel=1e-6)
    for key, value in integrated.metadata.items():
        if key in ("wall_time", "replayed_period_samples", "replayed_from_sample"):
            continue
        if isinstance(value, int | float) and not isinstance(value, bool):
            assert replayed.metadata[key] == pytest.approx(value, rel=1e-9), key
        else:
            assert replayed.metadata[key] == value, key
    ds = replayed.to_xarray()
    assert ds.attrs["replayed_period_samples"] == period
    assert isinstance(ds.attrs["replayed_from_sample"], int)


def test_an_inexact_start_decays_before_the_repeated_period(monkeypatch, pair, cracked_mesh):
    """A periodic start that is not the steady state to rounding (here the healthy mesh
    period's state, without the Newton steps over the stiffness period) is integrated until its
    error has decayed by REPLAY_DECAY, and the period after that repeats."""
    from gearvib.dynamics import steady

    monkeypatch.setattr(steady, "_periodic_orbit", lambda model, schedule, x, *a: (x, False))
    kw = {"pair": pair, "mesh": cracked_mesh, "duration": 0.25}
    integrated = _run(monkeypatch, False, **kw)
    replayed = _run(monkeypatch, True, **kw)
    assert integrated.periodicity_error > 1e-8  # the start's error, not yet decayed
    assert replayed.metadata["replayed_period_samples"] == 5120
    sigma = replayed.model.decay_rate()
    t_decay = math.log(1.0 / sim.REPLAY_DECAY) / sigma
    start = replayed.metadata["replayed_from_sample"]
    assert t_decay * FS <= start < t_decay * FS + 80  # whole mesh periods, 74.2 samples each
    for name in CHANNELS:
        a = np.asarray(getattr(integrated, name))
        b = np.asarray(getattr(replayed, name))
        assert np.all(np.abs(b - a) <= 1e-9 * np.maximum(np.ptp(a, axis=0), 1e-300)), name


def test_point_samples_repeat_from_the_second_sample(monkeypatch, pair, cracked_mesh):
    """Without anti-aliasing the first sample, at a tooth's entry, takes the accelerations
    after the jump, and the later samples at that phase those before it: the repetition starts
    at the second sample, and the record is the integrated one to rounding."""
    kw = {"pair": pair, "mesh": cracked_mesh, "duration": 0.25, "antialias": False}
    integrated = _run(monkeypatch, False, **kw)
    replayed = _run(monkeypatch, True, **kw)
    assert replayed.metadata["replayed_period_samples"] == 5120
    assert replayed.metadata["replayed_from_sample"] == 1
    for name in CHANNELS:
        a = np.asarray(getattr(integrated, name))
        b = np.asarray(getattr(replayed, name))
        assert np.all(np.abs(b - a) <= 1e-9 * np.maximum(np.ptp(a, axis=0), 1e-300)), name


def test_a_period_that_does_not_repeat_is_integrated(monkeypatch, pair, healthy):
    """The repeated period is checked: past the tolerance the record is integrated (the
    integrated record's own period changes by about 1e-12 of a state's range)."""
    kw = {"pair": pair, "mesh": healthy, "duration": 0.25}
    integrated = _run(monkeypatch, False, **kw)
    monkeypatch.setattr(sim, "REPLAY_TOLERANCE", 0.0)
    checked = _run(monkeypatch, True, **kw)
    assert checked.metadata["replayed_period_samples"] == 0
    np.testing.assert_array_equal(checked.displacement, integrated.displacement)
    np.testing.assert_array_equal(checked.acceleration, integrated.acceleration)


def test_another_speed_repeats_after_its_own_period(monkeypatch, pair, healthy):
    # 1500 rpm: a revolution is 2048 samples
    r = _run(monkeypatch, True, pair=pair, mesh=healthy, speed_rpm=1500.0, duration=0.1)
    assert r.metadata["replayed_period_samples"] == _expected_period(1500, FS) == 2048


@pytest.mark.parametrize(
    "case",
    [
        {"backlash": 50e-6},  # nonlinear
        {"torque": Profile.ramp(20.0, 22.0, 0.25)},  # a varying load
        {"speed_rpm": Profile.ramp(1800.0, 1810.0, 0.25)},  # a varying speed
        {"start": "static"},  # a transient
        {"speed_rpm": 1733.3},  # 17333 revolutions are the first whole samples
    ],
    ids=["backlash", "torque profile", "speed profile", "static start", "1733.3 rpm"],
)
def test_what_does_not_repeat_soon_is_integrated(monkeypatch, pair, healthy, case):
    # 0.25 s is 12,800 samples: the 5120 of the steady case at 1800 rpm would be replayed
    r = _run(monkeypatch, True, pair=pair, mesh=healthy, duration=0.25, **case)
    assert r.metadata["replayed_period_samples"] == 0
    assert r.metadata["replayed_from_sample"] == 0
    assert r.dte.size == 12_800


def test_the_1800_rpm_control_of_the_cases_above_is_replayed(monkeypatch, pair, healthy):
    r = _run(monkeypatch, True, pair=pair, mesh=healthy, duration=0.25)
    assert r.metadata["replayed_period_samples"] == 5120


def test_a_record_shorter_than_two_periods_is_integrated(monkeypatch, pair, healthy):
    r = _run(monkeypatch, True, pair=pair, mesh=healthy, duration=0.19)  # 9728 < 2 x 5120
    assert r.metadata["replayed_period_samples"] == 0


def test_the_stored_period_stands_in_for_the_integration(pair, cracked_mesh):
    """The linear kernel with a period store: the first stiffness period from the steady
    state is integrated and kept, the later ones' dense output interpolated from its steps,
    the integrated one's to rounding (observed: 3e-12 of each signal's range)."""
    from gearvib.dynamics import build_model, steady
    from gearvib.dynamics.integrate import (
        kernel_args,
        make_schedule,
        period_store,
        run_kernel,
        step_maps,
    )

    model = build_model(pair, cracked_mesh)
    sched = make_schedule(model)
    args = kernel_args(model)
    maps = step_maps(model, sched, args)
    nocc = model.mesh.occurrences
    plan = steady.plan_start(
        model, sched, start="periodic", settle=None, settle_tolerance=1e-6, margin=1, maps=maps
    )
    assert plan.exact
    t_mesh = model.mesh.mesh_angle / model.omega
    dt = t_mesh / 37.3
    rows = int(3 * nocc * 37.3)
    out = {}
    for stored in (False, True):
        buf = np.zeros((rows, 3 * model.n))
        x = plan.x.copy()
        store = period_store(model, sched, plan.mc_rec, nocc) if stored else None
        end, _ = run_kernel(
            model, sched, x, plan.mc_start, 3 * nocc + 1, args=args, maps=maps, out=buf,
            t_out0=plan.mc_rec * t_mesh, dt_out=dt, out_stop=rows, store=store,
        )  # fmt: skip
        assert end == rows
        out[stored] = (buf, x)
    (a, xa), (b, xb) = out[False], out[True]
    scale = np.ptp(a, axis=0)
    elastic = scale > 1e-12 * scale.max()
    assert np.all(np.abs(b - a)[:, elastic] <= 1e-10 * scale[elastic])
    assert not np.array_equal(a, b)  # interpolated, not integrated
    n = model.n
    assert np.all(np.abs(xb - xa)[n:] <= 1e-10 * np.abs(xa[n:]).max())
