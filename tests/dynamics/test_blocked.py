"""Mesh periods side by side, and the lean record of the accelerations alone.

The blocked kernel (:func:`gearvib.dynamics._kernels.kernel_linear_blocked`) takes the same RK4
steps as the sequential one, with each mesh period's start state from the period's affine map
(:func:`gearvib.dynamics.integrate.period_maps`): the two must agree to rounding on every
signal. ``simulate(outputs="acceleration")`` records the accelerations alone; they must be the
full record's, whichever way the record is made (time-stepped, replayed, point samples).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gearvib as gv
from gearvib import gear_errors as ge
from gearvib.dynamics import IntegrationError, StaticTransmissionError, simulate
from gearvib.dynamics import integrate as itg
from gearvib.dynamics import simulation as sim
from gearvib.errors import ParameterError


@pytest.fixture(scope="module")
def stepped():
    """Grade-6 errors on both gears and a pinion crack: a hunting period longer than the record,
    so it is time-stepped (no replay)."""
    pair = gv.examples.reference_pair()
    errs = [ge.GearErrors.from_grade(g, 6, seed=k) for k, g in enumerate((pair.pinion, pair.gear))]
    ste = StaticTransmissionError.from_gear_errors(pair, *errs)
    return {
        "pair": pair,
        "faults": [gv.RootCrack(depth=1.5e-3, angle=np.radians(45))],
        "transmission_error": ste,
        "duration": 0.2,
    }


def _range(a):
    a = np.asarray(a, float)
    return np.maximum(np.ptp(a, axis=0), 1e-300)


def _close(a, b, rtol):
    return np.max(np.abs(np.asarray(a, float) - np.asarray(b, float)) / _range(a)) <= rtol


def _run(monkeypatch, blocked, **kw):
    monkeypatch.setattr(itg, "BLOCKED", blocked)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(**kw)


@pytest.mark.parametrize("antialias", [True, False])
def test_the_blocked_kernel_takes_the_sequential_steps(monkeypatch, stepped, antialias):
    kw = dict(stepped, antialias=antialias)
    if not antialias:
        kw["fs"] = 20_000.0
    seq = _run(monkeypatch, False, **kw)
    blk = _run(monkeypatch, True, **kw)
    assert seq.metadata["replayed_period_samples"] == 0  # time-stepped
    for name in ("displacement", "velocity", "acceleration", "mesh_force", "dte"):
        a, b = getattr(seq, name), getattr(blk, name)
        assert _close(a, b, 1e-9), name
    # and it is not the same computation made twice: the last digits differ
    assert not np.array_equal(seq.acceleration, blk.acceleration)


def test_a_healthy_record_without_replay_agrees_too(monkeypatch):
    monkeypatch.setattr(sim, "REPLAY", False)
    kw = {"duration": 0.2, "speed_rpm": 1500.0, "torque": 30.0}
    seq = _run(monkeypatch, False, **kw)
    blk = _run(monkeypatch, True, **kw)
    for name in ("displacement", "velocity", "acceleration", "mesh_force"):
        assert _close(getattr(seq, name), getattr(blk, name), 1e-9), name


def test_period_maps_are_the_steps_of_a_mesh_period(stepped):
    """z[g] applied to a state and the period's coefficients is the state after the period's
    steps (the sequential kernel over one mesh period)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate(**dict(stepped, duration=0.05))
    model = r.model
    sched = itg.make_schedule(model)
    maps = itg.step_maps(model, sched, itg.kernel_args(model))
    z = itg.period_maps(maps, sched)
    assert z.shape[0] == maps.classes and z.shape[1] == 2 * model.n
    rng = np.random.default_rng(3)
    x = rng.normal(0, 1e-6, 2 * model.n)
    x[model.n :] *= 1e3
    for mc in range(4):
        one = x.copy()
        itg.run_kernel(model, sched, one, mc, 1, maps=maps)
        two = x.copy()
        itg.run_kernel(
            model, sched, two, mc, 1, maps=maps, blocks=z, out=np.zeros((1, 2 * model.n))
        )
        assert np.allclose(one, two, rtol=0, atol=1e-12 * np.max(np.abs(one)))
    # a settling run (no output) of several mesh periods: the periods' maps alone
    one = x.copy()
    itg.run_kernel(model, sched, one, 3, 40, maps=maps)
    two = x.copy()
    itg.run_kernel(model, sched, two, 3, 40, maps=maps, blocks=z)
    assert np.allclose(one, two, rtol=0, atol=1e-11 * np.max(np.abs(one)))
    assert not np.array_equal(one, x)


