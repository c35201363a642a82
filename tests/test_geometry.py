"""Geometry: radii, the generated tooth profile, contact ratio and contact positions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

import gearvib as gv
from gearvib.geometry import inverse_involute, involute


def closed_form_contact_ratio(z1, z2, m, alpha0, ha=1.0):
    """eps = [sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a sin(alpha0)] / (pi m cos(alpha0))."""
    r1, r2 = m * z1 / 2, m * z2 / 2
    rb1, rb2 = r1 * math.cos(alpha0), r2 * math.cos(alpha0)
    ra1, ra2 = r1 + ha * m, r2 + ha * m
    a = r1 + r2
    num = math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - a * math.sin(alpha0)
    return num / (math.pi * m * math.cos(alpha0))


def test_reference_pair_parameters(pair):
    p, g = pair.pinion, pair.gear
    assert (p.teeth, g.teeth) == (23, 84)
    assert p.module == g.module == 2e-3
    assert math.isclose(math.degrees(p.pressure_angle), 20.0)
    assert p.face_width == g.face_width == 0.020
    assert (p.mass_value, g.mass_value) == (0.22, 1.9)
    assert (p.inertia_value, g.inertia_value) == (4.86e-5, 3.51e-3)
    assert math.isclose(pair.centre_distance, 0.107, rel_tol=1e-12)


def test_reference_contact_ratio(pair):
    # 1.7118: the closed form below, eps = [sqrt(r_a1^2 - r_b1^2) + sqrt(r_a2^2 - r_b2^2)
    # - a sin(alpha0)] / (pi m cos(alpha0)), for the reference pair
    assert pair.contact_ratio == pytest.approx(1.7118, abs=5e-5)
    assert pair.contact_ratio == pytest.approx(
        closed_form_contact_ratio(23, 84, 2e-3, math.radians(20)), rel=1e-12
    )


def test_root_circle_cases(pair):
    # 23 teeth: root circle inside the base circle; 84 teeth: outside. The root circle lies inside
    # the base circle when z < 2 (ha* + c*) / (1 - cos(alpha0)) = 41.45 (20 deg, full depth).
    p, g = pair.pinion, pair.gear
    assert p.root_radius == pytest.approx(20.5e-3)
    assert p.root_radius < p.base_radius
    assert g.root_radius == pytest.approx(81.5e-3)
    assert g.root_radius > g.base_radius
    for gear in (p, g):
        # the involute starts above the base circle, the fillet spans root circle to form circle
        assert gear.base_radius < gear.form_radius < gear.tip_radius
        assert gear.root_radius < gear.form_radius


def test_form_radius_closed_form(pair):
    # r_c = sqrt((r_b tan(a0) - ha* m / sin(a0))^2 + r_b^2) for the full-radius rack: the point of
    # the line of action where the rack's straight flank ends, ha* m from the rack's pitch line
    for gear in (pair.pinion, pair.gear):
        a0 = gear.pressure_angle
        rb = gear.base_radius
        expected = math.hypot(rb * math.tan(a0) - gear.module / math.sin(a0), rb)
        assert gear.form_radius == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("which", ["pinion", "gear"])
def test_profile_is_continuous_and_monotone(pair, which):
    gear = getattr(pair, which)
    prof = gear.profile
    hf, yf = prof.fillet_point(prof.phi_form)
    hi, yi = prof.involute_point(prof.t_form)
    assert hf == pytest.approx(hi, abs=1e-12) and yf == pytest.approx(yi, abs=1e-12)
    x, h = prof.table(400)
    assert x[0] == 0.0
    assert np.all(np.diff(x) > 0), "the centreline coordinate must grow from root to tip"
    assert np.all(np.diff(h) < 0), "the half-thickness must shrink from root to tip"
    # root point on the root circle, tip point on the tip circle
    h0, y0 = prof.fillet_point(prof.phi_root)
    assert math.hypot(h0, y0) == pytest.approx(gear.root_radius, rel=1e-12)
    ht, yt = prof.involute_point(prof.t_tip)
    assert math.hypot(ht, yt) == pytest.approx(gear.tip_radius, rel=1e-12)
    # the derivative used by the quadrature is the derivative of the curve
    phi = np.linspace(prof.phi_root, prof.phi_form, 7)
    d = 1e-7
    num = (prof.fillet_point(phi + d)[1] - prof.fillet_point(phi - d)[1]) / (2 * d)
    np.testing.assert_allclose(prof.fillet_dy(phi), num, rtol=1e-6)
    t = np.linspace(prof.t_form, prof.t_tip, 7)
    num = (prof.involute_point(t + d)[1] - prof.involute_point(t - d)[1]) / (2 * d)
    np.testing.assert_allclose(prof.involute_dy(t), num, rtol=1e-6)


def test_pitch_thickness_matches_rack():
    # The tooth thickness on the pitch circle is pi m / 2 + 2 x m tan(a0).
    for x in (0.0, 0.3):
        gear = gv.Gear(30, 3e-3, profile_shift=x, name="g")
        t = gear.roll_parameter(gear.pitch_radius)
        h, y = gear.profile.involute_point(t)
        half_angle = math.atan2(h, y)
        arc = 2 * half_angle * gear.pitch_radius
        expected = math.pi * 3e-3 / 2 + 2 * x * 3e-3 * math.tan(gear.pressure_angle)
        assert arc == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("teeth", [23, 84, 40])
def test_fillet_is_the_envelope_of_the_rack_tip(teeth):
    """Every fillet point touches the cutter's tip circle at some rolling angle and is never inside it.

    Independent of the construction: the tip-circle centre's path is scanned over all rolling angles.
    """
    gear = gv.Gear(teeth, 2e-3, name="g")
    prof = gear.profile
    rho, depth_c, x_c, rp = prof._rack

    def centre_in_gear_frame(phi):
        cx, cy = x_c + rp * phi, rp - depth_c
        c, s = math.cos(phi), math.sin(phi)
        return c * cx - s * cy, s * cx + c * cy

    for phi0 in np.linspace(prof.phi_root, prof.phi_form, 9):
        h, y = prof.fillet_point(phi0)

        def gap(phi, h=h, y=y):
            cx, cy = centre_in_gear_frame(phi)
            return math.hypot(h - cx, y - cy) - rho

        span = np.linspace(prof.phi_form - 0.3, prof.phi_root + 0.3, 4001)
        gaps = np.array([gap(p) for p in span])
        best = minimize_scalar(
            gap,
            bounds=(span[np.argmin(gaps)] - 1e-3, span[np.argmin(gaps)] + 1e-3),
            method="bounded",
            options={"xatol": 1e-12},
        )
        assert best.fun == pytest.approx(0.0, abs=1e-9 * gear.module / 1e-3)
        assert gaps.min() > -1e-9


@settings(max_examples=40, deadline=None)
@given(
    z1=st.integers(18, 60), z2=st.integers(18, 160), m=st.sampled_from([1e-3, 2e-3, 3.175e-3, 5e-3])
)
def test_contact_ratio_closed_form(z1, z2, m):
    pair = gv.GearPair(gv.Gear(z1, m, name="pinion"), gv.Gear(z2, m, name="gear"))
    expected = closed_form_contact_ratio(z1, z2, m, math.radians(20))
    assert pair.contact_ratio == pytest.approx(expected, rel=1e-12)


def test_pairs_in_contact_from_geometry(pair):
    n = 4000
    angle = np.arange(n) * pair.mesh_angle / n
    cs = pair.contact_positions(angle)
    counts = cs.pairs_in_contact
    assert set(np.unique(counts)) == {1, 2}
    # the fraction of the mesh period with two pairs is eps - 1
    assert np.mean(counts == 2) == pytest.approx(pair.contact_ratio - 1, abs=2 / n)
    # positions lie on the path of contact, radii follow from them
    s = cs.position[cs.in_contact]
    assert s.min() >= pair.s_start - 1e-15 and s.max() <= pair.s_end + 1e-12
    r1 = cs.pinion_radius[cs.in_contact]
    assert r1.max() <= pair.pinion.tip_radius * (1 + 1e-12)
    assert r1.min() >= pair.pinion.form_radius


def test_contact_ratio_above_two_gives_three_pairs():
    # a high addendum and a small pressure angle give eps > 2
    kw = dict(
        pressure_angle=math.radians(14.5), addendum_coefficient=1.2, dedendum_coefficient=1.45
    )
    pair = gv.GearPair(gv.Gear(60, 1e-3, name="pinion", **kw), gv.Gear(90, 1e-3, name="gear", **kw))
    assert pair.contact_ratio > 2
    cs = pair.contact_positions(np.linspace(0, pair.mesh_angle, 500, endpoint=False))
    assert set(np.unique(cs.pairs_in_contact)) == {2, 3}


def test_gear_teeth_over_hunting_period(pair):
    assert pair.hunting_revolutions == math.lcm(23, 84) // 23 == 84
    angle = np.array([0.0, 2 * math.pi, 2 * math.pi * 83])
    cs = pair.contact_positions(angle)
    # pinion tooth 0 enters at each revolution; in revolution r it meets gear tooth (23 r) mod 84
    assert list(cs.gear_tooth[:, 0]) == [0, 23 % 84, (23 * 83) % 84]
    assert np.all(cs.mesh_index[cs.in_contact] >= 0)


def test_operating_pressure_angle_with_shift():
    p = gv.Gear(20, 2e-3, profile_shift=0.4, name="pinion")
    g = gv.Gear(50, 2e-3, profile_shift=0.1, name="gear")
    pair = gv.GearPair(p, g)
    aw = pair.operating_pressure_angle
    lhs = involute(aw)
    rhs = involute(math.radians(20)) + 2 * math.tan(math.radians(20)) * 0.5 / 70
    assert lhs == pytest.approx(rhs, rel=1e-10)
    assert pair.centre_distance > 0.070
    assert inverse_involute(float(involute(0.4))) == pytest.approx(0.4, rel=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(teeth=22.5, module=2e-3), "g.teeth"),
        (dict(teeth=3, module=2e-3), "g.teeth"),
        (dict(teeth=23, module=-1e-3), "g.module"),
        (dict(teeth=23, module=2e-3, pressure_angle=math.radians(50)), "g.pressure_angle"),
        (dict(teeth=23, module=2e-3, face_width=0.0), "g.face_width"),
        (dict(teeth=23, module=2e-3, bore_radius=0.03), "g.bore_radius"),
        (dict(teeth=23, module=2e-3, tip_radius_coefficient=0.6), "g.tip_radius_coefficient"),
        (dict(teeth=23, module=2e-3, mass=-1.0), "g.mass"),
    ],
)
def test_bad_gear_parameters_are_named(kwargs, name):
    with pytest.raises(gv.ParameterError) as info:
        gv.Gear(name="g", **kwargs)
    assert info.value.name == name
    assert name in str(info.value) and "expected" in str(info.value)


def rack_envelope_half_angle(gear, radii, n=20000):
    """The tooth's polar half-angle at ``radii`` [rad] from the rack alone, by brute force.

    Independent of the profile construction: the right side of the rack space (straight flank, tip
    rounding, tip flat), sampled densely, rolls on the pitch circle; at each radius the tooth ends at
    the smallest polar angle that any rack point reaches there, over all rolling angles.
    """
    m, a0 = gear.module, gear.pressure_angle
    rp = gear.pitch_radius
    ha, hf = gear.addendum_coefficient * m, gear.dedendum_coefficient * m
    rho = gear.tip_radius_coefficient * m
    y_ref = rp + gear.profile_shift * m  # the rack's reference line
    y_tip = y_ref - hf
    c0 = math.pi * m / 4 + y_ref * math.tan(a0)  # flank: X = c0 - Y tan(a0)
    yc = y_tip + rho
    xc = (c0 * math.cos(a0) + rho - yc * math.sin(a0)) / math.cos(a0)
    fx, fy = xc - rho * math.cos(a0), yc - rho * math.sin(a0)
    flank_y = np.linspace(fy, y_ref + ha, n)
    arc = np.linspace(math.atan2(fy - yc, fx - xc), -math.pi / 2, n)
    flat = np.linspace(xc, xc + m, n // 4)
    px = np.concatenate([c0 - flank_y * math.tan(a0), xc + rho * np.cos(arc), flat])
    py = np.concatenate([flank_y, yc + rho * np.sin(arc), np.full_like(flat, y_tip)])
    out = []
    for r in radii:
        ok = np.abs(py) <= r * (1 + 1e-12)
        x_, y_ = px[ok], py[ok]
        best = np.inf
        for sign in (1.0, -1.0):
            u = sign * np.sqrt(
                np.maximum(r * r - y_ * y_, 0.0)
            )  # the point's X once the rack has rolled by phi
            z = (u + 1j * y_) * np.exp(1j * (u - x_) / rp)  # into the gear's frame
            best = min(best, float(np.arctan2(z.real, z.imag).min()))
        out.append(best)
    return np.array(out)


@pytest.mark.parametrize(("teeth", "shift"), [(12, 0.0), (8, 0.0), (14, 0.1), (23, 0.0), (40, 0.0)])
def test_profile_is_the_rack_envelope(teeth, shift):
    """The tooth thickness from the root to the tip, the form circle and the undercut neck included,
    against the envelope of rack positions."""
    gear = gv.Gear(teeth, 2e-3, profile_shift=shift, name="pinion")
    prof = gear.profile
    phi = np.linspace(prof.phi_root, prof.phi_form, 13)
    hf, yf = prof.fillet_point(phi)
    t = np.linspace(prof.t_form, prof.t_tip, 7)[:-1]
    hi, yi = prof.involute_point(t)
    neck = np.argmin(hf)
    radii = np.concatenate([np.hypot(hf, yf), np.hypot(hi, yi)])
    ours = np.concatenate([np.arctan2(hf, yf), np.arctan2(hi, yi)])
    envelope = rack_envelope_half_angle(gear, radii)
    # chordal thickness error under 0.05 um (the brute force's sampling)
    np.testing.assert_allclose(2 * radii * (ours - envelope), 0.0, atol=5e-8)
    if prof.undercut:
        # the form circle lies above the base circle, the fillet is continuous there, and the
        # tooth has a neck below it: thinner than at the form circle
        assert gear.form_radius > gear.base_radius
        assert hf[-1] == pytest.approx(hi[0], abs=1e-12)
        assert 0 < neck < len(phi) - 1 and hf[neck] < hf[-1]
        # above the form circle the trochoid lies outside the tooth, below it inside
        above = rack_envelope_half_angle(gear, [gear.form_radius * 1.001])[0]
        r = gear.form_radius * 1.001
        t_r = gear.roll_parameter(r)
        assert above == pytest.approx(gear.base_half_angle - (t_r - math.atan(t_r)), abs=1e-7)
    else:
        assert np.all(np.diff(hf) < 0)


def test_undercut_appears_where_the_rack_reaches_below_the_interference_point():
    # x_min = hf* - rho* (1 - sin a0) - z sin^2(a0) / 2 (ISO 53 rack: 0.87 - z sin^2(a0) / 2)
    a0 = math.radians(20)
    for z in (12, 14, 16, 17, 18, 30):
        rho = 0.25 / (1 - math.sin(a0))
        x_min = 1.25 - rho * (1 - math.sin(a0)) - 0.5 * z * math.sin(a0) ** 2
        below = gv.Gear(z, 2e-3, profile_shift=max(x_min - 0.01, -1.0), name="pinion")
        above = gv.Gear(z, 2e-3, profile_shift=x_min + 0.01, name="pinion")
        assert below.profile.undercut == (x_min - 0.01 > -1.0)
        assert not above.profile.undercut
        assert above.form_radius > above.base_radius


def test_interference_is_refused_with_the_tip_that_causes_it():
    # A 12-tooth pinion against 40 teeth: the gear's tip passes the pinion's base tangency point.
    p = gv.Gear(12, 2e-3, name="pinion")
    with pytest.raises(gv.ParameterError, match="gear.tip_radius") as info:
        gv.GearPair(p, gv.Gear(40, 2e-3, name="gear"))
    assert "involute interference" in str(info.value)
    # a shortened gear addendum cures it; the contact then stays on the pinion's involute
    g = gv.Gear(40, 2e-3, addendum_coefficient=0.6, tip_radius_coefficient=0.38, name="gear")
    pair = gv.GearPair(p, g)
    assert pair.pinion_radius(pair.s_start) >= p.form_radius
    # at 0.75 the tip stays ahead of the tangency point but reaches the undercut fillet
    with pytest.raises(gv.ParameterError, match="pinion.form_radius"):
        gv.GearPair(p, gv.Gear(40, 2e-3, addendum_coefficient=0.75, name="gear"))
    # a 14/14 pair: the tip stays ahead of the tangency point but reaches the undercut fillet
    z14 = gv.Gear(14, 2e-3, name="pinion")
    with pytest.raises(gv.ParameterError, match="pinion.form_radius"):
        gv.GearPair(z14, gv.Gear(14, 2e-3, name="gear"))


def test_pair_errors():
    p = gv.Gear(23, 2e-3, name="pinion")
    with pytest.raises(gv.ParameterError, match="gear.module"):
        gv.GearPair(p, gv.Gear(84, 3e-3, name="gear"))
    with pytest.raises(gv.ParameterError, match="pair.contact_ratio"):
        gv.GearPair(p, gv.Gear(84, 2e-3, name="gear"), centre_distance=0.1086)
    with pytest.raises(gv.ParameterError, match="pair.centre_distance"):
        gv.GearPair(p, gv.Gear(84, 2e-3, name="gear"), centre_distance=0.2)


def test_blank_mass_properties():
    g = gv.Gear(40, 2e-3, bore_radius=0.01, name="g")
    assert g.mass is None
    expected = 7850 * math.pi * (0.04**2 - 0.01**2) * 0.02
    assert g.mass_value == pytest.approx(expected)
    assert g.inertia_value == pytest.approx(0.5 * expected * (0.04**2 + 0.01**2))


def test_grid_contact_matches_general_contact(pair):
    state, index, m_max = pair._contact_on_grid(16, 2)
    general = pair.contact_positions(state.angle)
    np.testing.assert_array_equal(state.in_contact, general.in_contact)
    np.testing.assert_allclose(state.position, general.position, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(state.mesh_index, general.mesh_index)
    assert index.max() == m_max


def test_strings_and_pointed_tips_are_refused():
    with pytest.raises(gv.ParameterError, match="g.module"):
        gv.Gear(23, "0.002", name="g")
    with pytest.raises(gv.ParameterError, match="material.youngs_modulus"):
        gv.Material(youngs_modulus="2e11")
    with pytest.raises(gv.ParameterError, match="g.tip_thickness"):
        gv.Gear(20, 2e-3, profile_shift=1.2, name="g")
