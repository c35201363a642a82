"""Parameters of the dynamic model besides the gears themselves, and the literature defaults.

:data:`LITERATURE_DEFAULTS` is the one source of the default support stiffness and damping,
friction coefficient and mesh damping ratio; :class:`DynamicParameters` takes its defaults from
it. :class:`StaticTransmissionError` is the profile-error excitation; :class:`Housing` adds a
casing carrying both supports.

References
----------
Kahraman, A., & Singh, R. (1991). Interactions between time-varying mesh stiffness and clearance
non-linearities in a geared system. *J. Sound Vib.*, 146(1), 135-156.
https://doi.org/10.1016/0022-460X(91)90527-Q

Vaishya, M., & Singh, R. (2001). Analysis of periodically varying gear mesh systems with
Coulomb friction using Floquet theory. *J. Sound Vib.*, 243(3), 525-545.
https://doi.org/10.1006/jsvi.2000.3419
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ParameterError, check_range

__all__ = ["LITERATURE_DEFAULTS", "DynamicParameters", "Housing", "StaticTransmissionError"]

#: Literature values used as defaults, with where they come from.
LITERATURE_DEFAULTS = {
    "support_stiffness": (
        6.56e8,
        "N/m",
        "bearing stiffness of small test-rig gear pairs as quoted in the gear-dynamics "
        "literature (the original measurement not traced)",
    ),
    "support_damping": (
        1.8e3,
        "N s/m",
        "bearing damping of small test-rig gear pairs as quoted in the gear-dynamics "
        "literature (the original measurement not traced)",
    ),
    "friction": (
        0.05,
        "",
        "equivalent friction coefficient, 0.03 to 0.1 in the literature (Vaishya & Singh 2001)",
    ),
    "mesh_damping_ratio": (
        0.07,
        "",
        "mesh damping ratio, 0.03 to 0.17 in the literature (Kahraman & Singh 1991)",
    ),
}


@dataclass(frozen=True)
class StaticTransmissionError:
    """Static transmission error (profile error) excitation, periodic in the mesh cycle.

    ``e(theta) = sum_k amplitudes[k] cos((k + 1) z1 theta + phases[k])`` along the line of action,
    with ``theta`` the pinion angle: harmonic k + 1 of the mesh frequency. The mesh force becomes
    ``k_m (delta - e) + c_m (delta' - e')``.

    Parameters
    ----------
    amplitudes : sequence of float
        Amplitude of each mesh harmonic [m] (>= 0, below 1 mm).
    phases : sequence of float, optional
        Phase of each harmonic [rad] (default 0).
    """

    amplitudes: tuple[float, ...] = ()
    phases: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        amps = tuple(float(a) for a in np.atleast_1d(self.amplitudes))
        for i, a in enumerate(amps):
            check_range(
                f"transmission_error.amplitudes[{i}]", a, 0.0, 1e-3, low_inclusive=True, unit="m"
            )
        ph = tuple(float(p) for p in np.atleast_1d(self.phases)) if len(self.phases) else ()
        if ph and len(ph) != len(amps):
            raise ParameterError(
                "transmission_error.phases", ph, f"{len(amps)} phases, one per amplitude"
            )
        object.__setattr__(self, "amplitudes", amps)
        object.__setattr__(self, "phases", ph or (0.0,) * len(amps))

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Amplitudes [m], harmonic orders and phases [rad] as arrays (for the kernels)."""
        n = len(self.amplitudes)
        return (
            np.array(self.amplitudes, float),
            np.arange(1, n + 1, dtype=float),
            np.array(self.phases, float),
        )

    def value(self, angle, teeth: int) -> np.ndarray:
        """The transmission error at some pinion angles.

        Parameters
        ----------
        angle : array_like
            Pinion angles [rad].
        teeth : int
            Pinion teeth z1 (the mesh frequency is z1 times the shaft's).

        Returns
        -------
        ndarray
            e [m], the shape of ``angle``.
        """
        return self.evaluate(angle, teeth, 0.0)[0]

    def evaluate(self, angle, teeth: int, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """The transmission error and its rate at some pinion angles, at a constant speed.

        The one evaluator of the excitation outside the compiled kernels (which evaluate the
        same series per step).

        Parameters
        ----------
        angle : array_like
            Pinion angles [rad].
        teeth : int
            Pinion teeth z1.
        omega : float
            Pinion speed [rad/s].

        Returns
        -------
        e, e_rate : ndarray
            e [m] and de/dt [m/s], the shape of ``angle``.
        """
        th = np.asarray(angle, float)
        if not self.amplitudes:
            return np.zeros_like(th), np.zeros_like(th)
        a, o, p = self.arrays()
        arg = o * teeth * th[..., None] + p
        e = np.sum(a * np.cos(arg), axis=-1)
        ed = -np.sum(a * o * teeth * omega * np.sin(arg), axis=-1)
        return e, ed


@dataclass(frozen=True)
class Housing:
    """A housing (or bearing pedestal) carrying both gears' supports: x and y DOFs ``x_h, y_h``.

    The gears' supports connect each gear centre to the housing instead of to the ground; the
    housing sits on its own mounts to the ground. Its acceleration is what an accelerometer on
    the casing measures. The defaults are illustrative for a small test-rig gearbox; identify
    them from an impact test (FRF updating) for a real rig.

    Parameters
    ----------
    mass : float
        Housing mass taking part in the motion [kg] (default 5 kg).
    stiffness : float or (float, float)
        Mount stiffness to the ground in x and y [N/m] (default 1e8).
    damping : float or (float, float)
        Mount damping in x and y [N s/m] (default 2e3).
    """

    mass: float = 5.0
    stiffness: float | tuple[float, float] = 1.0e8
    damping: float | tuple[float, float] = 2.0e3

    def __post_init__(self) -> None:
        check_range("housing.mass", self.mass, 0.0, 1e5, unit="kg")
        k = _pair_of(self.stiffness, "housing.stiffness")
        c = _pair_of(self.damping, "housing.damping")
        for i, v in enumerate(k):
            check_range(f"housing.stiffness[{'xy'[i]}]", v, 0.0, 1e13, unit="N/m")
        for i, v in enumerate(c):
            check_range(
                f"housing.damping[{'xy'[i]}]", v, 0.0, 1e8, low_inclusive=True, unit="N s/m"
            )
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "damping", c)