def test_no_mesh_period_and_a_wrong_buffer_are_safe(stepped):
    """Zero mesh periods side by side write nothing; a buffer of [q] alone is refused by the
    kernels that write [q, q'] (they write whole rows unchecked)."""
    from gearvib.errors import GearvibError

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = simulate(**dict(stepped, duration=0.05)).model
    sched = itg.make_schedule(model)
    maps = itg.step_maps(model, sched, itg.kernel_args(model))
    z = itg.period_maps(maps, sched)
    x = np.full(2 * model.n, 1e-7)
    out = np.full((4, model.n), np.nan)
    idx, _ = itg.run_kernel(model, sched, x, 10, 0, maps=maps, blocks=z, out=out, out_stop=4)
    assert idx == 0 and np.all(np.isnan(out)) and np.all(x == 1e-7)
    with pytest.raises(GearvibError, match="output buffer"):
        itg.run_kernel(model, sched, x, 0, 1, maps=maps, out=out, out_stop=4)


def test_the_blocked_kernel_reports_a_divergence_as_the_sequential_one(monkeypatch):
    import dataclasses

    pair = gv.examples.reference_pair()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = simulate(pair, duration=0.05).model
    bad = dataclasses.replace(base, damping=base.damping - 5e5 * np.eye(base.n))
    messages = []
    for blocked in (False, True):
        monkeypatch.setattr(itg, "BLOCKED", blocked)
        with pytest.raises(IntegrationError, match=r"at t = [0-9.e-]+ s") as info:
            gv.dynamics.simulate_model(bad, duration=0.5, start="static", settle=0.0)
        messages.append(str(info.value))
    assert messages[0] == messages[1]


@pytest.mark.parametrize(
    "case",
    [
        "time-stepped",
        "replayed",
        "point samples",
        "backlash",
    ],
)
def test_the_lean_record_has_the_full_records_accelerations(stepped, case):
    kw = {
        "time-stepped": stepped,
        "replayed": {"duration": 0.2, "faults": stepped["faults"]},
        "point samples": dict(stepped, antialias=False, fs=20_000.0),
        "backlash": {"duration": 0.2, "backlash": 1e-5},
    }[case]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = simulate(**kw)
        lean = simulate(**kw, outputs="acceleration")
    assert _close(full.acceleration, lean.acceleration, 1e-12)
    assert lean.recorded == ("acceleration",)
    assert lean.displacement is None and lean.velocity is None and lean.mesh_force is None
    assert lean.metadata["outputs"] == "acceleration"
    assert full.metadata["outputs"] == "all"
    assert np.array_equal(full.time, lean.time)


def test_a_lean_response_names_what_it_has(stepped):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lean = simulate(**dict(stepped, duration=0.05), outputs="acceleration")
    assert lean.channel_names() == [f"acc_{d}" for d in lean.dofs]
    assert np.array_equal(lean.channel("acc_y_p"), lean.acceleration[:, lean.dofs.index("y_p")])
    assert lean.channel("sensor").shape == lean.time.shape
    with pytest.raises(ParameterError, match=r"channel = 'dte'.*outputs='all'"):
        lean.channel("dte")
    with pytest.raises(ParameterError, match=r"disp_x_p.*outputs='all'"):
        lean.channel("disp_x_p")
    ds = lean.to_xarray()
    assert set(ds.data_vars) == {"acceleration"}
    assert list(lean.to_pandas().columns) == lean.channel_names()
    s = lean.summary("sensor")
    assert s["rms"] > 0 and np.isnan(s["contact_loss_fraction"])
    from gearvib.measurement import Sensor, measure

    # what the database does with it: the same channel as from the full record
    full = simulate(**dict(stepped, duration=0.05))
    a, b = (measure(r, [Sensor(location="pinion")], seed=1).data for r in (lean, full))
    assert _close(a, b, 1e-12)


