"""The example scripts that draw the README's figures run and write them."""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).parents[1] / "examples"


@pytest.mark.parametrize(
    ("script", "written"),
    [("model_figure.py", "model_convention.png"), ("reference_response.py", "crack_response.png")],
)
def test_example_writes_its_figure(tmp_path, monkeypatch, script, written):
    monkeypatch.setattr(sys, "argv", [script, str(tmp_path)])
    runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    assert (tmp_path / written).stat().st_size > 20_000
