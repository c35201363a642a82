"""Materials of gear bodies.

A :class:`Material` holds Young's modulus, Poisson's ratio and density; ``STEEL`` is the default
of every gear.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import check_range

__all__ = ["Material", "STEEL", "CAST_IRON", "BRONZE"]


@dataclass(frozen=True)
class Material:
    """An isotropic, linear-elastic material.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E [Pa].
    poisson_ratio : float
        Poisson's ratio nu, in (-1, 0.5).
    density : float
        Density rho [kg/m^3].
    name : str
        A label.
    """

    youngs_modulus: float = 206e9
    poisson_ratio: float = 0.3
    density: float = 7850.0
    name: str = "steel"

    def __post_init__(self) -> None:
        check_range("material.youngs_modulus", self.youngs_modulus, 1e6, 2e12, unit="Pa")
        check_range("material.poisson_ratio", self.poisson_ratio, -1.0, 0.5)
        check_range("material.density", self.density, 0.0, 1e5, unit="kg/m^3")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


STEEL = Material(206e9, 0.3, 7850.0, "steel")
CAST_IRON = Material(110e9, 0.28, 7200.0, "cast iron")
BRONZE = Material(110e9, 0.34, 8800.0, "bronze")
