"""Compliance terms of one loaded tooth by the potential energy method.

Each function returns a compliance [m/N] (the inverse of a stiffness) for arrays of contact
positions at once. The tooth is a non-uniform cantilever along its centreline ``y`` (see
:mod:`gearvib.geometry`); the integrals are given as quadrature: nodes ``y`` with weights ``w``
(shape (n_contacts, n_nodes)) from the root of the tooth to the contact point, and the section
properties at the nodes. The load F acts at the contact point (centreline coordinate ``y_c``,
half-thickness ``h_c``) along the line of action, at ``alpha`` to the normal of the centreline.

Sections are rectangles of the local face width: area A = 2 h L, second moment I = (2 h)^3 L / 12;
faults change A, I and L (:mod:`gearvib.stiffness.faults`).

References
----------
Yang, D. C. H., & Lin, J. Y. (1987). Hertzian damping, tooth friction and bending elasticity in gear
impact dynamics. *J. Mech. Trans. Autom. Des.*, 109(2), 189-196. https://doi.org/10.1115/1.3267437

Tian, X. (2004). *Dynamic simulation for system response of gearbox including localized gear
faults* (M.Sc. thesis). University of Alberta. https://doi.org/10.7939/R3J09W75V

Sainsot, P., Velex, P., & Duverger, O. (2004). Contribution of gear body to tooth deflections - a
new bidimensional analytical formula. *J. Mech. Des.*, 126(4), 748-752.
https://doi.org/10.1115/1.1758252
"""

from __future__ import annotations

import csv
import math
import warnings
from functools import cache
from importlib import resources

import numpy as np

from ..errors import FittedRangeWarning

__all__ = [
    "section_properties",
    "bending_compliance",
    "shear_compliance",
    "axial_compliance",
    "hertz_compliance",
    "foundation_compliance",
    "sainsot_coefficients",
    "SAINSOT_RANGE",
]

#: Shear correction factor of a rectangular section used by Yang & Lin (1987) and Tian (2004).
SHEAR_FACTOR = 1.2

#: Ranges of h_f = r_f / r_int and theta_f [rad] within which Sainsot's fit is taken to hold
#: (as quoted by public implementations; not checked against the paper itself).
SAINSOT_RANGE = {"h_f": (1.4, 7.0), "theta_f": (0.01, 0.12)}


def section_properties(half_thickness, width):
    """Area [m^2] and second moment of area [m^4] of rectangular sections 2 h by L.

    Parameters
    ----------
    half_thickness : float or array_like
        Half-thickness h of the sections [m].
    width : float or array_like
        Face width L of the sections [m].

    Returns
    -------
    area, second_moment : ndarray
        A = 2 h L [m^2] and I = (2 h)^3 L / 12 [m^4].
    """
    h = np.asarray(half_thickness, dtype=float)
    return 2.0 * h * width, (2.0 * h) ** 3 * width / 12.0


def bending_compliance(y, w, second_moment, y_c, h_c, alpha, youngs_modulus):
    """Bending compliance 1/k_b [m/N] (Yang & Lin 1987; Tian 2004, eq. 2.20).

    1/k_b = integral_root^contact [cos(alpha) (y_c - y) - h_c sin(alpha)]^2 / (E I(y)) dy

    Parameters
    ----------
    y, w : ndarray (n, q), or (q,) for nodes shared by all contacts
        Quadrature nodes along the centreline [m] and weights [m].
    second_moment : ndarray (n, q) or (q,)
        I at the nodes [m^4].
    y_c, h_c, alpha : ndarray (n,)
        Contact point's centreline coordinate [m], half-thickness [m], load angle [rad].
    youngs_modulus : float
        E [Pa].
    """
    if np.ndim(y) == 1:
        # nodes shared by every contact (the fillet): the arm is linear in y, so three moments
        # of w / I give the integral for all contacts at once (y measured from the first node)
        y0 = y[0]
        u = y - y0
        m0 = np.sum(w / second_moment, axis=-1)
        m1 = np.sum(w * u / second_moment, axis=-1)
        m2 = np.sum(w * u * u / second_moment, axis=-1)
        c, s = np.cos(alpha), np.sin(alpha)
        d = y_c - y0
        b = h_c * s
        return (
            c * c * (d * d * m0 - 2 * d * m1 + m2) - 2 * c * b * (d * m0 - m1) + b * b * m0
        ) / youngs_modulus
    arm = np.cos(alpha)[:, None] * (y_c[:, None] - y) - (h_c * np.sin(alpha))[:, None]
    return np.sum(w * arm**2 / second_moment, axis=-1) / youngs_modulus


def shear_compliance(w, area, alpha, shear_modulus, shear_factor: float = SHEAR_FACTOR):
    """Shear compliance 1/k_s [m/N] (Yang & Lin 1987; Tian 2004, eq. 2.21).

    1/k_s = integral 1.2 cos^2(alpha) / (G A(y)) dy

    Parameters
    ----------
    w : ndarray (n, q), or (q,) for nodes shared by all contacts
        Quadrature weights along the centreline [m].
    area : ndarray (n, q) or (q,)
        A at the nodes [m^2].
    alpha : ndarray (n,)
        Load angle to the normal of the centreline [rad].
    shear_modulus : float
        G [Pa].
    shear_factor : float
        Shear correction factor of the section (1.2 for a rectangle, :data:`SHEAR_FACTOR`).
    """
    return shear_factor * np.cos(alpha) ** 2 * np.sum(w / area, axis=-1) / shear_modulus


