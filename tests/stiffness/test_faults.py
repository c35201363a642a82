"""Tooth faults: analytical section checks, physical properties, combinations, errors."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gearvib as gv
from gearvib.stiffness import energy
from gearvib.stiffness.faults import LIGAMENT_LIMIT, FaultyTooth, _Crack, _Cut

DEG = math.pi / 180


pytestmark = pytest.mark.filterwarnings("ignore::gearvib.errors.FittedRangeWarning")


def faulty(pair, *faults, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        return gv.mesh_stiffness(pair, faults=list(faults), **kw)


# -- sections against closed forms -------------------------------------------------------------
def test_crack_sections_follow_wu_2008():
    L = 0.02
    y = np.array([[1.0, 2.0, 3.0, 4.0]]) * 1e-3
    h = np.array([[2.5, 2.2, 1.9, 0.4]]) * 1e-3
    crack = _Crack(y0=1.5e-3, h0=2.4e-3, penetration=1.0e-3, z1=0.0, z2=L, shape="uniform")
    area, second = FaultyTooth.build([crack], L).sections(y, h)
    h_q = 1.4e-3
    # below the start: full; above with h_x > h_q: (h_x + h_q); above with h_x <= h_q: full
    expect_a = np.array([2 * 2.5e-3, 2.2e-3 + h_q, 1.9e-3 + h_q, 2 * 0.4e-3]) * L
    expect_i = (
        np.array([(2 * 2.5e-3) ** 3, (2.2e-3 + h_q) ** 3, (1.9e-3 + h_q) ** 3, (2 * 0.4e-3) ** 3])
        * L
        / 12
    )
    np.testing.assert_allclose(area[0], expect_a, rtol=1e-12)
    np.testing.assert_allclose(second[0], expect_i, rtol=1e-12)


def test_pit_sections_follow_parallel_axis_formula():
    """Liang et al. (2016) / the study (*Modeling and Fault Analysis of Spur Gear Dynamics*,
    section 2.3): dI = dL d^3/12 + A dA (h - d/2)^2 / (A - dA)."""
    L, w_s, d = 0.02, 4e-3, 1e-3
    h = np.array([[2.0e-3, 1.6e-3]])
    y = np.array([[1.0e-3, 2.0e-3]])
    cut = _Cut(0.5e-3, 3e-3, 0.0, 0.0, 8e-3, 12e-3, d)
    area, second = FaultyTooth.build([cut], L).sections(y, h)
    a_full, i_full = energy.section_properties(h, L)
    d_a = w_s * d
    d_i = w_s * d**3 / 12 + a_full * d_a * (h - d / 2) ** 2 / (a_full - d_a)
    np.testing.assert_allclose(area, a_full - d_a, rtol=1e-12)
    np.testing.assert_allclose(second, i_full - d_i, rtol=1e-12)


def test_pit_shortens_the_contact_line_exactly(pair):
    pit = gv.Pit(length=0.5e-3, width=4e-3, depth=0.3e-3)
    s_pitch = np.array([pair.s_pitch])
    k0, p0 = gv.stiffness.pair_stiffness(pair, s_pitch, terms=True)
    k1, p1 = gv.stiffness.pair_stiffness(pair, s_pitch, terms=True, faults=[pit])
    assert p1["hertz"][0] == pytest.approx(p0["hertz"][0] * 20 / 16, rel=1e-12)
    assert p1["pinion_foundation"][0] == pytest.approx(
        p0["pinion_foundation"][0] * 20 / 16, rel=1e-12
    )
    assert p1["gear_foundation"][0] == pytest.approx(p0["gear_foundation"][0], rel=1e-12)
    assert k1[0] < k0[0]


# -- physical properties -------------------------------------------------------------------------
FAULTS = [
    gv.RootCrack(depth=1.5e-3),
    gv.RootCrack(depth=1e-3, width=8e-3, shape="parabolic"),
    gv.Pit(length=0.7e-3, width=4e-3, depth=1e-3),
    gv.Pit(length=1e-3, width=1e-3, depth=0.5e-3, shape="circular"),
    gv.Pitting(area_fraction=0.1, seed=3),
    gv.Spall(length=2e-3, depth=0.5e-3),
    gv.Chipping(),
    gv.BrokenTooth(radius=22.5e-3),
    gv.MissingTooth(),
]


@pytest.mark.parametrize("fault", FAULTS, ids=lambda f: f.label())
def test_fault_lowers_stiffness_only_in_its_contact_interval(pair, healthy, fault):
    ms = faulty(pair, fault)
    interval = ms.contact_interval("pinion", 0)
    assert np.all(ms.stiffness <= healthy.stiffness * (1 + 1e-12))
    np.testing.assert_array_equal(ms.stiffness[~interval], healthy.stiffness[~interval])
    assert np.any(ms.stiffness[interval] < healthy.stiffness[interval] * (1 - 1e-6))


def _interval_mean(ms):
    return ms.stiffness[ms.contact_interval()].mean()


def test_monotone_in_crack_depth(pair):
    means = [
        _interval_mean(faulty(pair, gv.RootCrack(depth=q * 1e-3)))
        for q in (0.25, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
    ]
    assert np.all(np.diff(means) < 0)


def test_crack_past_centreline_is_continuous(pair):
    crack = gv.RootCrack(depth=1e-3)
    h0, _ = crack.start_point(pair.pinion)
    q_centre = h0 / math.sin(45 * DEG)
    below = _interval_mean(faulty(pair, gv.RootCrack(depth=q_centre * 0.999)))
    above = _interval_mean(faulty(pair, gv.RootCrack(depth=q_centre * 1.001)))
    assert above < below
    assert above == pytest.approx(below, rel=2e-3)


def test_monotone_in_pit_length_width_and_area(pair):
    by_length = [
        _interval_mean(faulty(pair, gv.Pit(length=a * 1e-3, width=4e-3, depth=1e-3)))
        for a in (0.3, 0.5, 0.7, 0.9, 1.2)
    ]
    by_width = [
        _interval_mean(faulty(pair, gv.Pit(length=0.5e-3, width=f * 20e-3, depth=1e-3)))
        for f in (0.1, 0.2, 0.4, 0.6, 0.8)
    ]
    by_area = [
        _interval_mean(faulty(pair, gv.Pitting(area_fraction=a, seed=7))) for a in (0.05, 0.15, 0.3)
    ]
    for seq in (by_length, by_width, by_area):
        assert np.all(np.diff(seq) < 0), seq


def test_partial_cracks_are_weaker_than_through_cracks(pair):
    full = _interval_mean(faulty(pair, gv.RootCrack(depth=2e-3)))
    shapes = [
        _interval_mean(faulty(pair, gv.RootCrack(depth=2e-3, width=10e-3, shape=s)))
        for s in ("uniform", "linear", "parabolic")
    ]
    assert full < shapes[0]
    assert shapes[0] < shapes[2] < shapes[1]  # parabolic front keeps more depth than linear


def test_broken_tooth_loses_contact_above_the_break_only(pair, healthy):
    r = 22.5e-3
    ms = faulty(pair, gv.BrokenTooth(radius=r))
    radius = ms.contact.pinion_radius[:, 0]
    above = ms.contact.in_contact[:, 0] & (radius > r)
    below = ms.contact.in_contact[:, 0] & (radius < r)
    assert np.all(ms.pair_stiffness[above, 0] == 0)
    np.testing.assert_allclose(
        ms.pair_stiffness[below, 0], healthy.pair_stiffness[below, 0], rtol=1e-12
    )


def test_missing_tooth_opens_the_mesh_in_single_contact(pair, healthy):
    ms = faulty(pair, gv.MissingTooth(tooth=4))
    interval = ms.contact_interval("pinion", 4)
    assert np.all(ms.pair_stiffness[interval, 4] == 0)
    assert ms.stiffness.min() == 0  # contact ratio < 2: somewhere only the missing tooth meshed
    # the missing tooth is the same as a tooth broken at the root
    np.testing.assert_array_equal(ms.stiffness, faulty(pair, gv.BrokenTooth(tooth=4)).stiffness)


def test_faults_combine_on_one_tooth_and_across_teeth(pair, healthy):
    crack = gv.RootCrack(depth=1.5e-3)
    pit = gv.Pit(length=0.7e-3, width=4e-3, depth=1e-3)
    both = faulty(pair, crack, pit)
    assert _interval_mean(both) < min(
        _interval_mean(faulty(pair, crack)), _interval_mean(faulty(pair, pit))
    )
    # faults on separate teeth act in separate contact intervals
    far = gv.RootCrack(depth=1.5e-3, tooth=10)
    two = faulty(pair, crack, far)
    w0, w10 = two.contact_interval("pinion", 0), two.contact_interval("pinion", 10)
    np.testing.assert_array_equal(two.stiffness[w0], faulty(pair, crack).stiffness[w0])
    np.testing.assert_array_equal(two.stiffness[w10], faulty(pair, far).stiffness[w10])


def test_gear_fault_spans_the_hunting_period(pair, healthy):
    ms = faulty(pair, gv.RootCrack(depth=1.5e-3, gear="gear", tooth=5))
    assert ms.revolutions == pair.hunting_revolutions == 84
    interval = ms.contact_interval("gear", 5)
    # the gear tooth meets the pinion once per gear revolution: 23 times in 84 pinion turns
    starts = np.flatnonzero(interval & ~np.roll(interval, 1))
    assert starts.size == 23
    tiled = np.tile(healthy.stiffness, 84)
    assert np.all(ms.stiffness[interval] < tiled[interval])
    np.testing.assert_array_equal(ms.stiffness[~interval], tiled[~interval])
    summary = ms.contact_interval_summary(healthy, "gear", 5)
    assert summary["min_change"] < 0 and summary["mean_change"] < 0


def test_the_window_names_are_deprecated(pair, healthy):
    """``window`` and ``window_summary`` were the names of the contact interval's methods."""
    ms = faulty(pair, gv.RootCrack(depth=1.5e-3))
    with pytest.warns(DeprecationWarning, match="contact_interval"):
        np.testing.assert_array_equal(ms.window("pinion", 0), ms.contact_interval("pinion", 0))
    with pytest.warns(DeprecationWarning, match="contact_interval_summary"):
        assert ms.window_summary(healthy) == ms.contact_interval_summary(healthy)


