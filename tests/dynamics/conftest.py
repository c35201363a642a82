"""Fixtures of the dynamics tests: the study's pair's mesh stiffness with synthetic tooth faults
(the healthy one is in ``tests/conftest.py``), and a model with a constant mesh stiffness."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest


def reduce_tooth(ms, factor: float, tooth: int = 0, span: tuple[float, float] = (0.0, 1.0)):
    """A MeshStiffness with pinion tooth ``tooth``'s pair stiffness scaled by ``factor``.

    Only the part ``span`` (fractions of its contact interval) is changed: (0, 1) is a crack-like
    loss over the whole contact, a short span a pit-like local loss.
    """
    ps = ms.pair_stiffness.copy()
    col = ps[:, tooth]
    idx = np.nonzero(col > 0)[0]
    # the contact interval of this tooth at the start of the table (it enters at tooth * mesh)
    start = tooth * (ms.angle.size // ms.pair.pinion.teeth // ms.revolutions)
    idx = idx[(idx >= start) & (idx < start + 2 * ms.angle.size // ms.pair.pinion.teeth)]
    lo = idx[0] + int(span[0] * idx.size)
    hi = idx[0] + int(np.ceil(span[1] * idx.size))
    col[lo:hi] *= factor
    ps[:, tooth] = col
    return dataclasses.replace(ms, pair_stiffness=ps, stiffness=ps.sum(axis=1))


def _constant_model(model, value: float):
    """``model`` with k_m = ``value`` at every instant: one pair at a time, each for one mesh
    period."""
    mesh = model.mesh
    table = np.full((mesh.occurrences, mesh.nodes_per_mesh + 1), float(value))
    new_mesh = dataclasses.replace(mesh, contact_stiffness=table, exit_angle=mesh.mesh_angle)
    return dataclasses.replace(model, mesh=new_mesh)


@pytest.fixture(scope="session")
def constant_model():
    """A function: ``constant_model(model, k)`` is ``model`` with k_m = k at every instant."""
    return _constant_model


def _amp_at(resp, channel: str, freq: float) -> float:
    f, a = resp.spectrum(channel, window="boxcar")
    return float(a[np.argmin(np.abs(f - freq))])


@pytest.fixture(scope="session")
def amp_at():
    """A function: ``amp_at(response, channel, f)``, the boxcar spectrum's amplitude nearest f."""
    return _amp_at


@pytest.fixture(scope="session")
def cracked(healthy):
    return reduce_tooth(healthy, 0.7)


@pytest.fixture(scope="session")
def pitted(healthy):
    return reduce_tooth(healthy, 0.85, span=(0.4, 0.55))