def axial_compliance(w, area, alpha, youngs_modulus):
    """Axial-compression compliance 1/k_a [m/N] (Tian 2004, eq. 2.22).

    1/k_a = integral sin^2(alpha) / (E A(y)) dy

    Parameters
    ----------
    w : ndarray (n, q), or (q,) for nodes shared by all contacts
        Quadrature weights along the centreline [m].
    area : ndarray (n, q) or (q,)
        A at the nodes [m^2].
    alpha : ndarray (n,)
        Load angle to the normal of the centreline [rad].
    youngs_modulus : float
        E [Pa].
    """
    return np.sin(alpha) ** 2 * np.sum(w / area, axis=-1) / youngs_modulus


def hertz_compliance(width, youngs_modulus_1, poisson_1, youngs_modulus_2=None, poisson_2=None):
    """Hertzian contact compliance 1/k_h [m/N] of a line contact of length ``width``.

    k_h = pi L E* / 2 with 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2, which for identical materials is
    k_h = pi E L / (4 (1 - nu^2)) (Yang & Lin 1987; Tian 2004, eq. 2.17). Independent of the load
    and of the contact position; ``width`` may be an array (a pit shortens the contact line).

    Parameters
    ----------
    width : float or array_like
        Length L of the contact line [m].
    youngs_modulus_1 : float
        Young's modulus of the first body E1 [Pa].
    poisson_1 : float
        Poisson's ratio of the first body nu1.
    youngs_modulus_2 : float or None
        Young's modulus of the second body E2 [Pa]; ``None``: the first body's (and then its
        Poisson's ratio too).
    poisson_2 : float or None
        Poisson's ratio of the second body nu2.
    """
    if youngs_modulus_2 is None:
        youngs_modulus_2, poisson_2 = youngs_modulus_1, poisson_1
    inv_e_star = (1 - poisson_1**2) / youngs_modulus_1 + (1 - poisson_2**2) / youngs_modulus_2
    return 2.0 * inv_e_star / (math.pi * np.asarray(width, dtype=float))


@cache
def sainsot_coefficients() -> dict[str, tuple[float, ...]]:
    """Sainsot et al. (2004) Table 1: X* -> (A, B, C, D, E, F), read from the package data."""
    text = (
        resources.files("gearvib.data")
        .joinpath("sainsot2004_foundation.csv")
        .read_text(encoding="utf-8")
    )
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    return {r["coefficient"]: tuple(float(r[k]) for k in "ABCDEF") for r in rows}


def _poly(coeffs, h_f, theta_f):
    a, b, c, d, e, f = coeffs
    return a / theta_f**2 + b * h_f**2 + c * h_f / theta_f + d / theta_f + e * h_f + f


def foundation_compliance(u_f, s_f, h_f, theta_f, alpha, youngs_modulus, width, warn=True):
    """Fillet-foundation compliance 1/k_f [m/N] (Sainsot, Velex & Duverger 2004, eq. 7).

    1/k_f = cos^2(alpha) / (E L) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2(alpha))]

    with X* = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f + E h_f + F (Table 1).

    Parameters
    ----------
    u_f : ndarray
        Distance along the centreline from the root circle to the point where the load line
        crosses the centreline [m].
    s_f : float
        Tooth thickness at the root circle, the arc 2 r_f theta_f [m].
    h_f : float
        r_f / r_int: root radius over bore (or rim) radius.
    theta_f : float
        Half-angle of the tooth at the root circle [rad].
    alpha : ndarray
        Load angle to the normal of the centreline [rad].
    youngs_modulus, width : float or ndarray
        E [Pa] and the face width L [m] (a pit may reduce it).
    warn : bool
        Warn (:class:`~gearvib.errors.FittedRangeWarning`) when h_f or theta_f lie outside
        :data:`SAINSOT_RANGE`.
    """
    if warn:
        for name, value in (("h_f", h_f), ("theta_f", theta_f)):
            lo, hi = SAINSOT_RANGE[name]
            if not lo <= value <= hi:
                warnings.warn(
                    f"Sainsot's foundation formula is used with {name} = {value:.4g}, outside the "
                    f"range [{lo}, {hi}] it was fitted on",
                    FittedRangeWarning,
                    stacklevel=3,
                )
    c = sainsot_coefficients()
    lstar, mstar, pstar, qstar = (_poly(c[k], h_f, theta_f) for k in "LMPQ")
    ratio = np.asarray(u_f) / s_f
    return (
        np.cos(alpha) ** 2
        / (youngs_modulus * np.asarray(width, dtype=float))
        * (lstar * ratio**2 + mstar * ratio + pstar * (1 + qstar * np.tan(alpha) ** 2))
    )