def test_pitting_is_reproducible_and_seeded(pair):
    a = gv.Pitting(area_fraction=0.15, seed=11).placed_pits(pair)
    b = gv.Pitting(area_fraction=0.15, seed=11).placed_pits(pair)
    c = gv.Pitting(area_fraction=0.15, seed=12).placed_pits(pair)
    assert a == b and a != c
    area = sum(p.length * p.width for p in a)
    flank = (
        pair.pinion.face_width
        * 0.5
        * pair.pinion.base_radius
        * (
            pair.pinion.profile.t_tip**2
            - pair.pinion.roll_parameter(pair.pinion_radius(pair.s_start)) ** 2
        )
    )
    assert area == pytest.approx(0.15 * flank, rel=0.05)


# -- errors -------------------------------------------------------------------------------------
def test_crack_without_ligament_is_refused(pair):
    crack = gv.RootCrack(depth=1e-3)
    h0, _ = crack.start_point(pair.pinion)
    h_tip = pair.pinion.tip_half_thickness
    q_max = (h0 + h_tip * (1 - 2 * LIGAMENT_LIMIT)) / math.sin(45 * DEG)
    faulty(pair, gv.RootCrack(depth=q_max * 0.99))
    with pytest.raises(gv.ParameterError, match="BrokenTooth") as info:
        faulty(pair, gv.RootCrack(depth=q_max * 1.01))
    assert info.value.name == "crack.depth"


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: gv.RootCrack(depth=-1e-3), "crack.depth"),
        (lambda: gv.RootCrack(depth=1e-3, angle=95 * DEG), "crack.angle"),
        (lambda: gv.RootCrack(depth=1e-3, shape="wavy"), "crack.shape"),
        (lambda: gv.Pit(length=0.5e-3, width=-1e-3, depth=1e-3), "pit.width"),
        (lambda: gv.Pit(length=0.5e-3, width=1e-3, depth=0.0), "pit.depth"),
        (lambda: gv.Pitting(area_fraction=0.9), "pitting.area_fraction"),
        (lambda: gv.RootCrack(depth=1e-3, gear="wheel"), "crack.gear"),
        (lambda: gv.RootCrack(depth=1e-3, tooth=-1), "crack.tooth"),
    ],
)
def test_bad_fault_fields_are_named(make, name):
    with pytest.raises(gv.ParameterError) as info:
        make()
    assert info.value.name == name


