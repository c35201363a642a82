"""gearvib: spur-gear vibration simulation and gear condition indicators.

Public names (the contract; everything else may change):

Geometry and materials
    Material, STEEL, Gear, GearPair, ToothProfile, examples.reference_pair
Mesh stiffness
    mesh_stiffness, MeshStiffness, pair_stiffness, tooth_compliance,
    stiffness.energy (one function per compliance term)
Tooth faults
    RootCrack, Pit, Pitting, Spall, Chipping, BrokenTooth, MissingTooth (ToothFault)
Dynamics
    simulate, simulate_batch, Response, DynamicParameters, Housing (gearvib.dynamics holds the
    model components, the integrators and the steady-state solver)
Signal analysis
    see gearvib.signal (re-exported here): indicators, time_synchronous_average, ...
Measured data
    see gearvib.io (re-exported here)
Errors
    ParameterError, GearvibError, FittedRangeWarning
"""

import importlib as _importlib

from . import errors, examples, units
from .errors import FittedRangeWarning, GearvibError, ParameterError
from .geometry import Gear, GearPair, ToothProfile
from .materials import STEEL, Material
from .stiffness import (
    BrokenTooth,
    Chipping,
    MeshStiffness,
    MissingTooth,
    Pit,
    Pitting,
    RootCrack,
    Spall,
    ToothFault,
    mesh_stiffness,
    pair_stiffness,
    tooth_compliance,
)

__version__ = "0.1.0.dev0"

# The dynamics (numba) and the signal analysis and readers (scipy.signal, about a second to
# import) load on first use, so that ``gearvib --help`` and the mesh-stiffness work start fast.
_LAZY_NAMES = {
    "DynamicParameters": "dynamics",
    "Housing": "dynamics",
    "simulate": "dynamics",
    "simulate_batch": "dynamics",
    "Response": "response",
}
_LAZY_STAR = ("signal", "io")  # every name in their __all__
_SUBMODULES = {
    "cli",
    "config",
    "dynamics",
    "io",
    "plotting",
    "response",
    "signal",
    "standards",
}


def __getattr__(name: str):
    if name in _LAZY_NAMES:
        value = getattr(_importlib.import_module(f".{_LAZY_NAMES[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = _importlib.import_module(f".{name}", __name__)
    else:
        for mod in _LAZY_STAR:
            module = _importlib.import_module(f".{mod}", __name__)
            if name in getattr(module, "__all__", ()):
                value = getattr(module, name)
                break
        else:
            raise AttributeError(f"module 'gearvib' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    names = set(globals()) | set(_LAZY_NAMES) | _SUBMODULES
    for mod in _LAZY_STAR:
        names |= set(getattr(_importlib.import_module(f".{mod}", __name__), "__all__", ()))
    return sorted(names)
