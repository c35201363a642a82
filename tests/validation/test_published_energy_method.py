"""Published potential-energy results reproduced.

1. ROSS (petrobras/ross, ``gear_element.py``, docstring of ``Mesh``): for two 62-tooth gears,
   m = 2 mm, 20 deg, L = 20 mm, bore diameter 35 mm, E = 211 GPa, G = 81.2 GPa, the largest mesh
   stiffness over a mesh period is 429,787,128 N/m. ROSS integrates the same terms along the same
   generated profile (Ma et al. 2014) with Sainsot's foundation, but with two conventions of its own:
   u_f from the contact point's centreline coordinate (not from where the load line crosses the
   centreline) and theta_f from the rack formula. Those two choices alone move the maximum by
   -3.3 % to +4.4 % (computed in ``test_convention_bracket``); the tolerance is 5 %.

2. Chen & Shao (2011), Eng. Fail. Anal. 18:2149-2164, Table 3 (as reproduced by a public MATLAB
   script): 30/25 teeth, m = 2 mm, L = 20 mm, E = 200 GPa, nu = 0.3, bores 7.6 / 6.5 mm; the
   minimum single-pair stiffness along the path of contact of the healthy pair is 1.52e8 N/m. The
   source's theta_f and fillet conventions are not stated; the minimum sits at the ends of the path,
   where it is most sensitive to them: tolerance 10 %.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gearvib as gv
from gearvib.stiffness import energy, mesh

ROSS_MAX = 429_787_128.434


def _ross_pair():
    e, g = 211e9, 81.2e9
    steel = gv.Material(e, e / (2 * g) - 1, 7810)
    return gv.GearPair(
        gv.Gear(62, 2e-3, face_width=0.02, bore_radius=0.0175, material=steel, name="pinion"),
        gv.Gear(62, 2e-3, face_width=0.02, bore_radius=0.0175, material=steel, name="gear"),
    )


def test_ross_62_62_maximum_mesh_stiffness():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        ms = gv.mesh_stiffness(_ross_pair(), points_per_mesh=512)
    assert ms.stiffness.max() == pytest.approx(ROSS_MAX, rel=0.05)


def test_convention_bracket():
    """With ROSS's u_f and theta_f conventions the model moves towards ROSS's value."""
    pair = _ross_pair()

    def tooth(gear, r, ross):
        c = mesh.tooth_compliance(gear, r, warn=False)
        if ross:
            t = gear.roll_parameter(r)
            _, y_c = gear.profile.involute_point(t)
            alpha = t - gear.base_half_angle
            a0, rho, rf = gear.pressure_angle, gear.tip_radius_coefficient, gear.root_radius
            theta = (
                math.pi / 2 + 2 * math.tan(a0) * (1 - rho) + 2 * rho / math.cos(a0)
            ) / gear.teeth
            c["foundation"] = energy.foundation_compliance(
                y_c - rf,
                2 * rf * theta,
                rf / gear.bore_radius,
                theta,
                alpha,
                gear.material.youngs_modulus,
                gear.face_width,
                warn=False,
            )
        return sum(c.values())

    s = np.linspace(pair.s_start, pair.s_end, 4001)
    grid = np.linspace(pair.s_start, pair.s_start + pair.base_pitch, 2000, endpoint=False)
    maxima = {}
    for ross in (False, True):
        k = 1 / (
            mesh._hertz(pair)
            + tooth(pair.pinion, pair.pinion_radius(s), ross)
            + tooth(pair.gear, pair.gear_radius(s), ross)
        )
        km = np.zeros_like(grid)
        for n in range(3):
            sn = grid + n * pair.base_pitch
            inside = sn <= pair.s_end
            km[inside] += np.interp(sn[inside], s, k)
        maxima[ross] = km.max()
    assert maxima[False] > ROSS_MAX > maxima[True]
    assert abs(maxima[True] / ROSS_MAX - 1) < 0.05


def test_chen_shao_2011_healthy_minimum_single_pair():
    steel = gv.Material(200e9, 0.3, 7850)
    pair = gv.GearPair(
        gv.Gear(30, 2e-3, face_width=0.02, bore_radius=7.6e-3, material=steel, name="pinion"),
        gv.Gear(25, 2e-3, face_width=0.02, bore_radius=6.5e-3, material=steel, name="gear"),
    )
    s = np.linspace(pair.s_start, pair.s_end, 2001)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        k = gv.stiffness.pair_stiffness(pair, s)
    assert k.min() == pytest.approx(1.52e8, rel=0.10)