@pytest.mark.parametrize(
    ("fault", "name"),
    [
        (gv.Pit(length=0.5e-3, width=25e-3, depth=1e-3), "pit.width"),
        (gv.Pit(length=0.5e-3, width=4e-3, depth=1e-3, radius=30e-3), "pit.radius"),
        (gv.Pit(length=4e-3, width=4e-3, depth=1e-3), "pit.length"),
        (gv.Pit(length=0.5e-3, width=4e-3, depth=1e-3, face_position=19e-3), "pit.face_position"),
        (gv.Pit(length=0.5e-3, width=4e-3, depth=3.5e-3), "pit.depth"),
        (gv.RootCrack(depth=1e-3, tooth=23), "crack.tooth"),
        (gv.RootCrack(depth=1e-3, width=30e-3), "crack.width"),
        (gv.BrokenTooth(radius=40e-3), "broken.radius"),
    ],
)
def test_faults_that_do_not_fit_the_tooth_are_named(pair, fault, name):
    with pytest.raises(gv.ParameterError) as info:
        faulty(pair, fault)
    assert info.value.name == name


@pytest.mark.parametrize(
    ("fault", "name"),
    [
        (gv.RootCrack(depth=1e-3, width=math.nan), "crack.width"),
        (gv.RootCrack(depth=1e-3, face_start=25e-3), "crack.face_start"),
        (
            gv.Pit(length=0.5e-3, width=4e-3, depth=1e-3, face_position=math.nan),
            "pit.face_position",
        ),
        (gv.BrokenTooth(radius=24e-3, face_start=25e-3), "broken.face_start"),
        (gv.Chipping(width=30e-3), "chipping.width"),
    ],
)
def test_non_finite_or_off_face_extents_are_refused(pair, fault, name):
    with pytest.raises(gv.ParameterError) as info:
        faulty(pair, fault)
    assert info.value.name == name