def _pair_of(value, name: str) -> tuple[float, float]:
    if np.ndim(value) == 0:
        return (float(value), float(value))
    v = tuple(float(x) for x in value)
    if len(v) != 2:
        raise ParameterError(name, value, "one number or (x, y)")
    return v


@dataclass(frozen=True)
class DynamicParameters:
    """Parameters of the dynamic model besides the gears' geometry, masses and inertias.

    Defaults are literature values (:data:`LITERATURE_DEFAULTS`): support stiffness 6.56e8 N/m
    and damping 1.8e3 N s/m (values quoted for small test rigs), friction coefficient 0.05,
    mesh damping ratio 0.07.

    Parameters
    ----------
    support_stiffness : float or (float, float)
        Bearing stiffness of both gears in x and y [N/m], > 0.
    support_damping : float or (float, float)
        Bearing damping of both gears in x and y [N s/m], >= 0.
    pinion_support, gear_support : (kx, ky, cx, cy) or None
        Per-gear overrides [N/m, N/m, N s/m, N s/m].
    friction : float
        Equivalent Coulomb friction coefficient f in [0, 0.5].
    mesh_damping_ratio : float
        Mesh damping ratio zeta in [0, 1), used when ``mesh_damping`` is None:
        ``c_m = 2 zeta sqrt(k_mean m_e)``, ``m_e = I_p I_g / (R_bp^2 I_g + R_bg^2 I_p)``.
    mesh_damping : float or None
        Mesh damping c_m [N s/m] given as a value (overrides the ratio).
    backlash : float or None
        ``None``: linear mesh (no contact loss; the contact-loss flag marks where the mesh force
        would pull). A value b >= 0 [m, along the LOA]: the teeth separate when the deflection
        drops below zero and the mesh force is zero until the back flanks meet at ``-b``
        (Kahraman & Singh 1991); ``math.inf`` never meets the back flank. A contact force
        never pulls (the damping term is clipped at zero). Where k_m is 0 (no pair in contact:
        a missing or broken tooth) the mesh force is 0; such a mesh with ``None`` here is run
        with ``math.inf`` and a :class:`ContactLossWarning`.
    transmission_error : StaticTransmissionError or None
        Static transmission error excitation.
    housing : Housing or None
        Add a housing carrying both supports.
    """

    support_stiffness: float | tuple[float, float] = LITERATURE_DEFAULTS["support_stiffness"][0]
    support_damping: float | tuple[float, float] = LITERATURE_DEFAULTS["support_damping"][0]
    pinion_support: tuple[float, float, float, float] | None = None
    gear_support: tuple[float, float, float, float] | None = None
    friction: float = LITERATURE_DEFAULTS["friction"][0]
    mesh_damping_ratio: float = LITERATURE_DEFAULTS["mesh_damping_ratio"][0]
    mesh_damping: float | None = None
    backlash: float | None = None
    transmission_error: StaticTransmissionError | None = None
    housing: Housing | None = None

    def __post_init__(self) -> None:
        k = _pair_of(self.support_stiffness, "support_stiffness")
        c = _pair_of(self.support_damping, "support_damping")
        object.__setattr__(self, "support_stiffness", k)
        object.__setattr__(self, "support_damping", c)
        for name in ("pinion_support", "gear_support"):
            v = getattr(self, name)
            if v is not None:
                v = tuple(float(x) for x in v)
                if len(v) != 4:
                    raise ParameterError(name, v, "(kx, ky, cx, cy) in N/m and N s/m")
                object.__setattr__(self, name, v)
        for name, (kx, ky, cx, cy) in self.supports().items():
            for d, kv in zip("xy", (kx, ky), strict=True):
                check_range(f"{name}.stiffness_{d}", kv, 0.0, 1e13, unit="N/m")
            for d, cv in zip("xy", (cx, cy), strict=True):
                check_range(f"{name}.damping_{d}", cv, 0.0, 1e8, low_inclusive=True, unit="N s/m")
        check_range("friction", self.friction, 0.0, 0.5, low_inclusive=True, high_inclusive=True)
        check_range("mesh_damping_ratio", self.mesh_damping_ratio, 0.0, 1.0, low_inclusive=True)
        if self.mesh_damping is not None:
            check_range(
                "mesh_damping", self.mesh_damping, 0.0, 1e8, low_inclusive=True, unit="N s/m"
            )
        if self.backlash is not None and not (
            isinstance(self.backlash, (int, float))
            and (self.backlash >= 0 or self.backlash == math.inf)
            and not math.isnan(self.backlash)
        ):
            raise ParameterError("backlash", self.backlash, "None, a length >= 0 m, or inf")
        if self.backlash is not None and math.isfinite(self.backlash) and self.backlash > 1e-2:
            raise ParameterError("backlash", self.backlash, "a length in [0, 0.01] m, or inf")
        if self.transmission_error is not None and not isinstance(
            self.transmission_error, StaticTransmissionError
        ):
            raise ParameterError(
                "transmission_error", self.transmission_error, "a StaticTransmissionError or None"
            )
        if self.housing is not None and not isinstance(self.housing, Housing):
            raise ParameterError("housing", self.housing, "a Housing or None")

    def supports(self) -> dict[str, tuple[float, float, float, float]]:
        """(kx, ky, cx, cy) of each gear's support."""
        k, c = self.support_stiffness, self.support_damping
        base = (k[0], k[1], c[0], c[1])
        return {
            "pinion_support": self.pinion_support or base,
            "gear_support": self.gear_support or base,
        }

    def replace(self, **changes) -> DynamicParameters:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)
