"""Physics the model must show: quasi-static limit, modes, energy, mesh harmonics, faults."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import find_peaks

import gearvib as gv
from gearvib.dynamics import DynamicParameters, build_model, simulate, simulate_model


def test_quasi_static_limit(pair, healthy):
    """At 30 rpm the mesh follows the load: k_m y = F at every instant (within 0.5 %), so the
    mean deflection is F mean(1/k_m); it is F / mean(k_m) to within the spread of k_m (6 %)."""
    torque = 20.0
    load = torque / pair.pinion.base_radius
    r = simulate(
        pair, mesh=healthy, speed_rpm=30.0, torque=torque, duration=2.0, fs=5000, friction=0.0
    )
    ky = r.mesh_stiffness * r.mesh_deflection
    # away from the jumps (the response rings for ~1 ms after each)
    steady = np.abs(np.gradient(r.mesh_stiffness)) < 1e-6 * r.mesh_stiffness.max()
    assert np.max(np.abs(ky[steady] / load - 1)) < 5e-3
    assert r.mesh_deflection.mean() == pytest.approx(load * np.mean(1 / r.mesh_stiffness), rel=5e-3)
    kmean = r.model.mean_mesh_stiffness
    assert r.mesh_deflection.mean() == pytest.approx(load / kmean, rel=0.08)
    assert r.mesh_force.mean() == pytest.approx(load, rel=2e-3)


def test_eigenfrequencies_are_the_spectral_peaks_of_a_free_response(pair, healthy, constant_model):
    """Constant mean mesh stiffness, no friction, light damping, an impulse: the spectrum of the
    free vibration peaks at the eigenfrequencies of the mean-stiffness system."""
    params = DynamicParameters(friction=0.0, mesh_damping_ratio=0.002, support_damping=5.0)
    model = build_model(pair, healthy, torque=0.0, parameters=params)
    kmean = model.mean_mesh_stiffness
    model = constant_model(model, kmean)
    fn = model.eigenfrequencies()
    x0 = np.zeros(2 * model.n)
    x0[model.n :] = [0.01, 0.01, 0.5, -0.01, 0.004, 0.05]  # velocities [m/s, rad/s]
    r = simulate_model(model, duration=0.2, fs=102_400, start=x0)
    spec = None
    for i in range(model.n):
        f, a = r.spectrum(f"disp_{r.dofs[i]}", window="hann")
        a = a / a.max()
        spec = a if spec is None else np.maximum(spec, a)
    peaks, _ = find_peaks(spec, height=1e-4)
    found = f[peaks]
    for fk in fn:
        assert np.min(np.abs(found - fk)) < max(10.0, 2e-3 * fk), fk


def test_energy_is_conserved_without_damping_and_friction(pair, healthy, constant_model):
    """E = T + U - F.q is constant up to RK4's own dissipation, which falls as h^5 or faster
    (a sign error in any generalised force would make E grow or oscillate at O(1))."""
    params = DynamicParameters(friction=0.0, mesh_damping=0.0, support_damping=0.0)
    model = constant_model(build_model(pair, healthy, torque=20.0, parameters=params), 4e8)
    q0 = model.static_deflection(0.0)
    x0 = np.concatenate([q0 * 1.3, np.zeros(model.n)])
    m, _, k = model.linear_matrices(4e8)
    swing = 0.5 * (q0 * 0.3) @ k @ (q0 * 0.3)
    drift = []
    for factor in (0.2, 0.1):
        r = simulate_model(model, duration=0.05, fs=50_000, start=x0, step_factor=factor)
        q, v = r.displacement, r.velocity
        kinetic = 0.5 * np.einsum("ti,ij,tj->t", v, m, v)
        energy = kinetic + 0.5 * np.einsum("ti,ij,tj->t", q, k, q) - q @ model.force
        drift.append(np.ptp(energy) / swing)
        # the vibration really exchanges energy between kinetic and potential forms
        assert kinetic.max() > 0.3 * swing
    assert drift[1] < 1e-4
    assert drift[0] / drift[1] > 16


def test_healthy_pair_shows_the_mesh_frequency_and_harmonics(pair, healthy, amp_at):
    r = simulate(pair, mesh=healthy, speed_rpm=1800, torque=20.0, duration=1.0)
    fm = 23 * 30.0
    assert r.metadata["mesh_frequency"] == pytest.approx(fm)
    top = r.dominant_frequencies("dte", count=3)
    assert all(abs(f / fm - round(f / fm)) < 1e-3 for f in top)
    assert top[0] == pytest.approx(fm)
    a_mesh = amp_at(r, "dte", fm)
    for k in (2, 3):
        assert amp_at(r, "dte", k * fm) > 1e-3 * a_mesh
    # no shaft-rate sidebands on a healthy pair
    assert amp_at(r, "dte", fm + 30) < 1e-6 * a_mesh


def test_crack_adds_an_impulse_per_revolution_and_30_hz_sidebands(pair, healthy, cracked, amp_at):
    kw = {"speed_rpm": 1800, "torque": 20.0, "duration": 0.5}
    rh = simulate(pair, mesh=healthy, **kw)
    rc = simulate(pair, mesh=cracked, **kw)
    dev = np.abs(rc.dte - rh.dte)
    n_rev = int(round(rc.fs / 30))
    peaks = [
        i * n_rev + int(np.argmax(dev[i * n_rev : (i + 1) * n_rev]))
        for i in range(int(rc.time[-1] * 30))
    ]
    spacing = np.diff(rc.time[peaks])
    assert np.allclose(spacing, 1 / 30, atol=2 / rc.fs)
    fm = 690.0
    for k in (1, 2, 3):
        for side in (-30.0, 30.0):
            a_c = amp_at(rc, "dte", k * fm + side)
            a_h = amp_at(rh, "dte", k * fm + side)
            assert a_c > 100 * a_h
            assert a_c > 1e-3 * amp_at(rc, "dte", fm)
    from gearvib.signal.indicators import kurtosis

    assert kurtosis(rc.dte - rc.dte.mean()) > kurtosis(rh.dte - rh.dte.mean())


def test_pitting_is_a_weaker_repeated_disturbance(pair, healthy, cracked, pitted):
    kw = {"speed_rpm": 1800, "torque": 20.0, "duration": 0.2}
    rh = simulate(pair, mesh=healthy, **kw)
    rc = simulate(pair, mesh=cracked, **kw)
    rp = simulate(pair, mesh=pitted, **kw)
    dc = np.max(np.abs(rc.dte - rh.dte))
    dp = np.abs(rp.dte - rh.dte)
    assert 0 < dp.max() < 0.5 * dc
    n_rev = int(round(rp.fs / 30))
    per_rev = [dp[i * n_rev : (i + 1) * n_rev].max() for i in range(5)]
    assert np.allclose(per_rev, per_rev[0], rtol=0.05)  # the same disturbance every revolution


def test_faults_flow_through_simulate(pair):
    r = simulate(pair, faults=[gv.RootCrack(depth=1.5e-3)], duration=0.1)
    h = simulate(pair, duration=0.1)
    assert np.ptp(r.dte) > np.ptp(h.dte)
    assert "crack" in r.metadata["faults"].lower()


def test_backlash_loses_contact_at_light_load(pair, healthy):
    """A light load, a 1 um profile error near resonance: the linear mesh would pull; with
    backlash the mesh force never pulls and is zero while the teeth are apart."""
    from gearvib.dynamics import StaticTransmissionError

    ste = StaticTransmissionError((1e-6,))
    kw = {
        "mesh": healthy,
        "torque": 0.5,
        "duration": 0.05,
        "speed_rpm": 7500,
        "transmission_error": ste,
    }
    lin = simulate(pair, **kw)
    nl = simulate(pair, backlash=50e-6, antialias=False, **kw)  # exact zeros at points
    assert lin.contact_loss.any()
    assert nl.contact_loss.any()
    apart = nl.contact_loss & (
        nl.mesh_deflection - ste.value(nl.time * 7500 * np.pi / 30, 23) > -50e-6
    )
    assert apart.any()
    assert np.all(nl.mesh_force[apart] == 0)
    assert np.all(np.isfinite(nl.dte))
    # the mean load is still carried
    assert nl.mesh_force.mean() == pytest.approx(0.5 / pair.pinion.base_radius, rel=0.05)


def test_housing_acceleration_is_the_sensor(pair, healthy):
    from gearvib.dynamics import Housing

    r = simulate(pair, mesh=healthy, duration=0.1, housing=Housing())
    assert r.sensor == "acc_y_h"
    a = r.channel("sensor")
    assert np.ptp(a) > 0
    f = r.dominant_frequencies("sensor", count=1)[0]
    assert abs(f / 690 - round(f / 690)) < 1e-3


def test_missing_tooth_separates_and_reengages_with_backlash(pair):
    """k_m of the pairs in their windows reaches 0 in the missing tooth's single-contact zone:
    at 1 N m the neighbours touch beyond their windows only near the zone's ends, the teeth part
    in its middle, carry no drive-flank force while apart, and re-engage (drive or back flank)
    without blowing up."""
    b = 50e-6
    r = simulate(
        pair, faults=[gv.MissingTooth()], torque=1.0, duration=0.1, backlash=b, antialias=False
    )  # point samples: the contact law at the samples
    assert np.all(np.isfinite(r.displacement))
    zero_k = r.mesh_stiffness == 0
    assert zero_k.any()
    assert r.contact_loss[zero_k].any() and (~r.contact_loss[zero_k]).any()
    apart = r.contact_loss & (r.mesh_deflection > -b)
    assert np.all(r.mesh_force[apart] == 0)
    assert np.all(r.mesh_force[r.mesh_deflection > 0] >= 0)  # a contact never pulls
    assert (~r.contact_loss).mean() > 0.5  # it re-engages: in contact most of the time


def test_a_missing_tooth_is_carried_beyond_the_windows_at_the_default_load(pair):
    """At 20 N m the neighbours of a missing tooth close their tip corners beyond their windows
    and carry the load (the model failed with free flight before): no contact loss, the mean
    mesh force is the torque's, and the mesh deflection's jump over the gap is the quasi-static
    one of :func:`gearvib.loaded_transmission_error` (the same corner gaps) at a low speed."""
    from gearvib.dynamics.model import ContactLossWarning

    with pytest.warns(ContactLossWarning):
        r = simulate(pair, faults=[gv.MissingTooth(tooth=3)], torque=20.0, duration=0.2)
    assert not r.contact_loss.any()
    rbp = pair.pinion.base_radius
    assert r.mesh_force.mean() == pytest.approx(20.0 / rbp, rel=0.01)
    ms = gv.mesh_stiffness(pair, faults=[gv.MissingTooth(tooth=3)])
    lte = gv.loaded_transmission_error(ms, 20.0)
    slow = simulate(
        pair, mesh=ms, torque=20.0, speed_rpm=60.0, duration=1.0, fs=20000.0, backlash=50e-6
    )
    # one revolution at 60 rpm, far below the mesh modes: quasi-static
    assert slow.mesh_deflection.max() == pytest.approx(lte.te.max(), rel=0.05)
    assert np.median(slow.mesh_deflection) == pytest.approx(np.median(lte.te), rel=0.05)


def test_zero_mesh_stiffness_enables_contact_loss_and_stops_on_free_flight(pair):
    """Without backlash a k_m of 0 switches to one-sided contact (with a warning); at 2 N m the
    neighbours beyond their windows keep the gears in contact over only part of the gap, and
    with no back flank they part and meet again: the run finishes, with contact loss."""
    from gearvib.dynamics.model import ContactLossWarning

    with pytest.warns(ContactLossWarning):
        r = simulate(pair, faults=[gv.MissingTooth()], torque=2.0, duration=0.1)
    assert np.all(np.isfinite(r.dte)) and r.contact_loss.any()
    r = simulate(pair, faults=[gv.MissingTooth()], torque=5.0, duration=0.1, backlash=50e-6)
    assert np.all(np.isfinite(r.dte))


def test_no_false_shaft_order_sidebands_around_the_first_mesh_harmonic(pair, healthy, cracked):
    """The first mesh harmonic of the pinion acceleration is 65 dB below its largest: lines
    folded onto shaft orders near it (780 Hz = 690 + 3 x 30 Hz came from mesh harmonic 1782
    beside a null of the interval average) looked like a crack's sidebands. With triangle
    averages the healthy pair's are 2000 times below the cracked pair's."""
    h = simulate(pair, mesh=healthy, duration=1.0)
    c = simulate(pair, mesh=cracked, duration=1.0)

    def sidebands(r):
        a = np.abs(np.fft.rfft(r.channel("acc_y_p")))
        return np.array([a[690 + s * 30] for s in (-3, -2, -1, 1, 2, 3)])

    assert np.all(sidebands(h) < 1e-3 * sidebands(c))


def test_extended_contact_follows_the_quasi_static_loaded_te_of_healthy_gears(pair, healthy):
    """``extended_contact=True`` on the healthy pair at 200 N m and 60 rpm: the pairs close
    beyond their windows, and the mesh deflection's peak-to-peak is the extended loaded TE's
    (7.6 um, measured 7.9), half the nominal windows' (16 um); its median the loaded TE's."""
    torque = 200.0
    lte = gv.loaded_transmission_error(healthy, torque)
    nominal = gv.loaded_transmission_error(healthy, torque, extended=False)
    r = simulate(
        pair, mesh=healthy, torque=torque, speed_rpm=60.0, duration=1.0, fs=20000.0,
        backlash=50e-6, extended_contact=True,
    )  # fmt: skip
    assert np.ptp(r.mesh_deflection) == pytest.approx(lte.peak_to_peak, rel=0.1)
    assert np.ptp(r.mesh_deflection) < 0.6 * nominal.peak_to_peak
    assert np.median(r.mesh_deflection) == pytest.approx(np.median(lte.te), rel=0.01)
    with pytest.raises(gv.ParameterError, match="extended_contact"):
        gv.DynamicParameters(extended_contact=True)  # needs a backlash


def test_tip_relief_follows_the_loaded_te_and_calms_the_mesh(pair, healthy):
    """Tip relief in the dynamics: at 60 rpm the mesh deflection follows the quasi-static loaded
    TE of :func:`gearvib.loaded_transmission_error` with the same reliefs (to 0.05 um rms, below
    the mesh modes: low-passed at 300 Hz); a relief sized for the load flattens it to a quarter
    of the unrelieved pair's; at 1800 rpm it lowers the dynamic mesh force's fluctuation to a
    fifth, with the same mean. A parabolic relief larger than the design's runs too."""
    from scipy.signal import butter, sosfiltfilt

    torque, fs = 20.0, 20000.0
    design = gv.TipRelief.design(healthy, torque)
    sos = butter(6, 300.0, fs=fs, output="sos")
    core = slice(2000, -2000)
    kw = dict(mesh=healthy, torque=torque, speed_rpm=60.0, duration=1.0, fs=fs)
    plain = sosfiltfilt(sos, simulate(pair, **kw).mesh_deflection)
    for relief in (design, gv.TipRelief(2 * design.amount)):
        lte = gv.loaded_transmission_error(
            healthy, torque, pinion_relief=relief, gear_relief=relief
        )
        r = simulate(pair, pinion_relief=relief, gear_relief=relief, **kw)
        d = sosfiltfilt(sos, r.mesh_deflection)
        theta = np.mod(r.pinion_angle(), 2 * np.pi)
        ref = sosfiltfilt(sos, np.interp(theta, lte.angle, lte.te, period=2 * np.pi))
        assert np.sqrt(np.mean((d - ref)[core] ** 2)) < 0.05e-6
        if relief is design:
            assert np.ptp(d[core]) < 0.25 * np.ptp(plain[core])
        else:  # an over-relieved pair: the TE rises again, as the loaded TE's
            assert np.ptp(d[core]) == pytest.approx(lte.peak_to_peak, rel=0.1)
    fast = dict(mesh=healthy, torque=torque, duration=0.2)
    base = simulate(pair, **fast)
    relieved = simulate(pair, pinion_relief=design, gear_relief=design, **fast)
    assert relieved.mesh_force.std() < 0.2 * base.mesh_force.std()
    assert relieved.mesh_force.mean() == pytest.approx(base.mesh_force.mean(), rel=5e-3)
    big = gv.TipRelief(5e-6, shape="parabolic")
    r = simulate(pair, pinion_relief=big, gear_relief=big, **fast)
    assert np.all(np.isfinite(r.dte)) and not r.contact_loss.any()
    with pytest.raises(gv.ParameterError, match="pinion_relief"):
        gv.DynamicParameters(pinion_relief="5um")
