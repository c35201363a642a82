"""The mesh (:mod:`gearvib.dynamics.mesh`): which pairs are in contact, the contact law shared by
the kernels and the NumPy side, and each pair's stiffness over its contact interval."""

from __future__ import annotations

import numpy as np
import pytest

from gearvib.dynamics import DynamicParameters, build_model
from gearvib.dynamics import _kernels as kn
from gearvib.dynamics.mesh import contact_force


@pytest.fixture(scope="module")
def mesh(pair, healthy):
    return build_model(pair, healthy).mesh


def test_pairs_in_contact_are_those_with_stiffness(pair, mesh):
    """Over a mesh period of the study's pair (contact ratio 1.71), the pair that entered in it
    and the one before are in contact, never the one before that: exactly the occurrences whose
    stiffness :meth:`GearMesh.evaluate` sums."""
    assert 1 < pair.contact_ratio < 2
    assert list(mesh.contact_offsets()) == [0, 1]
    rows = mesh.pairs_in_contact(np.arange(mesh.occurrences))
    assert rows.shape == (mesh.occurrences, 2)
    assert np.all(rows[:, 0] == np.arange(mesh.occurrences))
    assert np.all(rows[:, 1] == (np.arange(mesh.occurrences) - 1) % mesh.occurrences)
    # k_m at a node is the sum of those pairs' table values at their local angles
    phi = 3 * mesh.delta
    mc = 5
    k = mesh.evaluate(np.array([mc * mesh.mesh_angle + phi]))[0, 0]
    table = mesh.contact_stiffness
    local = [int(round((d * mesh.mesh_angle + phi) / mesh.delta)) for d in mesh.contact_offsets()]
    expect = sum(table[r, m] for r, m in zip(rows[mc], local, strict=True) if m < table.shape[1])
    assert k == pytest.approx(expect, rel=1e-8)  # the right limit is taken 1e-9 node past it


def test_mesh_period_classes_group_identical_periods(mesh):
    cls, first = mesh.mesh_period_classes()
    assert cls.shape == (mesh.occurrences,) and set(cls) == {0} and list(first) == [0]


@pytest.mark.parametrize("backlash", [None, 0.0, 2e-5, np.inf])
def test_contact_law(pair, healthy, backlash):
    """Linear: k d + c d' everywhere. With backlash: a contact pushes and never pulls, no force
    between the flanks, the back flank pulls at d < -b and never pushes; no pair, no force."""
    m = build_model(pair, healthy, parameters=DynamicParameters(backlash=backlash)).mesh
    c = m.damping
    k = np.full(7, 3e8)
    d = np.array([1e-6, 1e-6, -1e-7, -3e-5, -3e-5, 1e-6, 0.0])
    dd = np.array([0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    k[-2] = 0.0  # no pair in contact
    f = contact_force(m, k, d, dd)
    if backlash is None:
        np.testing.assert_array_equal(f, k * d + c * dd)
        return
    assert f[0] == pytest.approx(3e8 * 1e-6) and f[0] > 0
    assert f[1] == max(3e8 * 1e-6 - c, 0.0)  # the damping term cannot make a contact pull
    if backlash < 1e-7:  # the back flank within 0.1 um: it pulls
        assert f[2] == pytest.approx(3e8 * (-1e-7 + backlash)) and f[2] < 0
    else:
        assert f[2] == 0.0  # between the flanks
    if np.isfinite(backlash) and 3e-5 > backlash:
        assert f[3] == pytest.approx(3e8 * (-3e-5 + backlash)) and f[3] < 0
        assert f[4] == min(3e8 * (-3e-5 + backlash) + c, 0.0)
    else:
        assert f[3] == 0.0 and f[4] == 0.0
    assert f[5] == 0.0 and f[6] == 0.0


def test_contact_law_is_the_kernels(pair, healthy):
    """The NumPy side calls the compiled law itself: the same numbers, bit for bit."""
    m = build_model(pair, healthy, parameters=DynamicParameters(backlash=1e-5)).mesh
    rng = np.random.default_rng(4)
    k = rng.uniform(0, 4e8, 50)
    d = rng.normal(0, 2e-5, 50)
    dd = rng.normal(0, 1e-2, 50)
    f = contact_force(m, k, d, dd)
    one = [
        kn.contact_force(ki, di, ddi, m.damping, 1e-5)[0]
        for ki, di, ddi in zip(k, d, dd, strict=True)
    ]
    np.testing.assert_array_equal(f, one)
