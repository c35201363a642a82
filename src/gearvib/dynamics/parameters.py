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
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import ParameterError, check_range
from ..stiffness.lte import TipRelief

__all__ = [
    "LITERATURE_DEFAULTS",
    "DynamicParameters",
    "Housing",
    "StaticTransmissionError",
    "Support",
    "read_supports",
    "write_supports",
]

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
    """Static transmission error excitation: a cosine series in the pinion angle.

    ``e(theta) = sum_k amplitudes[k] cos(orders[k] z1 theta + phases[k])`` along the line of
    action, with ``theta`` the pinion angle and the orders in mesh harmonics: by default
    1, 2, 3 ... (a profile error repeating every mesh period). Fractional orders describe
    errors that vary tooth by tooth: order ``n / z1`` is the n-th shaft order of the pinion,
    ``n / z2`` the n-th of the gear (its eccentricity, its pitch errors). The series then
    repeats every :attr:`period_revolutions` pinion revolutions, which the simulation's
    stiffness period must cover (:func:`gearvib.simulate` takes care of it). The mesh force
    becomes ``k_m (delta - e) + c_m (delta' - e')``. :meth:`from_profile` makes the series of a
    sampled error (the tooth-by-tooth errors of :mod:`gearvib.gear_errors`).

    Parameters
    ----------
    amplitudes : sequence of float
        Amplitude of each term [m] (>= 0, below 1 mm).
    phases : sequence of float, optional
        Phase of each term [rad] (default 0).
    orders : sequence of float, optional
        Order of each term in mesh harmonics, > 0 (default 1, 2, 3 ...).
    period_revolutions : int
        Pinion revolutions after which the series repeats (default 1; the orders must be
        multiples of ``1 / (z1 period_revolutions)``, checked by the simulation).
    """

    amplitudes: tuple[float, ...] = ()
    phases: tuple[float, ...] = ()
    orders: tuple[float, ...] = ()
    period_revolutions: int = 1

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
        orders = tuple(float(o) for o in np.atleast_1d(self.orders)) if len(self.orders) else ()
        if orders and len(orders) != len(amps):
            raise ParameterError(
                "transmission_error.orders", orders, f"{len(amps)} orders, one per amplitude"
            )
        for i, o in enumerate(orders):
            check_range(f"transmission_error.orders[{i}]", o, 0.0, 1e4, unit="mesh harmonics")
        object.__setattr__(
            self, "orders", orders or tuple(float(k) for k in range(1, len(amps) + 1))
        )
        from ..errors import check_integer

        object.__setattr__(
            self,
            "period_revolutions",
            check_integer(
                "transmission_error.period_revolutions", self.period_revolutions, 1, 100000
            ),
        )

    @classmethod
    def from_profile(
        cls, angle, error, teeth: int, *, revolutions: int = 1, terms: int = 200
    ) -> StaticTransmissionError:
        """The series of a transmission error sampled over its period.

        Parameters
        ----------
        angle : array_like
            Pinion angles [rad], uniformly spaced over ``revolutions`` revolutions from 0 (the
            end excluded).
        error : array_like
            The transmission error at them [m].
        teeth : int
            Pinion teeth z1 (the orders are in mesh harmonics).
        revolutions : int
            The period of ``error`` in pinion revolutions (a gear's errors: the hunting period,
            ``GearPair.hunting_revolutions``).
        terms : int
            How many terms to keep: the largest (default 200). The mean is dropped (a constant
            error moves nothing).

        Returns
        -------
        StaticTransmissionError
        """
        from ..errors import check_integer

        th = np.asarray(angle, float)
        e = np.asarray(error, float)
        if th.ndim != 1 or e.shape != th.shape or th.size < 4:
            raise ParameterError("error", f"shape {e.shape}", "one value per angle (4 or more)")
        if not np.all(np.isfinite(e)):
            raise ParameterError("error", "NaN or infinite", "finite values [m]")
        revolutions = check_integer("revolutions", revolutions, 1, 100000)
        terms = check_integer("terms", terms, 1, 100000)
        span = 2 * np.pi * revolutions
        step = span / th.size
        if not np.allclose(th, th[0] + step * np.arange(th.size), rtol=0, atol=1e-9 * span):
            raise ParameterError(
                "angle", "not uniform over the period", f"{th.size} angles spaced {step:g} rad"
            )
        c = np.fft.rfft(e) / th.size
        c[1:] *= 2.0
        if th.size % 2 == 0:
            c[-1] /= 2.0
        c[0] = 0.0
        # the phase at angle 0: the samples start at th[0]
        m = np.arange(c.size)
        c = c * np.exp(-1j * m * th[0] / revolutions)
        keep = np.argsort(np.abs(c))[::-1][:terms]
        keep = np.sort(keep[np.abs(c[keep]) > 1e-12 * np.abs(c).max()])
        orders = keep / (revolutions * teeth)
        return cls(
            amplitudes=tuple(np.abs(c[keep])),
            phases=tuple(np.angle(c[keep])),
            orders=tuple(orders),
            period_revolutions=revolutions,
        )

    @classmethod
    def from_gear_errors(
        cls,
        pair,
        pinion_errors=None,
        gear_errors=None,
        *,
        terms: int = 60,
        points_per_mesh: int = 16,
    ) -> StaticTransmissionError:
        """The transmission error of both gears' manufacturing errors, as a series.

        The unloaded error of :func:`gearvib.gear_errors.transmission_error` (the pairs in
        contact weighted equally) sampled over the hunting period (over one pinion revolution
        when only the pinion has errors), then :meth:`from_profile`.

        Parameters
        ----------
        pair : GearPair
            The pair.
        pinion_errors, gear_errors : GearErrors, optional
            Each gear's errors (:meth:`gearvib.gear_errors.GearErrors.from_grade`); None: none.
        terms : int
            Terms kept, the largest (default 60).
        points_per_mesh : int
            Samples per mesh period (default 16).

        Returns
        -------
        StaticTransmissionError
        """
        from .. import gear_errors as ge
        from ..errors import check_integer

        pe = pinion_errors if pinion_errors is not None else ge.GearErrors.none(pair.pinion)
        gr = gear_errors if gear_errors is not None else ge.GearErrors.none(pair.gear)
        points = check_integer("points_per_mesh", points_per_mesh, 4, 1024)
        revs = 1 if gear_errors is None else int(pair.hunting_revolutions)
        n = pair.pinion.teeth * revs * points
        angle = np.arange(n) * (2 * np.pi * revs / n)
        e = ge.transmission_error(pair, pe, gr, angle, combine="weighted")
        return cls.from_profile(angle, e, pair.pinion.teeth, revolutions=revs, terms=terms)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Amplitudes [m], orders [mesh harmonics] and phases [rad] as arrays (for the kernels)."""
        return (
            np.array(self.amplitudes, float),
            np.array(self.orders, float),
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


#: The fields of a :class:`Support`, as the supports file names them.
SUPPORT_KEYS = (
    "stiffness_x",
    "stiffness_y",
    "damping_x",
    "damping_y",
    "stiffness_xy",
    "damping_xy",
)


@dataclass(frozen=True)
class Support:
    """A gear's bearing support in the x-y plane: 2 x 2 stiffness and damping, cross terms too.

    The support force on the gear centre is ``-K [x, y] - C [x', y']`` relative to the ground
    (or to the housing when there is one), with ``K = [[k_x, k_xy], [k_xy, k_y]]`` and ``C``
    likewise: the ``k_ij, c_ij`` of the study's section 4.1, as identified from hammer-test FRFs
    (:func:`gearvib.updating.fit_supports`).

    Parameters
    ----------
    stiffness_x, stiffness_y : float
        Direct stiffness in x and y [N/m], in (0, 1e13).
    damping_x, damping_y : float
        Direct damping in x and y [N s/m], in [0, 1e8) (default 0).
    stiffness_xy : float
        Cross stiffness [N/m] (default 0), with ``k_xy^2 < k_x k_y`` (a stable support).
    damping_xy : float
        Cross damping [N s/m] (default 0), with ``c_xy^2 <= c_x c_y`` (no energy created).
    """

    stiffness_x: float
    stiffness_y: float
    damping_x: float = 0.0
    damping_y: float = 0.0
    stiffness_xy: float = 0.0
    damping_xy: float = 0.0

    def __post_init__(self) -> None:
        for d in "xy":
            check_range(f"stiffness_{d}", getattr(self, f"stiffness_{d}"), 0.0, 1e13, unit="N/m")
            check_range(
                f"damping_{d}",
                getattr(self, f"damping_{d}"),
                0.0,
                1e8,
                low_inclusive=True,
                unit="N s/m",
            )
        kxy, cxy = float(self.stiffness_xy), float(self.damping_xy)
        kmax = math.sqrt(float(self.stiffness_x) * float(self.stiffness_y))
        cmax = math.sqrt(float(self.damping_x) * float(self.damping_y))
        check_range("stiffness_xy", kxy, -kmax, kmax, unit="N/m (|k_xy| < sqrt(k_x k_y))")
        check_range(
            "damping_xy",
            cxy,
            -cmax,
            cmax,
            low_inclusive=True,
            high_inclusive=True,
            unit="N s/m (|c_xy| <= sqrt(c_x c_y))",
        )
        for name in SUPPORT_KEYS:
            object.__setattr__(self, name, float(getattr(self, name)))

    @classmethod
    def of(cls, value, name: str = "support") -> Support:
        """A Support from a Support, a ``(kx, ky, cx, cy)`` tuple or a mapping of its fields.

        Parameters
        ----------
        value : Support, sequence of 4 float or dict
            The support: ``(kx, ky, cx, cy)`` [N/m, N/m, N s/m, N s/m] or the fields by name.
        name : str
            Its name in an error message.

        Returns
        -------
        Support
        """
        if isinstance(value, Support):
            return value
        if isinstance(value, dict):
            try:
                return cls(**value)
            except TypeError:
                raise ParameterError(
                    name,
                    value,
                    "keys among stiffness_x, stiffness_y, damping_x, damping_y, "
                    "stiffness_xy, damping_xy",
                ) from None
        v = tuple(float(x) for x in value)
        if len(v) != 4:
            raise ParameterError(name, v, "(kx, ky, cx, cy) in N/m and N s/m, or a Support")
        return cls(*v)

    @property
    def stiffness_matrix(self) -> np.ndarray:
        """K [N/m], 2 x 2 on (x, y)."""
        return np.array(
            [[self.stiffness_x, self.stiffness_xy], [self.stiffness_xy, self.stiffness_y]]
        )

    @property
    def damping_matrix(self) -> np.ndarray:
        """C [N s/m], 2 x 2 on (x, y)."""
        return np.array([[self.damping_x, self.damping_xy], [self.damping_xy, self.damping_y]])

    def as_tuple(self) -> tuple[float, float, float, float]:
        """(kx, ky, cx, cy): the direct terms."""
        return (self.stiffness_x, self.stiffness_y, self.damping_x, self.damping_y)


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
    pinion_support, gear_support : Support, (kx, ky, cx, cy) or None
        Per-gear overrides [N/m, N/m, N s/m, N s/m]; a :class:`Support` also carries cross
        terms (as identified by :func:`gearvib.updating.fit_supports`).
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
    extended_contact : bool or None
        Let the pairs touch beyond their contact windows, at the tip corners, once the
        deflection closes the corner's gap (the extension of the contact ratio under load;
        :func:`gearvib.loaded_transmission_error`). None (default): where k_m reaches 0 (a
        missing or broken tooth), whose neighbours then carry the load; True: always (a
        nonlinear contact: needs ``backlash``); False: the nominal windows only.
    pinion_relief, gear_relief : TipRelief or None
        Tip relief of the pinion's and the gear's teeth (:class:`gearvib.TipRelief`): each
        pair carries load once the deflection closes the gap the reliefs open at its contact,
        as in :func:`gearvib.loaded_transmission_error`; the pairs also touch beyond their
        windows, at the relieved corners. A nonlinear contact: without a ``backlash`` it runs
        with one-sided contact (``math.inf``).
    """

    support_stiffness: float | tuple[float, float] = LITERATURE_DEFAULTS["support_stiffness"][0]
    support_damping: float | tuple[float, float] = LITERATURE_DEFAULTS["support_damping"][0]
    pinion_support: Support | tuple[float, float, float, float] | None = None
    gear_support: Support | tuple[float, float, float, float] | None = None
    friction: float = LITERATURE_DEFAULTS["friction"][0]
    mesh_damping_ratio: float = LITERATURE_DEFAULTS["mesh_damping_ratio"][0]
    mesh_damping: float | None = None
    backlash: float | None = None
    transmission_error: StaticTransmissionError | None = None
    housing: Housing | None = None
    extended_contact: bool | None = None
    pinion_relief: TipRelief | None = None
    gear_relief: TipRelief | None = None

    def __post_init__(self) -> None:
        k = _pair_of(self.support_stiffness, "support_stiffness")
        c = _pair_of(self.support_damping, "support_damping")
        object.__setattr__(self, "support_stiffness", k)
        object.__setattr__(self, "support_damping", c)
        for name in ("pinion_support", "gear_support"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, Support):
                try:
                    v = Support.of(v, name)
                except ParameterError as exc:
                    n = exc.name if exc.name == name else f"{name}.{exc.name}"
                    raise ParameterError(n, exc.value, exc.allowed) from None
                object.__setattr__(self, name, v)
        for d, kv in zip("xy", k, strict=True):  # one number given: named as given
            name = "support_stiffness" if k[0] == k[1] else f"support_stiffness[{d}]"
            check_range(name, kv, 0.0, 1e13, unit="N/m")
        for d, cv in zip("xy", c, strict=True):
            name = "support_damping" if c[0] == c[1] else f"support_damping[{d}]"
            check_range(name, cv, 0.0, 1e8, low_inclusive=True, unit="N s/m")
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
        if self.extended_contact not in (None, True, False):
            raise ParameterError("extended_contact", self.extended_contact, "None, True or False")
        for name in ("pinion_relief", "gear_relief"):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), TipRelief):
                raise ParameterError(name, getattr(self, name), "a gearvib.TipRelief or None")
        if self.extended_contact is True and self.backlash is None:
            raise ParameterError(
                "extended_contact",
                True,
                "with a backlash (a value or inf): the pairs beyond their windows make the "
                "contact nonlinear",
            )

    def supports(self) -> dict[str, tuple[float, float, float, float]]:
        """(kx, ky, cx, cy) of each gear's support (the direct terms; :meth:`support_of` has all)."""
        return {
            name: self.support_of(name).as_tuple() for name in ("pinion_support", "gear_support")
        }

    def support_of(self, name: str) -> Support:
        """The :class:`Support` of one gear, its own or the common one.

        Parameters
        ----------
        name : {"pinion_support", "gear_support"}
            Which gear's.

        Returns
        -------
        Support
        """
        if name not in ("pinion_support", "gear_support"):
            raise ParameterError("support", name, "pinion_support or gear_support")
        own = getattr(self, name)
        if own is not None:
            return own
        k, c = self.support_stiffness, self.support_damping
        return Support(k[0], k[1], c[0], c[1])

    def replace(self, **changes) -> DynamicParameters:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


