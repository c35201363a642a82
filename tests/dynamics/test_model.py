"""The assembled model: DOF map, signs from the mesh potential, friction, parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh

import gearvib as gv
from gearvib.dynamics import DynamicParameters, Housing, build_model
from gearvib.errors import ParameterError


def test_dof_map_and_matrices(pair, healthy):
    m = build_model(pair, healthy)
    assert m.dofs == ("x_p", "y_p", "theta_p", "x_g", "y_g", "theta_g")
    assert np.allclose(np.diag(m.mass), [0.22, 0.22, 4.86e-5, 1.9, 1.9, 3.51e-3])
    assert np.allclose(m.stiffness, m.stiffness.T)
    assert np.allclose(np.diag(m.stiffness), [6.56e8, 6.56e8, 0, 6.56e8, 6.56e8, 0])
    v = m.loa_vector
    assert np.allclose(v, [0, 1, pair.pinion.base_radius, 0, -1, -pair.gear.base_radius])


def test_housing_adds_dofs_and_couples_supports(pair, healthy):
    h = Housing(mass=4.0, stiffness=2e8, damping=1e3)
    m = build_model(pair, healthy, parameters=DynamicParameters(housing=h))
    assert m.dofs[-2:] == ("x_h", "y_h")
    i, j = m.dofs.index("y_p"), m.dofs.index("y_h")
    assert m.stiffness[i, j] == pytest.approx(-6.56e8)
    assert m.stiffness[j, j] == pytest.approx(2 * 6.56e8 + 2e8)
    assert m.mass[j, j] == 4.0
    assert m.rigid_mode is not None


def test_mean_system_is_stable_and_torsion_positive(pair, healthy):
    """Derived from the mesh potential, K is positive semi-definite with one rigid mode.

    With the signs printed in *Modeling and Fault Analysis of Spur Gear Dynamics* taken literally
    (y with +R_bg theta_g and I_g theta_g'' = -T_g + F_p R_bg), the gear's torsion row would
    carry -k_m R_bg^2: check that ours carries +k_m R_bg^2 and that every eigenvalue is >= 0.
    """
    m = build_model(pair, healthy, speed_rpm=1800)
    mm, _, k = m.linear_matrices()
    ig = m.dofs.index("theta_g")
    assert k[ig, ig] == pytest.approx(m.mean_mesh_stiffness * pair.gear.base_radius**2)
    w2 = eigh(k, mm, eigvals_only=True)
    assert w2.min() > -1e-6 * w2.max()
    assert np.sum(np.abs(w2) < 1e-6 * w2.max()) == 1  # the rigid-body rotation
    assert np.allclose(k @ m.rigid_mode, 0, atol=1e-9 * np.abs(k).max())
    f = m.eigenfrequencies()
    assert f.size == 5 and np.all(f > 0)


def test_static_deflection_balances_the_load(pair, healthy):
    m = build_model(pair, healthy, torque=20.0, parameters=DynamicParameters(friction=0.0))
    q = m.static_deflection(0.0)
    load = 20.0 / pair.pinion.base_radius
    k0 = m.mesh_terms(np.array([0.0]))[0][0]
    assert m.loa_vector @ q * k0 == pytest.approx(load, rel=1e-9)
    # the gear pushes the pinion along -y, the pinion pushes the gear along +y
    assert q[m.dofs.index("y_p")] == pytest.approx(-load / 6.56e8, rel=1e-9)
    assert q[m.dofs.index("y_g")] == pytest.approx(load / 6.56e8, rel=1e-9)
    assert abs(q[m.dofs.index("x_p")]) < 1e-15


def test_friction_reverses_at_pitch_point_and_dissipates(pair, healthy):
    m = build_model(pair, healthy, parameters=DynamicParameters(friction=0.08))
    th = np.linspace(0, pair.mesh_angle * 3, 3001)
    k, a, bp, bg, _, _ = m.mesh_terms(th)
    assert np.all(np.abs(a) <= 1 + 1e-12)
    # a single pair in contact: A = sgn(H) of that pair, which flips at the pitch point
    single = np.isclose(np.abs(a), 1.0)
    assert np.any(a[single] > 0) and np.any(a[single] < 0)
    # friction power: Omega_p M_fp + Omega_g M_fg <= 0 for a positive normal load
    w_p = 1.0
    w_g = pair.pinion.base_radius / pair.gear.base_radius
    f = 0.08
    power = w_p * (-f * bp) + w_g * (f * bg)
    assert np.all(power <= 1e-15)
    # one pair, where is its contact? the pitch crossing of tooth 0 is at local angle phi_p
    phi_p = (pair.s_pitch - pair.s_start) / pair.pinion.base_radius
    kk, aa, *_ = m.mesh_terms(np.array([phi_p - 1e-6, phi_p + 1e-6]))
    assert aa[1] - aa[0] > 0.5  # tooth 0's share changes sign from - to +


def test_mesh_damping_from_ratio(pair, healthy):
    m = build_model(pair, healthy, parameters=DynamicParameters(mesh_damping_ratio=0.1))
    ip, ig = pair.pinion.inertia_value, pair.gear.inertia_value
    rp, rg = pair.pinion.base_radius, pair.gear.base_radius
    me = ip * ig / (rp**2 * ig + rg**2 * ip)
    assert m.mesh.damping == pytest.approx(2 * 0.1 * math.sqrt(m.mean_mesh_stiffness * me))
    m2 = build_model(pair, healthy, parameters=DynamicParameters(mesh_damping=500.0))
    assert m2.mesh.damping == 500.0


def test_stiffness_matches_table_at_nodes(pair, healthy):
    m = build_model(pair, healthy)
    k = m.sampled_stiffness()
    assert np.allclose(k, healthy.stiffness, rtol=1e-10, atol=0)


def test_bad_speed_torque_and_masses(pair, healthy):
    with pytest.raises(ParameterError, match="speed_rpm"):
        build_model(pair, healthy, speed_rpm=0.0)
    with pytest.raises(ParameterError, match="torque"):
        build_model(pair, healthy, torque=-1.0)
    with pytest.raises(ParameterError, match="mass"):
        gv.Gear(teeth=23, module=2e-3, mass=-0.2)
    with pytest.raises(ParameterError, match="housing.mass"):
        Housing(mass=0.0)
