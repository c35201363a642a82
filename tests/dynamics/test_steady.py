"""Where a simulation starts (:mod:`gearvib.dynamics.steady`): the periodic steady state,
settling of a fault's transient."""

from __future__ import annotations

import numpy as np

from gearvib.dynamics import (
    simulate,
)


def test_periodic_start_is_steady_and_matches_a_settled_static_start(pair, healthy):
    rp = simulate(pair, mesh=healthy, duration=0.04)
    assert rp.settling_time == 0.0
    assert rp.periodicity_error < 1e-6
    rs = simulate(pair, mesh=healthy, duration=0.04, start="static", settle_tolerance=1e-8)
    assert rs.settling_time > 0.01
    assert np.max(np.abs(rs.dte - rp.dte)) < 1e-5 * np.ptp(rp.dte)


def test_faulty_start_settles_before_recording(pair, cracked):
    r = simulate(pair, mesh=cracked, duration=0.04)
    assert 0 < r.settling_time <= 1 / 30 + 1e-12
    assert r.periodicity_error < 1e-5
