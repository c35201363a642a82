"""Mesh stiffness by the potential energy method (:mod:`.energy` terms, :mod:`.mesh` assembly,
:mod:`.faults` tooth faults; :mod:`.adaptive`, not imported here, the slow adaptive-quadrature
cross-check of the tests and benchmarks)."""

from . import energy, faults
from .faults import (
    FAULT_TYPES,
    BrokenTooth,
    Chipping,
    MissingTooth,
    Pit,
    Pitting,
    RootCrack,
    Spall,
    ToothFault,
)
from .mesh import TERMS, MeshStiffness, mesh_stiffness, pair_stiffness, tooth_compliance

__all__ = [
    "energy",
    "faults",
    "TERMS",
    "MeshStiffness",
    "mesh_stiffness",
    "pair_stiffness",
    "tooth_compliance",
    "ToothFault",
    "RootCrack",
    "Pit",
    "Pitting",
    "Spall",
    "Chipping",
    "BrokenTooth",
    "MissingTooth",
    "FAULT_TYPES",
]