def test_a_lean_responses_methods_default_to_the_sensor(stepped):
    """Without ``dte`` recorded, summary / spectrum / to_signal / plot take the sensor's channel
    unless given one; a full response keeps ``dte``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lean = simulate(**dict(stepped, duration=0.05), outputs="acceleration")
        full = simulate(**dict(stepped, duration=0.05))
    assert lean.default_channel == "sensor" and full.default_channel == "dte"
    default, sensor = lean.summary(), lean.summary("sensor")
    assert math.isnan(default.pop("contact_loss_fraction"))
    assert math.isnan(sensor.pop("contact_loss_fraction"))
    assert default == sensor
    assert lean.summary()["channel"] == lean.sensor
    assert full.summary()["channel"] == "dte"
    f, a = lean.spectrum()
    assert np.array_equal(a, lean.spectrum("sensor")[1])
    assert lean.dominant_frequencies() == lean.dominant_frequencies("sensor")
    sig = lean.to_signal()
    assert sig.channels == (lean.sensor,)
    assert np.array_equal(sig.data[:, 0], lean.channel("sensor"))
    assert full.to_signal().channels == ("dte", "mesh_force", full.sensor)
    pytest.importorskip("matplotlib")
    fig = lean.plot()
    assert lean.sensor in fig.axes[0].get_ylabel()


def test_the_lean_record_still_checks_the_mesh_deflection():
    """A load far beyond the contact windows fails with the same error either way."""
    messages = []
    for outputs in ("all", "acceleration"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with pytest.raises(IntegrationError, match="mesh deflection reaches") as info:
                simulate(duration=0.05, torque=2e4, outputs=outputs)
        messages.append(str(info.value).split(":")[0])
    assert messages[0].split(" at t")[0] == messages[1].split(" at t")[0]


@pytest.mark.parametrize("bad", ["velocity", "", 3, None])
def test_outputs_must_be_one_of_the_choices(bad):
    with pytest.raises(ParameterError, match=r"outputs = .* is not allowed: expected 'all' or "):
        simulate(duration=0.05, outputs=bad)


def test_kept_class_maps_are_those_built_afresh(stepped):
    """Another gearbox of the same grade (a sweep's repeat) has other errors but the same step
    maps (an error that varies between mesh periods is not in them): the second model takes
    them all from the first's (the cache), and they equal a fresh build."""
    pair = stepped["pair"]
    errs = [
        ge.GearErrors.from_grade(g, 6, seed=7 + k) for k, g in enumerate((pair.pinion, pair.gear))
    ]
    other = StaticTransmissionError.from_gear_errors(pair, *errs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        first = simulate(**dict(stepped, duration=0.05)).model
        second = simulate(**dict(stepped, duration=0.05, transmission_error=other)).model
    sched = itg.make_schedule(first)

    def build(model, clear):
        if clear:
            itg._CLASS_MAPS.clear()
            itg._PERIOD_MAPS.clear()
        maps = itg.step_maps(model, sched, itg.kernel_args(model))
        return maps, itg.period_maps(maps, sched)

    a, za = build(first, True)
    kept = len(itg._CLASS_MAPS)
    assert kept == a.classes == 3
    b, zb = build(second, False)
    assert len(itg._CLASS_MAPS) == kept  # nothing new: all taken from the first
    assert np.array_equal(a.keys, b.keys)
    c, zc = build(second, True)  # afresh
    for name in ("pt", "r", "at0", "c0", "ate", "ce", "rin", "ain"):
        assert np.array_equal(getattr(b, name), getattr(c, name)), name
    assert np.array_equal(zb, zc)
    assert not np.array_equal(a.ste_phase, b.ste_phase)  # each keeps its own errors' series


def test_a_model_that_differs_does_not_take_kept_maps(stepped):
    """Another load, damping, mean stiffness (the mesh damping follows it) or step grid changes
    every class's digest."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m1 = simulate(**dict(stepped, duration=0.05)).model
        m2 = simulate(**dict(stepped, duration=0.05, torque=25.0)).model
        m3 = simulate(**dict(stepped, duration=0.05, mesh_damping_ratio=0.08)).model
        m4 = simulate(**dict(stepped, duration=0.05, faults=[])).model  # its mean k, its c_m
    sched = itg.make_schedule(m1)
    keys = [itg.step_maps(m, sched, itg.kernel_args(m)).keys for m in (m1, m2, m3, m4)]
    fine = itg.make_schedule(m1, step_factor=0.4)
    keys.append(itg.step_maps(m1, fine, itg.kernel_args(m1)).keys)
    seen = [{k.tobytes() for k in ks} for ks in keys]
    for i in range(len(seen)):
        for j in range(i + 1, len(seen)):
            assert not seen[i] & seen[j], (i, j)
