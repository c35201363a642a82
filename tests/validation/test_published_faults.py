"""Crack-induced stiffness reductions against Chen & Shao (2011).

Source: Chen, Z., & Shao, Y. (2011), Eng. Fail. Anal. 18:2149-2164, Table 3, as reproduced by a
public MATLAB script (the paper itself could not be read here): 30/25 teeth, m = 2 mm, L = 20 mm,
E = 200 GPa, nu = 0.3, bores 7.6 / 6.5 mm; minimum single-pair stiffness 1.52e8 N/m healthy,
1.47e8 with a crack 0.3 mm deep at 33 deg (-3.3 %), 1.38e8 with 0.66 mm at 70 deg (-9.2 %).

What the source supports. Its model is the classical one (Tian 2004; Liang et al. 2014): the
involute from the base circle and, below it, a straight segment of the base circle's
half-thickness down to the root circle, with the crack starting at the root. gearvib integrates the
real generated fillet, which is much thicker near the root, so a root crack weakens it less. We
therefore check (1) the ordering of the two cracks, (2) that both models give reductions of the
source's order (below 15 %), and (3) that for the deeper crack the source's value lies between
gearvib's generated-profile result and the same crack model on the classical profile, computed
here. For the shallow 0.3 mm crack both models give less than the source's -3.3 %: gearvib
-0.3 %, classical profile -1.9 %; that difference is reported, not hidden.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearvib as gv
from gearvib.stiffness import energy
from gearvib.stiffness.faults import FaultyTooth, _Crack
from gearvib.stiffness.mesh import _hertz

pytestmark = pytest.mark.filterwarnings("ignore::gearvib.errors.FittedRangeWarning")

DEG = math.pi / 180
SOURCE = {"healthy": 1.52e8, (0.3e-3, 33): 1.47e8, (0.66e-3, 70): 1.38e8}


@pytest.fixture(scope="module")
def chen_shao_pair():
    """Chen & Shao's 30/25-tooth pair (not the reference pair of the ``pair`` fixture)."""
    steel = gv.Material(200e9, 0.3, 7850)
    return gv.GearPair(
        gv.Gear(30, 2e-3, face_width=0.02, bore_radius=7.6e-3, material=steel, name="pinion"),
        gv.Gear(25, 2e-3, face_width=0.02, bore_radius=6.5e-3, material=steel, name="gear"),
    )


def classical_tooth(gear, radius, crack=None, order=40):
    """Tooth compliance on the classical profile (straight segment below the base circle)."""
    xg, wg = np.polynomial.legendre.leggauss(order)
    rb, a2, rf, width = gear.base_radius, gear.base_half_angle, gear.root_radius, gear.face_width
    e, g = gear.material.youngs_modulus, gear.material.shear_modulus
    prof = gear.profile
    t = gear.roll_parameter(radius)
    h_c, y_c = prof.involute_point(t)
    alpha = t - a2
    ti = 0.5 * t[:, None] * (xg[None, :] + 1)
    hi, yi = prof.involute_point(ti)
    wi = 0.5 * t[:, None] * wg[None, :] * prof.involute_dy(ti)
    n = t.size
    h_s = rb * math.sin(a2)
    y_root = math.sqrt(rf**2 - h_s**2) if rf < rb else float(prof.involute_point(0.0)[1])
    if rf < rb:
        yb = rb * math.cos(a2)
        ys, ws = 0.5 * (yb - y_root) * xg + 0.5 * (yb + y_root), 0.5 * (yb - y_root) * wg
        y = np.concatenate([np.broadcast_to(ys, (n, order)), yi], axis=1)
        h = np.concatenate([np.full((n, order), h_s), hi], axis=1)
        w = np.concatenate([np.broadcast_to(ws, (n, order)), wi], axis=1)
    else:
        y, h, w = yi, hi, wi
    if crack is None:
        area, second = energy.section_properties(h, width)
    else:
        q, nu = crack
        prim = _Crack(y_root, h_s, q * math.sin(nu), 0.0, width, "uniform")
        area, second = FaultyTooth.build([prim], width).sections(y, h)
    theta_f = gear.root_half_angle
    u_f = y_c - h_c * np.tan(alpha) - rf
    return (
        energy.bending_compliance(y, w, second, y_c, h_c, alpha, e)
        + energy.shear_compliance(w, area, alpha, g)
        + energy.axial_compliance(w, area, alpha, e)
        + energy.foundation_compliance(
            u_f, 2 * rf * theta_f, rf / gear.bore_radius, theta_f, alpha, e, width, warn=False
        )
    )


def reductions(pair):
    s = np.linspace(pair.s_start, pair.s_end, 2001)
    k0 = gv.stiffness.pair_stiffness(pair, s).min()
    kc0 = 1 / (
        _hertz(pair)
        + classical_tooth(pair.pinion, pair.pinion_radius(s))
        + classical_tooth(pair.gear, pair.gear_radius(s))
    )
    out = {}
    for q, a in ((0.3e-3, 33), (0.66e-3, 70)):
        k = gv.stiffness.pair_stiffness(
            pair, s, faults=[gv.RootCrack(depth=q, angle=a * DEG)]
        ).min()
        kc = 1 / (
            _hertz(pair)
            + classical_tooth(pair.pinion, pair.pinion_radius(s), (q, a * DEG))
            + classical_tooth(pair.gear, pair.gear_radius(s))
        )
        out[(q, a)] = (k / k0 - 1, kc.min() / kc0.min() - 1, SOURCE[(q, a)] / SOURCE["healthy"] - 1)
    return out


def test_ordering_and_magnitude(chen_shao_pair):
    r = reductions(chen_shao_pair)
    shallow, deep = r[(0.3e-3, 33)], r[(0.66e-3, 70)]
    for model in (0, 1):
        assert deep[model] < shallow[model] < 0
        assert deep[model] > -0.15
    assert deep[2] < shallow[2] < 0


def test_deep_crack_source_value_between_the_two_profiles(chen_shao_pair):
    ours, classical, source = reductions(chen_shao_pair)[(0.66e-3, 70)]
    assert ours > source > classical
