"""Parameters of the dynamic model (:mod:`gearvib.dynamics.parameters`): validation, the
literature defaults as the one source of defaults, the transmission error's one evaluator."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gearvib.dynamics import LITERATURE_DEFAULTS, DynamicParameters, StaticTransmissionError
from gearvib.dynamics import _kernels as kn
from gearvib.errors import ParameterError


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"support_stiffness": -1.0}, "support_stiffness"),
        ({"support_stiffness": 0.0}, "support_stiffness"),
        ({"support_damping": -5.0}, "support_damping"),
        ({"friction": 0.8}, "friction"),
        ({"mesh_damping_ratio": -0.1}, "mesh_damping_ratio"),
        ({"mesh_damping": -1.0}, "mesh_damping"),
        ({"backlash": -1e-6}, "backlash"),
    ],
)
def test_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ParameterError, match=name) as info:
        DynamicParameters(**kwargs)
    assert "expected" in str(info.value)


def test_defaults_are_the_literature_values():
    fields = {f.name: f.default for f in dataclasses.fields(DynamicParameters)}
    for name, (value, _unit, source) in LITERATURE_DEFAULTS.items():
        assert fields[name] == value, name
        assert source  # each default says where it comes from
    p = DynamicParameters()
    assert p.support_stiffness == (LITERATURE_DEFAULTS["support_stiffness"][0],) * 2


def test_transmission_error_value_and_rate():
    """e = sum a_k cos(k z1 theta + phi_k); at constant speed e' = de/dtheta * omega (checked
    by a central difference), and the kernels' compiled series gives the same values."""
    ste = StaticTransmissionError((2e-6, 5e-7), (0.3, -1.1))
    z1, omega = 23, 188.5
    th = np.linspace(0.0, 0.5, 201)
    e, ed = ste.evaluate(th, z1, omega)
    expected = 2e-6 * np.cos(z1 * th + 0.3) + 5e-7 * np.cos(2 * z1 * th - 1.1)
    np.testing.assert_allclose(e, expected, rtol=0, atol=1e-18)
    np.testing.assert_array_equal(ste.value(th, z1), e)
    d = 1e-7
    num = (ste.value(th + d, z1) - ste.value(th - d, z1)) / (2 * d) * omega
    np.testing.assert_allclose(ed, num, rtol=1e-6, atol=1e-12)
    amp, order, phase = ste.arrays()
    args = kn.KernelArgs(
        *[np.zeros(1)] * 9, 0.0, 0.0, 0.0, 0.0, kn.LINEAR,
        kn.MeshArgs(
            np.zeros((1, 2)), 1, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0,
            0.0, np.zeros(2), np.zeros(2), np.zeros(1), np.zeros(1), np.zeros(8),
        ),
        amp, order, phase, float(z1), omega, np.zeros(1), np.zeros(1), False,
    )  # fmt: skip
    compiled = np.array([kn.ste(args, t) for t in th])
    np.testing.assert_allclose(compiled[:, 0], e, rtol=0, atol=1e-18)
    np.testing.assert_allclose(compiled[:, 1], ed, rtol=1e-12, atol=1e-15)


def test_no_transmission_error_is_zero():
    e, ed = StaticTransmissionError().evaluate(np.arange(5.0), 23, 100.0)
    assert np.all(e == 0) and np.all(ed == 0)
    with pytest.raises(ParameterError, match="phases"):
        StaticTransmissionError((1e-6,), (0.1, 0.2))


def test_a_sampled_error_becomes_its_series_with_fractional_orders():
    """Over the hunting period of a 23/84 pair (84 pinion revolutions), a gear's once-per-turn
    error (order 1/84 of the mesh) and a mesh-harmonic one come back exactly, with their
    phases, as a series the kernels evaluate."""
    z1, r = 23, 84
    th = np.arange(8192) * 2 * np.pi * r / 8192
    e = 4e-6 * np.cos(th * z1 / 84 + 0.3) + 1e-6 * np.cos(2 * z1 * th - 1.1)
    ste = StaticTransmissionError.from_profile(th, e, z1, revolutions=r, terms=10)
    assert ste.period_revolutions == r
    assert ste.orders == pytest.approx((1 / 84, 2.0))
    assert ste.amplitudes == pytest.approx((4e-6, 1e-6))
    assert ste.phases == pytest.approx((0.3, -1.1))
    assert np.allclose(ste.value(th, z1), e, rtol=0, atol=1e-18)
    with pytest.raises(ParameterError, match="orders"):
        StaticTransmissionError((1e-6,), orders=(-1.0,))
    with pytest.raises(ParameterError, match="angle"):
        StaticTransmissionError.from_profile(th**2, e, z1, revolutions=r)


