"""Gear stiffness by the formulas of ISO 6336-1 (method B), for comparison with the model.

ISO 6336-1 gives the single stiffness c' (the largest stiffness of one tooth pair, per unit face
width) and the mesh stiffness c_gamma_alpha (its mean over the mesh) of solid steel spur and
helical gears from an empirical fit to measurements:

    q' = C1 + C2/z_n1 + C3/z_n2 + C4 x1 + C5 x1/z_n1 + C6 x2 + C7 x2/z_n2 + C8 x1^2 + C9 x2^2
    c'_th = 1 / q'                                         [N/(mm um)]
    c' = c'_th C_M C_R C_B cos(beta)   (C_M = 0.8; C_R = 1 for solid blanks)
    C_B = [1 + 0.5 (1.2 - h_fP/m_n)] [1 - 0.02 (20 deg - alpha_Pn)]
    c_gamma_alpha = c' (0.75 eps_alpha + 0.25)             (eps_alpha >= 1.2)

and multiplies by E / E_steel for other materials. The formulas hold for loads of
F_t K_A / b >= 100 N/mm; gearvib's potential-energy model is load-independent.

References
----------
ISO 6336-1:2019, Calculation of load capacity of spur and helical gears - Part 1, clause 9.
ISO/TR 6336-30:2017, worked example 1 (used in the tests).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .geometry import GearPair

__all__ = [
    "ISO_Q_COEFFICIENTS",
    "iso6336_theoretical_single_stiffness",
    "iso6336_stiffness",
    "IsoStiffness",
]

#: C1..C9 of ISO 6336-1 eq. (88) (Table 8) [mm um / N].
ISO_Q_COEFFICIENTS = (
    0.04723,
    0.15551,
    0.25791,
    -0.00635,
    -0.11654,
    -0.00193,
    -0.24188,
    0.00529,
    0.00182,
)

#: The steel's modulus the ISO fit was made with [Pa].
E_STEEL = 206e9


def iso6336_theoretical_single_stiffness(
    z_n1: float, z_n2: float, x1: float = 0.0, x2: float = 0.0
) -> float:
    """c'_th = 1 / q' [N/(mm um)] for virtual tooth numbers z_n and profile shifts x.

    Parameters
    ----------
    z_n1, z_n2 : float
        Virtual numbers of teeth of the pinion and the gear, z / cos^3(beta) (the numbers of
        teeth for spur gears).
    x1, x2 : float
        Profile shift coefficients of the pinion and the gear.

    Returns
    -------
    float
        The theoretical single stiffness per unit face width c'_th [N/(mm um)], from q' of
        ISO 6336-1 eq. (88) with the coefficients :data:`ISO_Q_COEFFICIENTS`.
    """
    c = ISO_Q_COEFFICIENTS
    q = (
        c[0]
        + c[1] / z_n1
        + c[2] / z_n2
        + c[3] * x1
        + c[4] * x1 / z_n1
        + c[5] * x2
        + c[6] * x2 / z_n2
        + c[7] * x1**2
        + c[8] * x2**2
    )
    return 1.0 / q


def basic_rack_factor(
    dedendum_coefficient: float = 1.25, pressure_angle_deg: float = 20.0
) -> float:
    """C_B = [1 + 0.5 (1.2 - h_fP/m)] [1 - 0.02 (20 - alpha_Pn)] (ISO 6336-1 eq. 91)."""
    return (1 + 0.5 * (1.2 - dedendum_coefficient)) * (1 - 0.02 * (20.0 - pressure_angle_deg))


@dataclass(frozen=True)
class IsoStiffness:
    """ISO 6336-1 stiffness of a pair: per unit face width and for the whole face.

    Attributes
    ----------
    single_per_width : float
        Single stiffness c', the largest stiffness of one tooth pair per unit face width
        [N/(mm um)].
    mesh_per_width : float
        Mesh stiffness c_gamma_alpha, the mean over the mesh per unit face width [N/(mm um)].
    face_width : float
        Face width in contact (the narrower of the two gears') [m].
    """

    single_per_width: float  # c' [N/(mm um)]
    mesh_per_width: float  # c_gamma_alpha [N/(mm um)]
    face_width: float  # [m]

    @property
    def single(self) -> float:
        """c' times the face width [N/m]."""
        return self.single_per_width * self.face_width * 1e3 * 1e6

    @property
    def mesh(self) -> float:
        """c_gamma_alpha times the face width [N/m]."""
        return self.mesh_per_width * self.face_width * 1e3 * 1e6


def iso6336_stiffness(
    pair: GearPair, *, blank_factor: float = 1.0, theoretical_correction: float = 0.8
) -> IsoStiffness:
    """ISO 6336-1 method B single and mesh stiffness of a spur pair.

    Parameters
    ----------
    pair : GearPair
        The spur pair; the stiffness scales with the mean modulus of its materials over steel's.
    blank_factor : float
        Gear blank factor C_R (1 for solid blanks).
    theoretical_correction : float
        Correction factor C_M from the theoretical to the measured single stiffness (0.8 in the
        standard).

    Returns
    -------
    IsoStiffness
        The single stiffness c' and the mesh stiffness c_gamma_alpha.
    """
    p, g = pair.pinion, pair.gear
    c_th = iso6336_theoretical_single_stiffness(p.teeth, g.teeth, p.profile_shift, g.profile_shift)
    c_b = basic_rack_factor(p.dedendum_coefficient, math.degrees(p.pressure_angle))
    e1, e2 = p.material.youngs_modulus, g.material.youngs_modulus
    e_factor = (2 * e1 * e2 / (e1 + e2)) / E_STEEL
    single = c_th * theoretical_correction * blank_factor * c_b * e_factor
    eps = pair.contact_ratio
    mesh = single * (0.75 * eps + 0.25) * (0.9 if eps < 1.2 else 1.0)
    return IsoStiffness(single, mesh, min(p.face_width, g.face_width))
