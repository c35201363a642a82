"""The model against ISO 6336-1 method B single stiffness c' and mesh stiffness c_gamma_alpha.

The ISO formulas are checked first against the standard's own worked example (ISO/TR 6336-30:2017,
example 1, as reproduced by a public implementation: c'_th = 17.85584, c' = 12.37047,
c_gamma_alpha = 17.46485 N/(mm um)).

Band. The potential-energy model's largest single-pair stiffness and its mean mesh stiffness must
lie within +-20 % of ISO's c' b and c_gamma_alpha b. Why 20 %: ISO's q' is an empirical fit to
measurements of solid steel gears at a load of about 300 N/mm, and its C_M = 0.8 is itself a
blanket correction between theory and measurement; the fit's spread against measurements and FE
is of the order of 10 % (ISO 6336-1 clause 9 calls method B accurate "for most gears"). The model's
foundation term depends on the bore radius through Sainsot's h_f, which ISO ignores: across the
range of bores used for small test gears (h_f 2 to 3.5) it moves the mesh stiffness by about 10 %.
The two spreads together are about 20 %; a model outside that band would be wrong, not merely
different.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gearvib as gv
from gearvib.standards import (
    basic_rack_factor,
    iso6336_stiffness,
    iso6336_theoretical_single_stiffness,
)

BAND = 0.20


def test_iso_formulas_reproduce_the_worked_example():
    # ISO/TR 6336-30:2017 example 1: z_n 18.905 / 114.543, x 0.145 / 0, beta 15.8 deg, h_fP 1.4 m
    c_th = iso6336_theoretical_single_stiffness(18.905, 114.543, 0.145, 0.0)
    assert c_th == pytest.approx(17.85584, abs=5e-5)
    c_b = basic_rack_factor(1.4, 20.0)
    assert c_b == pytest.approx(0.9)
    c_single = c_th * 0.8 * 1.0 * c_b * math.cos(math.radians(15.8))
    assert c_single == pytest.approx(12.37047, rel=2e-5)
    assert basic_rack_factor(1.25, 20.0) == pytest.approx(0.975)


def _pairs():
    steel_uofa = gv.Material(206.8e9, 0.3, 7850)
    # the study's pair (Modeling and Fault Analysis of Spur Gear Dynamics, Table 1)
    yield "reference 23/84 (the study's Table 1)", gv.examples.reference_pair()
    # University of Alberta test pair (Tian 2004; Wu, Zuo & Parey 2008): 19/48, m 3.175 mm, 16 mm
    yield (
        "Tian 2004 19/48",
        gv.GearPair(
            gv.Gear(19, 3.175e-3, face_width=0.016, material=steel_uofa, name="pinion"),
            gv.Gear(48, 3.175e-3, face_width=0.016, material=steel_uofa, name="gear"),
        ),
    )
    # Chaari et al. (2012), Shock and Vibration 19:635: 20/40, m 3 mm, 23 mm face
    yield (
        "Chaari 2012 20/40",
        gv.GearPair(
            gv.Gear(20, 3e-3, face_width=0.023, name="pinion"),
            gv.Gear(40, 3e-3, face_width=0.023, name="gear"),
        ),
    )
    # ROSS's 62/62 example pair (m 2 mm, 20 mm face, bores 17.5 mm)
    yield (
        "ROSS 62/62",
        gv.GearPair(
            gv.Gear(62, 2e-3, bore_radius=0.0175, name="pinion"),
            gv.Gear(62, 2e-3, bore_radius=0.0175, name="gear"),
        ),
    )
    yield (
        "18/120 m 2 mm",
        gv.GearPair(gv.Gear(18, 2e-3, name="pinion"), gv.Gear(120, 2e-3, name="gear")),
    )


@pytest.mark.parametrize(
    ("label", "pair"), list(_pairs()), ids=lambda v: v if isinstance(v, str) else ""
)
def test_model_within_band_of_iso(label, pair):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        summary = gv.mesh_stiffness(pair).summary()
    iso = iso6336_stiffness(pair)
    single = summary["max_single_pair_stiffness"] / iso.single
    mean = summary["mean_stiffness"] / iso.mesh
    assert abs(single - 1) < BAND, f"{label}: max single-pair / ISO c' b = {single:.3f}"
    assert abs(mean - 1) < BAND, f"{label}: mean mesh / ISO c_gamma_alpha b = {mean:.3f}"


def test_reference_pair_close_to_iso(pair):
    """The reference pair is a standard solid steel pair: the model is within 5 % of ISO."""
    iso = iso6336_stiffness(pair)
    # ISO 6336-1's usual values for solid steel spur gears: c' about 14 and c_gamma_alpha about
    # 20 N/(mm um)
    assert 13 < iso.single_per_width < 15 and 19 < iso.mesh_per_width < 22
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        summary = gv.mesh_stiffness(pair).summary()
    assert summary["max_single_pair_stiffness"] == pytest.approx(iso.single, rel=0.05)
    assert summary["mean_stiffness"] == pytest.approx(iso.mesh, rel=0.05)


def test_band_holds_across_tooth_counts():
    """Not only for the pairs above: over a grid of tooth counts (solid blanks, h_f = 2, the
    face width ten modules) the model stays within the band of ISO's c' and c_gamma_alpha.
    The geometry scales with the module, so one module covers all."""
    ratios = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        for z1 in (18, 21, 25, 30, 40, 60):
            for z2 in (30, 50, 84, 120, 200):
                if z2 < z1:
                    continue
                pair = gv.GearPair(
                    gv.Gear(z1, 2e-3, face_width=0.02, name="pinion"),
                    gv.Gear(z2, 2e-3, face_width=0.02, name="gear"),
                )
                summary = gv.mesh_stiffness(pair, points_per_mesh=32).summary()
                iso = iso6336_stiffness(pair)
                ratios.append(
                    (
                        summary["max_single_pair_stiffness"] / iso.single,
                        summary["mean_stiffness"] / iso.mesh,
                    )
                )
    ratios = np.array(ratios)
    assert ratios.shape == (27, 2)
    assert np.all(np.abs(ratios - 1) < BAND), ratios