def test_strings_are_not_numbers():
    with pytest.raises(gv.ParameterError, match="crack.depth"):
        gv.RootCrack(depth="0.001")
    with pytest.raises(gv.ParameterError, match="pitting.seed"):
        gv.Pitting(area_fraction=0.1, seed="a")


def test_positions_off_the_path_are_refused(pair):
    with pytest.raises(gv.ParameterError, match="path of contact"):
        gv.stiffness.pair_stiffness(pair, [pair.s_start, 1.0])
    with pytest.raises(gv.ParameterError, match="contact radius"):
        gv.stiffness.tooth_compliance(pair.pinion, 0.015)
    with pytest.raises(gv.ParameterError, match="path of contact"):
        gv.stiffness.pair_stiffness(pair, [math.nan])


@pytest.mark.parametrize(
    "fault",
    [
        gv.RootCrack(depth=0.3e-3),
        gv.RootCrack(depth=1.5e-3),
        gv.RootCrack(depth=3e-3),
        gv.RootCrack(depth=1.5e-3, width=10e-3, shape="linear"),
        gv.Pit(length=0.7e-3, width=4e-3, depth=1e-3),
        gv.BrokenTooth(radius=22.5e-3, width=8e-3),
    ],
    ids=lambda f: f.label(),
)
def test_faulty_quadrature_matches_adaptive_quadrature(pair, fault):
    """The rule is split where the faulty sections jump, so it keeps the healthy accuracy."""
    from gearvib.stiffness.adaptive import adaptive_tooth_compliance

    gear = pair.pinion
    ft = FaultyTooth.build(fault._primitives(pair), gear.face_width)
    radii = np.linspace(gear.form_radius * 1.001, gear.tip_radius * 0.999, 4)
    fast = gv.stiffness.tooth_compliance(gear, radii, faulty=ft, warn=False)
    tol = 1e-6 if fault.kind != "crack" or fault.shape == "uniform" else 1e-3
    for i, r in enumerate(radii):
        adaptive = adaptive_tooth_compliance(gear, r, faulty=ft, epsrel=1e-10)
        for term, value in adaptive.items():
            assert fast[term][i] == pytest.approx(value, rel=tol), (term, r)


