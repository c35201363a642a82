"""The simulated vibration of a gear pair: :class:`Response`, produced by
:func:`gearvib.dynamics.simulate`."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..io import Signal

__all__ = ["Response"]


_RESPONSE_UNITS = {
    "dte": "m",
    "mesh_force": "N",
    "mesh_deflection": "m",
    "mesh_stiffness": "N/m",
    "contact_loss": "",
}
#: The mesh signals' fields (None when simulated with ``outputs="acceleration"``).
MESH_SIGNALS = tuple(_RESPONSE_UNITS)
_KIND = {"disp": ("displacement", ""), "vel": ("velocity", "/s"), "acc": ("acceleration", "/s^2")}


@dataclass(frozen=True, eq=False)
class Response:
    """The simulated vibration of a gear pair, resampled at ``fs``.

    Attributes
    ----------
    time : ndarray (n_t,)
        Time [s] from the start of the recording (pinion angle 0 at t = 0).
    dofs : tuple of str
        DOF names (``x_p, y_p, theta_p, x_g, y_g, theta_g`` [, ``x_h, y_h``]).
    displacement, velocity, acceleration : ndarray (n_t, n_dofs)
        Every DOF [m or rad, per s, per s^2]; vibratory angles from the nominal rotation.
        With ``simulate(outputs="acceleration")`` the accelerations alone: ``displacement``,
        ``velocity`` and the mesh signals below are None (:attr:`recorded` lists what is).
    mesh_force : ndarray (n_t,)
        Dynamic mesh force F_p [N].
    dte : ndarray (n_t,)
        Dynamic transmission error along the line of action, R_bp theta_p - R_bg theta_g [m].
    mesh_deflection : ndarray (n_t,)
        Mesh deflection y = y_p - y_g + R_bp theta_p - R_bg theta_g [m].
    mesh_stiffness : ndarray (n_t,)
        k_m at the samples [N/m].
    contact_loss : ndarray of bool (n_t,)
        Teeth separated (with backlash), or the linear mesh force pulling (without).
    fs : float
        Sampling rate [Hz].
    metadata : dict
        Speed, torque, faults, step, settling time, periodicity error, wall time ...
    model : DynamicModel or None
        The model that was integrated.
    angle : ndarray (n_t,) or None
        Nominal pinion angle [rad] from the start of the recording, when the speed varies
        (None at constant speed: ``2 pi f_shaft t``; :meth:`pinion_angle` gives it either way).
    """

    time: np.ndarray
    dofs: tuple[str, ...]
    displacement: np.ndarray | None
    velocity: np.ndarray | None
    acceleration: np.ndarray
    mesh_force: np.ndarray | None
    dte: np.ndarray | None
    mesh_deflection: np.ndarray | None
    mesh_stiffness: np.ndarray | None
    contact_loss: np.ndarray | None
    fs: float
    metadata: dict[str, Any] = field(default_factory=dict)
    model: Any = field(default=None, repr=False)
    angle: np.ndarray | None = field(default=None, repr=False)

    @property
    def recorded(self) -> tuple[str, ...]:
        """The fields that hold samples: all of them, or ``("acceleration",)`` for a response
        simulated with ``outputs="acceleration"``."""
        names = ("displacement", "velocity", "acceleration", *_RESPONSE_UNITS)
        return tuple(k for k in names if getattr(self, k) is not None)

    def pinion_angle(self) -> np.ndarray:
        """Nominal pinion angle [rad] at the samples, from the start of the recording."""
        if self.angle is not None:
            return self.angle
        return 2 * np.pi * float(self.metadata.get("shaft_frequency", 0.0)) * self.time

    @property
    def settling_time(self) -> float:
        """Time integrated before the recording started [s]."""
        return float(self.metadata.get("settling_time", 0.0))

    @property
    def periodicity_error(self) -> float:
        """Largest change of a DOF over the first recorded stiffness period, relative to its range
        (of a replayed record: over the period it integrated, a mesh period when all are alike)."""
        return float(self.metadata.get("periodicity_error", float("nan")))

    @property
    def sensor(self) -> str:
        """The channel a casing accelerometer measures: ``acc_y_h`` with a housing, else ``acc_y_p``."""
        return "acc_y_h" if "y_h" in self.dofs else "acc_y_p"

    @property
    def default_channel(self) -> str:
        """The channel that :meth:`summary`, :meth:`spectrum`, :meth:`dominant_frequencies`
        and :meth:`plot` take unless given one: ``dte``, or ``sensor`` when only the
        accelerations were recorded (:meth:`to_signal` then takes ``sensor`` alone)."""
        return "dte" if self.dte is not None else "sensor"

    def _default(self, channel: str | None) -> str:
        return self.default_channel if channel is None else channel

    def channel_names(self) -> list[str]:
        """Names accepted by :meth:`channel` (those recorded)."""
        rec = self.recorded
        names = [k for k in _RESPONSE_UNITS if k in rec]
        for kind, (field_, _) in _KIND.items():
            if field_ in rec:
                names += [f"{kind}_{d}" for d in self.dofs]
        return names

    def channel(self, name: str) -> np.ndarray:
        """One channel by name.

        Parameters
        ----------
        name : str
            A name of :meth:`channel_names` (``dte``, ``mesh_force``, ``acc_y_p``,
            ``vel_theta_g`` ...) or ``sensor`` (:attr:`sensor`).

        Returns
        -------
        ndarray (n_t,)
            The samples, in the channel's SI unit (:meth:`unit`).
        """
        if name == "sensor":
            name = self.sensor
        kind, _, dof = name.partition("_")
        known = name in _RESPONSE_UNITS or (kind in _KIND and dof in self.dofs)
        if known and name not in self.channel_names():
            raise ParameterError(
                "channel",
                name,
                f"a recorded channel ({', '.join(self.recorded)} here: the response was "
                "simulated with outputs='acceleration'; outputs='all' records every channel)",
            )
        if name in _RESPONSE_UNITS:
            return np.asarray(getattr(self, name))
        if known:
            return getattr(self, _KIND[kind][0])[:, self.dofs.index(dof)]
        raise ParameterError("channel", name, f"one of {', '.join(self.channel_names())}, sensor")

    def signal(self, name: str) -> np.ndarray:
        """Deprecated name of :meth:`channel` ("signal" names :mod:`gearvib.signal` and
        :class:`~gearvib.io.Signal` only).

        Parameters
        ----------
        name : str
            As in :meth:`channel`.
        """
        warnings.warn(
            "Response.signal(name) is Response.channel(name); this alias will be removed",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.channel(name)

    def unit(self, name: str) -> str:
        """The SI unit of a channel.

        Parameters
        ----------
        name : str
            A name of :meth:`channel_names` or ``sensor``.
        """
        if name == "sensor":
            name = self.sensor
        if name in _RESPONSE_UNITS:
            return _RESPONSE_UNITS[name]
        kind, _, dof = name.partition("_")
        base = "rad" if dof.startswith("theta") else "m"
        return base + _KIND[kind][1]

    def spectrum(self, channel: str | None = None, *, window: str = "hann"):
        """Single-sided peak-amplitude spectrum of a channel.

        Parameters
        ----------
        channel : str, optional
            A name of :meth:`channel_names` (``dte``, ``mesh_force``, ``acc_y_p``,
            ``vel_theta_g`` ...) or ``sensor``; by default ``dte``, or ``sensor`` when only
            the accelerations were recorded.
        window : str
            FFT window (a :func:`scipy.signal.get_window` name).

        Returns
        -------
        frequency, amplitude : ndarray
            Frequencies [Hz] and peak amplitudes in the channel's unit.
        """
        from ..signal.spectrum import amplitude_spectrum

        channel = self._default(channel)
        return amplitude_spectrum(self.channel(channel).astype(float), self.fs, window=window)

    def dominant_frequencies(self, channel: str | None = None, count: int = 5) -> list[float]:
        """The strongest spectral peaks (local maxima of :meth:`spectrum`), strongest first.

        Parameters
        ----------
        channel : str, optional
            A name of :meth:`channel_names` (``dte``, ``mesh_force``, ``acc_y_p``,
            ``vel_theta_g`` ...) or ``sensor``; by default ``dte``, or ``sensor`` when only
            the accelerations were recorded.
        count : int
            How many peaks.

        Returns
        -------
        list of float
            Their frequencies [Hz].
        """
        from scipy.signal import find_peaks

        f, a = self.spectrum(channel)
        idx, _ = find_peaks(a)
        idx = idx[np.argsort(a[idx])[::-1][:count]]
        return [float(f[i]) for i in idx]

    def summary(self, channel: str | None = None) -> dict[str, Any]:
        """RMS, peak, peak-to-peak, kurtosis and dominant frequencies of a channel (and the run).

        Parameters
        ----------
        channel : str, optional
            A name of :meth:`channel_names` (``dte``, ``mesh_force``, ``acc_y_p``,
            ``vel_theta_g`` ...) or ``sensor``; by default ``dte``, or ``sensor`` when only
            the accelerations were recorded.

        Returns
        -------
        dict
            ``channel``, ``unit``, ``mean``, ``rms``, ``peak``, ``peak_to_peak``, ``kurtosis``,
            ``dominant_frequencies`` [Hz], ``contact_loss_fraction``, ``samples``, ``fs`` [Hz]
            and the run's speed, torque, mesh frequency, settling time, periodicity error and
            wall time; ``units`` maps each of them to its unit ("" when dimensionless), and
            ``undefined`` says why a value is NaN (the kurtosis of a constant channel).
        """
        from ..signal.indicators import kurtosis

        channel = self._default(channel)
        x = self.channel(channel).astype(float)
        xc = x - x.mean()
        unit = self.unit(channel)
        units = {
            "mean": unit,
            "rms": unit,
            "peak": unit,
            "peak_to_peak": unit,
            "kurtosis": "",
            "dominant_frequencies": "Hz",
            "contact_loss_fraction": "",
            "fs": "Hz",
            "speed_rpm": "rpm",
            "torque": "N m",
            "mesh_frequency": "Hz",
            "settling_time": "s",
            "periodicity_error": "",
            "wall_time": "s",
        }
        return {
            "units": units,
            "channel": channel if channel != "sensor" else self.sensor,
            "unit": self.unit(channel),
            "mean": float(x.mean()),
            "rms": float(np.sqrt(np.mean(xc**2))),
            "peak": float(np.max(np.abs(xc))),
            "peak_to_peak": float(np.ptp(x)),
            "kurtosis": float(kurtosis(x)),
            "dominant_frequencies": self.dominant_frequencies(channel),
            "contact_loss_fraction": (
                float(np.mean(self.contact_loss)) if self.contact_loss is not None else math.nan
            ),
            "samples": int(self.time.size),
            "fs": self.fs,
            **{
                k: self.metadata[k]
                for k in (
                    "speed_rpm",
                    "torque",
                    "mesh_frequency",
                    "settling_time",
                    "periodicity_error",
                    "wall_time",
                )
                if k in self.metadata
            },
            "undefined": (
                {"kurtosis": "the channel is constant (zero variance)"}
                if not float(np.std(x)) > 0
                else {}
            ),
        }

    def to_signal(self, names: Sequence[str] | None = None) -> Signal:
        """A :class:`~gearvib.io.Signal` of some channels, for :mod:`gearvib.signal`.

        Parameters
        ----------
        names : sequence of str, optional
            Channel names (:meth:`channel_names`, or ``sensor``); by default ``dte``,
            ``mesh_force`` and ``sensor``, or ``sensor`` alone when only the accelerations were
            recorded.
        """
        if names is None:
            names = ["dte", "mesh_force", "sensor"] if self.dte is not None else ["sensor"]
        names = list(names)
        data = np.column_stack([self.channel(n).astype(float) for n in names])
        chans = tuple(self.sensor if n == "sensor" else n for n in names)
        return Signal(data, self.fs, chans, tuple(self.unit(n) for n in names), dict(self.metadata))

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` with every channel against ``time`` (and ``dof``), and the
        nominal ``pinion_angle`` [rad] when the speed varies."""
        import xarray as xr

        dof_units = [self.unit(f"disp_{d}") for d in self.dofs]
        data = {
            k: (("time", "dof"), getattr(self, k), {"long_name": k})
            for k in ("displacement", "velocity", "acceleration")
            if getattr(self, k) is not None
        }
        for name, unit in _RESPONSE_UNITS.items():
            if getattr(self, name) is None:
                continue
            arr = np.asarray(getattr(self, name))
            data[name] = (
                "time",
                arr.astype(np.int8) if arr.dtype == bool else arr,
                {"units": unit},
            )
        if self.angle is not None:  # a speed that varies
            data["pinion_angle"] = ("time", np.asarray(self.angle), {"units": "rad"})
        attrs = {
            k: int(v)
            if isinstance(v, bool)  # netCDF has no booleans
            else (v if isinstance(v, (str, int, float)) else str(v))
            for k, v in self.metadata.items()
        }
        attrs["fs"] = self.fs
        return xr.Dataset(
            data,
            coords={
                "time": ("time", self.time, {"units": "s"}),
                "dof": list(self.dofs),
                "dof_unit": ("dof", dof_units),
            },
            attrs=attrs,
        )

    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame`` indexed by time [s]: the mesh channels and every DOF's motion."""
        import pandas as pd

        cols = {n: self.channel(n) for n in self.channel_names()}
        return pd.DataFrame(cols, index=pd.Index(self.time, name="time"))

    def plot(self, channel: str | None = None, **kwargs: Any) -> Any:
        """Time response and spectrum of a channel; see :func:`gearvib.plotting.plot_response`.

        Parameters
        ----------
        channel : str, optional
            A name accepted by :meth:`channel` (``"dte"``, ``"mesh_force"``, ``"acc_y_p"`` ...);
            by default ``"dte"``, or ``"sensor"`` when only the accelerations were recorded.
        **kwargs
            Passed to :func:`~gearvib.plotting.plot_response` (``revolutions``, ``fmax``,
            ``harmonics``, ``axes``).

        Returns
        -------
        matplotlib.figure.Figure
            The new figure (two panels, not registered with pyplot), or the one holding
            ``axes``; nothing is written (``fig.savefig``).
        """
        from ..plotting.dynamics import plot_response

        return plot_response(self, channel=channel, **kwargs)
