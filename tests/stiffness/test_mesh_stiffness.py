"""Mesh stiffness: quadrature convergence against adaptive quadrature, and physical properties."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from scipy import integrate

import gearvib as gv
from gearvib.stiffness import tooth_compliance
from gearvib.stiffness.adaptive import adaptive_tooth_compliance


@pytest.mark.parametrize("which", ["pinion", "gear"])
def test_gauss_legendre_matches_adaptive_quadrature(pair, which):
    gear = getattr(pair, which)
    lo = gear.form_radius * 1.0005
    radii = np.linspace(lo, gear.tip_radius, 5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        gl = tooth_compliance(gear, radii)
    for i, r in enumerate(radii):
        adaptive = adaptive_tooth_compliance(gear, r)
        for term, value in adaptive.items():
            assert gl[term][i] == pytest.approx(value, rel=1e-6), (term, r)


def test_quadrature_converges(pair):
    s = np.linspace(pair.s_start, pair.s_end, 41)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        ks = {n: gv.stiffness.pair_stiffness(pair, s, order=n) for n in (4, 8, 16, 64)}
    err = {n: np.max(np.abs(ks[n] / ks[64] - 1)) for n in (4, 8, 16)}
    assert err[8] < err[4] and err[16] < err[8]
    assert err[16] < 1e-9  # the default order


def test_positive_periodic_and_two_levels(healthy, pair):
    k = healthy.stiffness
    assert np.all(k > 0)
    rows = k.reshape(pair.pinion.teeth, -1)
    np.testing.assert_allclose(rows, rows[:1].repeat(rows.shape[0], axis=0), rtol=1e-12)
    single = k[healthy.pairs_in_contact == 1]
    double = k[healthy.pairs_in_contact == 2]
    assert single.max() < double.min()
    np.testing.assert_allclose(healthy.pair_stiffness.sum(axis=1), k)


def test_mean_equals_path_integral_over_base_pitch(pair):
    """Time-average of the sum over pairs = (1 / p_b) times the integral of k_pair along the path."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        ms = gv.mesh_stiffness(pair, points_per_mesh=2048)
        s = np.linspace(pair.s_start, pair.s_end, 4001)
        k = gv.stiffness.pair_stiffness(pair, s)
    expected = integrate.trapezoid(k, s) / pair.base_pitch
    assert ms.stiffness.mean() == pytest.approx(expected, rel=2e-4)


def test_scaling_with_modulus_and_face_width(pair):
    def scaled(**kw):
        gears = [dataclasses.replace(g, **kw) for g in (pair.pinion, pair.gear)]
        return gv.GearPair(*gears)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        base = gv.mesh_stiffness(pair, points_per_mesh=16).stiffness
        stiff = gv.Material(2 * 206e9, 0.3, 7850)
        k2 = gv.mesh_stiffness(scaled(material=stiff), points_per_mesh=16).stiffness
        w2 = gv.mesh_stiffness(scaled(face_width=0.04), points_per_mesh=16).stiffness
    np.testing.assert_allclose(k2, 2 * base, rtol=1e-12)
    np.testing.assert_allclose(w2, 2 * base, rtol=1e-12)


def test_deeper_body_is_softer(pair):
    """Sainsot's body is clamped at the bore: more body between root and bore deflects more.

    A smaller bore (larger h_f = r_f / r_int) lowers the stiffness; a larger bore raises it.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        means = []
        for bore in (0.045, 0.035, 0.025, 0.015):
            gear = dataclasses.replace(pair.gear, bore_radius=bore)
            means.append(
                gv.mesh_stiffness(
                    gv.GearPair(pair.pinion, gear), points_per_mesh=16
                ).stiffness.mean()
            )
    assert np.all(np.diff(means) < 0)


def test_single_pair_terms_add_up(healthy):
    sp = healthy.single_pair
    total = sum(v for key, v in sp.items() if key not in ("s", "stiffness"))
    np.testing.assert_allclose(1 / total, sp["stiffness"], rtol=1e-14)
    # the foundation is a leading term (about 60 % of a tooth's compliance at the pitch point of
    # a 19-tooth pinion)
    share = sp["pinion_foundation"] / (
        sp["pinion_bending"] + sp["pinion_shear"] + sp["pinion_axial"] + sp["pinion_foundation"]
    )
    assert np.all((share > 0.3) & (share < 0.8))


def test_outputs(healthy, pair, tmp_path):
    ds = healthy.to_xarray()
    assert ds["stiffness"].attrs["units"] == "N/m"
    assert ds.sizes == {"angle": 64 * 23, "pinion_tooth": 23}
    df = healthy.to_pandas()
    assert list(df.columns) == ["angle_deg", "stiffness_N_per_m", "pairs_in_contact"]
    assert healthy.interpolate(healthy.angle[5] + 2 * math.pi) == pytest.approx(
        healthy.stiffness[5]
    )
    fig = healthy.plot(per_pair=True, mesh_periods=2)
    fig.savefig(tmp_path / "k.png")
    assert (tmp_path / "k.png").stat().st_size > 1000
    summary = healthy.summary()
    assert summary["min_stiffness"] <= summary["mean_stiffness"] <= summary["max_stiffness"]


def test_bad_arguments(pair):
    with pytest.raises(gv.ParameterError, match="points_per_mesh"):
        gv.mesh_stiffness(pair, points_per_mesh=1)
    with pytest.raises(gv.ParameterError, match="order"):
        gv.mesh_stiffness(pair, order=0)
