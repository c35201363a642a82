"""The tooth integrals by adaptive quadrature: a slow, independent cross-check of :mod:`.mesh`.

``gearvib.stiffness.mesh`` integrates with fixed-order Gauss-Legendre rules, vectorised over all
contact positions. This module computes the same bending, shear and axial integrals of one
tooth, one contact point at a time, with ``scipy.integrate.quad`` over the fillet and the
involute (told where a fault's sections jump). The tests use it to show the fast rule's accuracy
and the benchmark uses it as the baseline; it is not meant for production use.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import integrate

from . import energy

__all__ = ["adaptive_tooth_compliance"]


def adaptive_tooth_compliance(
    gear,
    radius: float,
    *,
    epsrel: float = 1e-13,
    foundation: bool = False,
    faulty=None,
    combined: bool = False,
) -> dict[str, float]:
    """Bending, shear and axial compliance [m/N] of a tooth loaded at ``radius`` [m].

    With ``foundation=True`` the (closed-form) fillet-foundation term of a healthy tooth is added
    to the mapping. With ``faulty`` (a :class:`~gearvib.stiffness.faults.FaultyTooth`) the
    sections are the faulty tooth's, evaluated point by point.

    Parameters
    ----------
    gear : Gear
        The gear whose tooth is loaded.
    radius : float
        Contact radius on the involute [m].
    epsrel : float
        Relative tolerance of :func:`scipy.integrate.quad`.
    foundation : bool
        Add the fillet-foundation term of a healthy tooth (closed form).
    faulty : FaultyTooth, optional
        The faults on this tooth (default: a healthy tooth).
    combined : bool
        Integrate the bending, shear and axial energies as one ``"beam"`` term (one quadrature
        instead of three).

    Returns
    -------
    dict of str to float
        Compliance [m/N] of each term.
    """
    prof = gear.profile
    t_c = float(gear.roll_parameter(radius))
    h_c, y_c = (float(v) for v in prof.involute_point(t_c))
    alpha = t_c - gear.base_half_angle
    e, g, width = gear.material.youngs_modulus, gear.material.shear_modulus, gear.face_width
    ca, sa = math.cos(alpha), math.sin(alpha)

    def terms(h, y):
        if faulty is None:
            area = 2 * h * width
            second = (2 * h) ** 3 * width / 12
        else:
            a, i = faulty.sections(np.array([[float(y)]]), np.array([[float(h)]]))
            area, second = float(a[0, 0]), float(i[0, 0])
        arm = ca * (y_c - y) - h_c * sa
        return arm**2 / (e * second), 1.2 * ca**2 / (g * area), sa**2 / (e * area)

    fb, ib = faulty.quadrature_breaks(gear) if faulty is not None else ([], [])
    lo, hi = sorted((prof.phi_root, prof.phi_form))
    fb = [b for b in fb if lo < b < hi] or None
    ib = [b for b in ib if prof.t_form < b < t_c] or None

    def pick(h, y, k):
        values = terms(h, y)
        return sum(values) if k is None else values[k]

    out = {}
    names = [(None, "beam")] if combined else list(enumerate(("bending", "shear", "axial")))
    for k, name in names:
        fillet = integrate.quad(
            lambda p, k=k: pick(*prof.fillet_point(p), k) * float(prof.fillet_dy(p)),
            prof.phi_root,
            prof.phi_form,
            epsabs=0,
            epsrel=epsrel,
            limit=400,
            points=fb,
        )[0]
        involute = integrate.quad(
            lambda t, k=k: pick(*prof.involute_point(t), k) * float(prof.involute_dy(t)),
            prof.t_form,
            t_c,
            epsabs=0,
            epsrel=epsrel,
            limit=400,
            points=ib,
        )[0]
        out[name] = fillet + involute
    if foundation:
        r_f, theta_f = gear.root_radius, prof.root_half_angle
        out["foundation"] = float(
            energy.foundation_compliance(
                y_c - h_c * math.tan(alpha) - r_f,
                2 * r_f * theta_f,
                r_f / gear.bore_radius,
                theta_f,
                alpha,
                e,
                width,
                warn=False,
            )
        )
    return out