def test_mismatched_faces_meet_in_the_middle():
    """A 20 mm pinion against a 5 mm gear: only the middle 5 mm of the pinion carries load."""
    pinion = gv.Gear(23, 2e-3, face_width=0.020, bore_radius=0.010, name="pinion")
    gear = gv.Gear(84, 2e-3, face_width=0.005, bore_radius=0.025, name="gear")
    pair = gv.GearPair(pinion, gear)
    healthy = faulty(pair)
    interval = healthy.contact_interval()
    outside = faulty(pair, gv.Pit(length=0.5e-3, width=6e-3, depth=0.5e-3, face_position=3e-3))
    across = faulty(pair, gv.Pit(length=0.5e-3, width=6e-3, depth=0.5e-3, face_position=10e-3))
    on_pit = across.contact.in_contact[:, 0] & (across.pair_stiffness[:, 0] == 0)
    assert on_pit.any()  # the pit covers the whole common face: contact lost there
    # a pit outside the common face only weakens the tooth's sections, never the contact line
    assert np.all(outside.pair_stiffness[interval, 0] > 0)
    assert np.all(outside.stiffness <= healthy.stiffness * (1 + 1e-12))


def test_disjoint_pits_closed_form_equals_strips(pair):
    """Many non-overlapping pits are evaluated by exact moments of the removed rectangles; the
    result is that of the strip-by-strip evaluation."""
    ft = FaultyTooth.build(gv.Pitting(area_fraction=0.2, seed=5)._primitives(pair), 0.02)
    assert ft._disjoint_pits
    s = np.linspace(pair.s_start, pair.s_end, 60)
    t = pair.pinion.roll_parameter(pair.pinion_radius(s))
    y, h, _ = pair.pinion.profile.quadrature(t, 16)
    fast = ft.sections(y, h), ft.contact_width(t)
    ft.__dict__["_disjoint_pits"] = False  # force the strip evaluation
    slow = ft.sections(y, h), ft.contact_width(t)
    np.testing.assert_allclose(fast[0][0], slow[0][0], rtol=1e-12)
    np.testing.assert_allclose(fast[0][1], slow[0][1], rtol=1e-12)
    np.testing.assert_allclose(fast[1], slow[1], rtol=1e-12, atol=1e-15)
    # two overlapping pits take the strip path
    both = [
        gv.Pit(length=0.5e-3, width=4e-3, depth=1e-3),
        gv.Pit(length=0.5e-3, width=4e-3, depth=0.5e-3, face_position=11e-3),
    ]
    prims = [p for f in both for p in f._primitives(pair)]
    assert not FaultyTooth.build(prims, 0.02)._disjoint_pits
