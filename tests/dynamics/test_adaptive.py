"""The compiled fixed-step integrator against scipy's solve_ivp at tight, scaled tolerances.

Both integrate the same model (same mesh terms, friction, rigid-body pinning): DOP853 with
rtol = 1e-10 and atol = rtol x the typical size of each state component, restarted at every
stiffness jump and table node (:func:`gearvib.dynamics.solve_adaptive`). The study's pair
(*Modeling and Fault Analysis of Spur Gear Dynamics*, section 3), healthy and with its 1.5 mm
root crack at 45 degrees on pinion tooth 0, at 1800 rpm and 20 N m. Acceptance: the DTE agrees
to 1e-3 of its peak-to-peak value.
Regenerate nothing: both sides are computed here.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import gearvib as gv
from gearvib.dynamics import simulate, solve_adaptive


@pytest.fixture(scope="module")
def meshes(pair):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ms = gv.mesh_stiffness(pair)
        cracked = gv.mesh_stiffness(pair, faults=[gv.RootCrack(depth=1.5e-3, angle=np.deg2rad(45))])
    return pair, {"healthy": ms, "cracked": cracked}


def _compare(pair, ms, duration, **kw):
    # point samples: the first one is the state the adaptive solver starts from
    r = simulate(pair, mesh=ms, duration=duration, antialias=False, **kw)
    x0 = np.concatenate([r.displacement[0], r.velocity[0]])
    q, v, _ = solve_adaptive(r.model, x0, duration, r.fs, method="DOP853", rtol=1e-10)
    rb1, rb2 = pair.pinion.base_radius, pair.gear.base_radius
    dte = rb1 * q[:, 2] - rb2 * q[:, 5]
    p2p = np.ptp(dte)
    return (
        np.max(np.abs(dte - r.dte)) / p2p,
        np.max(np.abs(v - r.velocity), axis=0) / np.ptp(v, axis=0),
    )


@pytest.mark.parametrize("case", ["healthy", "cracked"])
def test_matches_solve_ivp_dop853(meshes, case):
    pair, m = meshes
    err_dte, err_v = _compare(pair, m[case], 1 / 30)
    assert err_dte < 1e-3
    assert np.all(err_v < 5e-3)


def test_matches_solve_ivp_with_housing_and_more_friction(meshes):
    pair, m = meshes
    err_dte, _ = _compare(pair, m["cracked"], 1 / 30, housing=gv.dynamics.Housing(), friction=0.1)
    assert err_dte < 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("case", ["healthy", "cracked"])
def test_matches_solve_ivp_over_several_revolutions(meshes, case):
    pair, m = meshes
    err_dte, _ = _compare(pair, m[case], 0.2)
    assert err_dte < 1e-3
