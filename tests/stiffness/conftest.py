"""Fixtures shared by the stiffness tests: the reference pair's healthy mesh stiffness."""

from __future__ import annotations

import warnings

import pytest

import gearvib as gv


@pytest.fixture(scope="module")
def healthy(pair):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gv.FittedRangeWarning)
        return gv.mesh_stiffness(pair)
