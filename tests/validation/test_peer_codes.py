"""The mesh stiffness of published gear sets against a peer code's computation.

The peer is the open rotordynamics code ROSS (``ross-rotordynamics`` 2.3.0,
``ross/gear_element.py``: potential energy method after Ma et al. 2014, the generated trochoid
fillet and involute, Sainsot et al. 2004 for the gear body, Hertz ``pi E L / (4 (1 - nu^2))``,
pairs in contact summed). Its test suite asserts, for a 62/62 pair (module 2 mm, 20 deg, face
20 mm, bore diameter 35 mm, E = 206 GPa, nu = 0.3), the contact ratio 1.7897798668330458 and a
largest mesh stiffness of 419569438.98 N/m (``ross/tests/test_gear_element.py``).

ROSS publishes no figures for the 16/48 set (module 3.175 mm, 16 mm face, bore radius 9.76 mm
on both gears, E = 206.8 GPa, nu = 0.3, 20 deg). The figures below are its algorithm's, run on
that set by an independent re-implementation of the published formulas, which reproduces every
value ROSS's suite asserts for the 62/62 pair exactly.

The conventions differ in one term only. Bending, shear and axial compliance agree to 1e-4: both
integrate the same generated profile with the same sections. The gear body (Sainsot's formula)
takes in gearvib u_f to where the load line crosses the tooth centreline and theta_f from the
generated fillet; ROSS takes u_f as the contact point's height above the root circle and theta_f
from a closed form, [pi/2 + 2 tan(a0) (1 - rho*) + 2 rho* / cos(a0)] / z. Sainsot's formula
evaluated with ROSS's conventions gives ROSS's foundation compliance; with gearvib's it is 6 to
16 % lower, and the mesh stiffness 4 to 5 % higher. ROSS also ignores the 16-tooth pinion's
undercut (gearvib's form circle lies 1.1 um above its base circle there, and the 48-tooth gear's
tip meets the profile 3.4 um above it).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearvib as gv
from gearvib.stiffness import energy
from gearvib.stiffness.mesh import _load_geometry, tooth_compliance

E_16_48 = 206.8e9

# ROSS's algorithm on the 16/48 set at 20 deg: compliances at the pitch point [m/N]
PEER_TERMS = {
    16: {"bending": 2.4755e-10, "shear": 6.7457e-10, "axial": 1.4202e-11, "foundation": 1.4826e-9},
    48: {"bending": 1.1791e-10, "shear": 5.6751e-10, "axial": 1.9489e-11, "foundation": 4.6140e-9},
}
# and its mesh stiffness over a mesh period [N/m]
PEER_MESH = {"max": 2.326014e8, "min": 1.242138e8, "mean": 1.904267e8}
PEER_CONTACT_RATIO_16_48 = 1.623121
# asserted by ROSS's test suite for the 62/62 pair
ROSS_62_CONTACT_RATIO = 1.7897798668330458
ROSS_62_MAX = 419569438.98401976


def _set_16_48():
    steel = gv.Material(youngs_modulus=E_16_48, poisson_ratio=0.3, density=7850.0, name="steel")
    kw = dict(module=3.175e-3, face_width=0.016, bore_radius=9.76e-3, material=steel)
    return gv.GearPair(gv.Gear(16, name="pinion", **kw), gv.Gear(48, name="gear", **kw))


def _pair_62():
    steel = gv.Material(youngs_modulus=206e9, poisson_ratio=0.3, density=7810.0, name="steel")
    kw = dict(module=2e-3, face_width=0.020, bore_radius=17.5e-3, material=steel)
    return gv.GearPair(gv.Gear(62, name="pinion", **kw), gv.Gear(62, name="gear", **kw))


def _peer_theta_f(gear) -> float:
    a0, rho = gear.pressure_angle, gear.tip_radius_coefficient
    return (math.pi / 2 + 2 * math.tan(a0) * (1 - rho) + 2 * rho / math.cos(a0)) / gear.teeth


def test_the_16_tooth_pinion_is_undercut_and_accepted():
    pair = _set_16_48()
    p = pair.pinion
    assert p.profile.undercut
    assert p.base_radius < p.form_radius < pair.pinion_radius(pair.s_start)
    assert pair.contact_ratio == pytest.approx(PEER_CONTACT_RATIO_16_48, abs=1e-6)


def test_bending_shear_and_axial_compliance_agree_with_the_peer():
    pair = _set_16_48()
    for gear in (pair.pinion, pair.gear):
        with pytest.warns(gv.FittedRangeWarning):  # the 48-tooth gear's h_f = 7.4
            c = tooth_compliance(gear, gear.pitch_radius)
        for term in ("bending", "shear", "axial"):
            assert float(c[term]) == pytest.approx(PEER_TERMS[gear.teeth][term], rel=1e-3), term


@pytest.mark.filterwarnings("ignore::gearvib.FittedRangeWarning")
def test_the_foundation_differs_by_the_conventions_only():
    pair = _set_16_48()
    for gear in (pair.pinion, pair.gear):
        geo = _load_geometry(gear, np.array([gear.pitch_radius]), 16)
        r_f = gear.root_radius
        theta = _peer_theta_f(gear)
        with_peer = energy.foundation_compliance(
            geo.y_c - r_f, 2 * r_f * theta, r_f / gear.bore_radius, theta, geo.alpha,
            E_16_48, gear.face_width, warn=False,
        )  # fmt: skip
        peer = PEER_TERMS[gear.teeth]["foundation"]
        assert float(with_peer[0]) == pytest.approx(peer, rel=1e-3)
        ours = float(tooth_compliance(gear, gear.pitch_radius)["foundation"])
        assert 0.80 * peer < ours < 0.96 * peer


@pytest.mark.filterwarnings("ignore::gearvib.FittedRangeWarning")
def test_mesh_stiffness_of_the_16_48_set_against_the_peer():
    k = gv.mesh_stiffness(_set_16_48(), points_per_mesh=256).stiffness
    ours = {"max": k.max(), "min": k.min(), "mean": k.mean()}
    for key, peer in PEER_MESH.items():
        # stiffer by the foundation's conventions (4.3 to 4.6 %)
        assert 1.02 < ours[key] / peer < 1.07, key
    # the shape agrees: single against double contact
    assert ours["max"] / ours["min"] == pytest.approx(PEER_MESH["max"] / PEER_MESH["min"], rel=0.01)


def test_the_62_62_pair_against_ross_test_suite():
    pair = _pair_62()
    assert pair.contact_ratio == pytest.approx(ROSS_62_CONTACT_RATIO, rel=1e-12)
    k = gv.mesh_stiffness(pair, points_per_mesh=256).stiffness
    assert 1.02 < k.max() / ROSS_62_MAX < 1.07