def test_an_error_longer_than_the_stiffness_period_settles_to_the_periodic_response(pair):
    """A gear's once-per-turn error (order 1/84: 84 pinion revolutions) on a healthy pair: the
    kernels take the error at the absolute angle, so the stiffness period stays one revolution
    and the run settles from the periodic state instead; it gives the response of the run
    whose stiffness period spans the error's (the periodic steady state of 84 revolutions),
    to the settling tolerance. Orders that do not repeat over the period are refused."""
    import gearvib as gv

    ste = StaticTransmissionError((5e-6,), orders=(1 / 84,), period_revolutions=84)
    with _quiet():
        # 48 kHz: a revolution is 1600 samples, so both records share their sample times
        kw = {"duration": 0.05, "fs": 48000.0, "transmission_error": ste, "points_per_mesh": 16}
        short = gv.simulate(pair, **kw)
        full = gv.simulate(pair, **kw, revolutions=84)
    assert short.metadata["stiffness_period"] == pytest.approx(1 / 30.0)
    assert full.metadata["stiffness_period"] == pytest.approx(84 / 30.0)
    assert short.metadata["settling_time"] > 0 and full.metadata["settling_time"] == 0
    # the short run records later in the error's period: compare at the same absolute angle
    shift = round((short.metadata["settling_time"] - full.metadata["settling_time"]) * short.fs)
    for name in ("dte", "mesh_force"):
        a = getattr(full, name)
        b = getattr(short, name)
        ref = np.ptp(a)
        assert shift >= 0
        n = a.size - shift
        assert np.max(np.abs(a[shift:] - b[:n])) < 1e-4 * ref, name
    bad = StaticTransmissionError((5e-6,), orders=(1 / 83,), period_revolutions=84)
    with pytest.raises(ParameterError, match="orders"):
        gv.simulate(pair, duration=0.05, transmission_error=bad)


def _quiet():
    import contextlib
    import warnings

    @contextlib.contextmanager
    def cm():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield

    return cm()


def test_a_once_per_turn_error_is_followed_quasi_statically(pair):
    """A pinion's once-per-turn error (order 1/23: its runout) at a low speed: the transmission
    error follows it (the terms are evaluated at the angle from the stiffness period's start,
    not within each mesh period, where the error would repeat every tooth)."""
    import gearvib as gv

    ste = StaticTransmissionError((5e-6,), phases=(0.4,), orders=(1 / 23,))
    with _quiet():
        r = gv.simulate(
            pair,
            duration=0.4,
            speed_rpm=300,
            torque=5,
            transmission_error=ste,
            points_per_mesh=16,
            fs=20000,
        )
    assert r.metadata["kernel"].startswith("step maps")  # the error as the maps' input
    e = ste.value(2 * np.pi * 5.0 * r.time, pair.pinion.teeth)
    dte = r.dte - r.dte.mean()
    assert np.corrcoef(dte, e)[0, 1] > 0.99
    assert np.ptp(dte) == pytest.approx(np.ptp(e), rel=0.15)


def test_step_maps_take_a_tooth_by_tooth_error_exactly(pair, monkeypatch):
    """Grade-6 errors of both gears (a series of fractional orders over the hunting period):
    the step maps, built without the error and given it as an affine input per step (its
    terms carried as phasors), take the direct kernel's steps to rounding."""
    import gearvib as gv
    from gearvib.dynamics import integrate
    from gearvib.gear_errors import GearErrors

    pe = GearErrors.from_grade(pair.pinion, 6, seed=1)
    ge = GearErrors.from_grade(pair.gear, 6, seed=2, runout=20e-6)
    ste = StaticTransmissionError.from_gear_errors(pair, pe, ge, terms=30)
    with _quiet():
        fast = gv.simulate(pair, duration=0.2, transmission_error=ste, points_per_mesh=16)
        monkeypatch.setattr(integrate, "USE_STEP_MAPS", False)
        direct = gv.simulate(pair, duration=0.2, transmission_error=ste, points_per_mesh=16)
    assert fast.metadata["kernel"].startswith("step maps")
    assert direct.metadata["kernel"] == "direct"
    assert np.abs(fast.dte - direct.dte).max() < 1e-10 * np.ptp(direct.dte)
    scale = np.abs(direct.acceleration).max(axis=0)
    assert np.all(np.abs(fast.acceleration - direct.acceleration).max(axis=0) <= 1e-9 * scale)
