"""The simulated :class:`~gearvib.dynamics.Response`: channels, spectra, summaries, export."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gearvib.dynamics import (
    simulate,
)
from gearvib.errors import ParameterError


def test_response_object(pair, healthy, tmp_path):
    r = simulate(pair, mesh=healthy, duration=0.04, fs=20000)
    assert r.time.size == 800 and r.time[1] == pytest.approx(5e-5)
    assert r.displacement.shape == (800, 6)
    ds = r.to_xarray()
    assert set(ds.data_vars) >= {
        "displacement",
        "velocity",
        "acceleration",
        "mesh_force",
        "dte",
        "contact_loss",
    }
    ds.to_netcdf(tmp_path / "r.nc")
    s = r.summary("acc_y_p")
    assert s["unit"] == "m/s^2" and s["rms"] > 0
    f, a = r.spectrum("mesh_force")
    order = f[np.argmax(a)] / 690.0  # the strongest line is a mesh harmonic
    assert abs(order - round(order)) * 690 <= 25 and round(order) >= 1
    sig = r.to_signal(["dte", "sensor"])
    assert sig.channels == ("dte", "acc_y_p")
    with pytest.raises(ParameterError, match="channel"):
        r.channel("nope")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fig = r.plot("dte")
    assert len(fig.axes) == 2


def test_signal_is_a_deprecated_name_of_channel(pair, healthy):
    r = simulate(pair, mesh=healthy, duration=0.04)
    with pytest.warns(DeprecationWarning, match="channel"):
        old = r.signal("dte")
    assert np.array_equal(old, r.channel("dte"))
