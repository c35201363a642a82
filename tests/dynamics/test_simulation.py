"""``simulate`` and ``simulate_model`` (:mod:`gearvib.dynamics.simulation`): options checked
once and before any work, faults recorded, the kernels warmed up."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import gearvib as gv
from gearvib.dynamics import (
    build_model,
    simulate,
    simulate_model,
    warmup,
)
from gearvib.errors import ParameterError


def test_warmup_compiles_or_loads_from_cache():
    assert warmup() > 0


def test_bad_inputs_fail_clearly(pair, healthy):
    with pytest.raises(ParameterError, match="duration"):
        simulate(pair, mesh=healthy, duration=0.01)
    with pytest.raises(ParameterError, match="speed_rpm"):
        simulate(pair, mesh=healthy, speed_rpm=-1)
    with pytest.raises(ParameterError, match="fs"):
        simulate(pair, mesh=healthy, fs=0)
    with pytest.raises(ParameterError, match="frictoin"):
        simulate(pair, mesh=healthy, frictoin=0.1)
    with pytest.raises(ParameterError, match="start"):
        simulate(pair, mesh=healthy, duration=0.04, start=np.zeros(3))


def test_assembled_model_also_refuses_fs_below_twice_the_mesh_frequency(pair, healthy):
    model = build_model(pair, healthy, speed_rpm=1800, torque=20)
    with pytest.raises(ParameterError, match="fs = 100"):
        simulate_model(model, fs=100.0)


def test_faults_are_recorded_as_json(pair):
    faults = [gv.RootCrack(depth=1.5e-3), gv.Pitting(area_fraction=0.05, seed=3)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate(pair, faults=faults, duration=0.05)
    got = json.loads(r.metadata["faults_json"])
    assert [d["type"] for d in got] == [f.kind for f in faults]
    assert got[0]["depth"] == 1.5e-3 and got[1]["seed"] == 3 and got[1]["area_fraction"] == 0.05
    assert json.loads(r.to_xarray().attrs["faults_json"]) == got
    assert json.loads(simulate(pair, duration=0.05).metadata["faults_json"]) == []


BAD_OPTIONS = [
    ({"fs": 100.0}, "fs"),
    ({"duration": 0.001}, "duration"),
    ({"settle": -1.0}, "settle"),
    ({"oversample": 5}, "oversample"),
    ({"start": "warm"}, "start"),
    ({"settle_tolerance": 2.0}, "settle_tolerance"),
    ({"step_factor": 3.0}, "step_factor"),
    ({"antialias": "yes"}, "antialias"),
    ({"start": np.zeros(5)}, "start"),
    ({"start": np.full(12, np.nan)}, "start"),
    ({"start": np.zeros(12), "settle": 0.0}, "antialias"),
]


@pytest.mark.parametrize(("kwargs", "name"), BAD_OPTIONS)
def test_options_are_checked_before_any_work(pair, monkeypatch, kwargs, name):
    """A bad option fails before the mesh stiffness (the first costly step) is computed."""
    from gearvib.dynamics import simulation

    def too_late(*args, **kw):
        raise AssertionError("the mesh stiffness was computed before the options were checked")

    monkeypatch.setattr(simulation, "mesh_stiffness", too_late)
    with pytest.raises(ParameterError, match=name):
        simulate(pair, **kwargs)


@pytest.mark.parametrize(("kwargs", "name"), BAD_OPTIONS)
def test_simulate_and_simulate_model_check_alike(pair, healthy, kwargs, name):
    """Both entry points go through one check: the same error, word for word."""
    model = build_model(pair, healthy)
    with pytest.raises(ParameterError) as from_pair:
        simulate(pair, mesh=healthy, **kwargs)
    with pytest.raises(ParameterError) as from_model:
        simulate_model(model, **kwargs)
    assert str(from_pair.value) == str(from_model.value)
    assert name in str(from_pair.value)