# -- the supports file ---------------------------------------------------------------------------
HOUSING_KEYS = ("mass", "stiffness_x", "stiffness_y", "damping_x", "damping_y")
_KEY_UNITS = {
    "stiffness": ("N/m", "stiffness"),
    "damping": ("N s/m", "damping"),
    "mass": ("kg", "mass"),
}


def write_supports(path, parameters: DynamicParameters, *, comments: Sequence[str] = ()) -> Path:
    """Write the supports (and housing) of ``parameters`` as a ``supports.toml`` file.

    The file has a ``[pinion_support]`` and a ``[gear_support]`` table (``stiffness_x``,
    ``stiffness_y``, ``damping_x``, ``damping_y``, ``stiffness_xy``, ``damping_xy``, SI values)
    and a ``[housing]`` table when there is one (``mass``, ``stiffness_x`` ...);
    :func:`read_supports` reads it back, ``gearvib simulate --supports FILE`` and
    ``gearvib.simulate(..., supports=FILE)`` use it. Written to a temporary name and renamed,
    so a stopped write leaves no partial file.

    Parameters
    ----------
    path : str or Path
        The file to write.
    parameters : DynamicParameters
        Whose supports are written.
    comments : sequence of str
        Lines written as comments at the top (where the values came from).

    Returns
    -------
    Path
    """
    import os

    if not isinstance(parameters, DynamicParameters):
        raise ParameterError("parameters", type(parameters).__name__, "a DynamicParameters")
    lines = [f"# {c}" for c in comments]
    for name in ("pinion_support", "gear_support"):
        s = parameters.support_of(name)
        lines += ["", f"[{name}]"]
        for key in SUPPORT_KEYS:
            lines.append(f"{key} = {getattr(s, key)!r}  # {_KEY_UNITS[key.split('_')[0]][0]}")
    h = parameters.housing
    if h is not None:
        lines += ["", "[housing]", f"mass = {h.mass!r}  # kg"]
        for what in ("stiffness", "damping"):
            for i, d in enumerate("xy"):
                lines.append(f"{what}_{d} = {getattr(h, what)[i]!r}  # {_KEY_UNITS[what][0]}")
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_text("\n".join(lines).lstrip("\n") + "\n", encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_supports(source) -> dict:
    """The supports (and housing) of a ``supports.toml`` file, as :class:`DynamicParameters`
    fields.

    Values are SI numbers, or strings with a unit (``"6.5e8 N/m"``, ``"2 kg"``); a key not
    given keeps the default (the cross terms 0). Use as
    ``DynamicParameters(**read_supports(path))``, ``params.replace(**read_supports(path))``
    or ``gearvib.simulate(..., supports=path)``.

    Parameters
    ----------
    source : str, Path or dict
        The file, or its tables already read.

    Returns
    -------
    dict
        ``pinion_support`` and ``gear_support`` (:class:`Support`), and ``housing``
        (:class:`Housing`) when the file has one.

    Raises
    ------
    ParameterError
        For a missing file, bad TOML, an unknown table or key, or a value out of range: the
        message names the file and key.
    """
    import tomllib

    from ..units import parse_quantity

    where = "supports"
    if isinstance(source, dict):
        tables = source
    else:
        path = Path(source)
        where = path.name
        try:
            tables = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ParameterError("supports", str(path), "an existing supports.toml file") from None
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            raise ParameterError("supports", str(path), f"a readable TOML file ({exc})") from None
    allowed = {
        "pinion_support": SUPPORT_KEYS,
        "gear_support": SUPPORT_KEYS,
        "housing": HOUSING_KEYS,
    }
    out: dict = {}
    for table, body in tables.items():
        if table not in allowed:
            if table in ("fit", "gearvib"):  # information written beside the values
                continue
            raise ParameterError(f"{where}: [{table}]", table, "tables " + ", ".join(allowed))
        if not isinstance(body, dict):
            raise ParameterError(f"{where}: {table}", body, "a table of keys")
        values = {}
        for key, v in body.items():
            if key not in allowed[table]:
                raise ParameterError(
                    f"{where}: {table}.{key}", v, "keys " + ", ".join(allowed[table])
                )
            unit, dim = _KEY_UNITS[key.split("_")[0]]
            if isinstance(v, bool) or not isinstance(v, (int, float, str)):
                raise ParameterError(f"{where}: {table}.{key}", v, f"a number [{unit}]")
            values[key] = parse_quantity(v, dim, f"{where}: {table}.{key}")
        try:
            if table == "housing":
                base = Housing()
                out["housing"] = Housing(
                    mass=values.get("mass", base.mass),
                    stiffness=(
                        values.get("stiffness_x", base.stiffness[0]),
                        values.get("stiffness_y", base.stiffness[1]),
                    ),
                    damping=(
                        values.get("damping_x", base.damping[0]),
                        values.get("damping_y", base.damping[1]),
                    ),
                )
            else:
                missing = [k for k in ("stiffness_x", "stiffness_y") if k not in values]
                if missing:
                    raise ParameterError(
                        f"{where}: {table}.{missing[0]}", None, "a stiffness [N/m] (required)"
                    )
                out[table] = Support(**values)
        except ParameterError as exc:
            name = exc.name if exc.name.startswith(where) else f"{where}: {table}.{exc.name}"
            name = name.replace(f"{table}.housing.", f"{table}.")
            raise ParameterError(name, exc.value, exc.allowed) from None
    if not out:
        raise ParameterError(where, "no supports", "a [pinion_support] or [gear_support] table")
    return out
