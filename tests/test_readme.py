"""The README's Python example runs as written."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import gearvib as gv

README = Path(__file__).parents[1] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has a Python example"
    monkeypatch.chdir(tmp_path)
    # the file the example reads
    t = np.arange(51200) / 51200
    gv.io.write_csv(
        "recording.csv.gz", gv.Signal(np.sin(2 * np.pi * 690 * t)[:, None], 51200.0, ("a1",))
    )
    namespace: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        exec(compile(blocks[0], str(README), "exec"), namespace)  # noqa: S102
    assert namespace["pair"].contact_ratio == pytest.approx(1.7118, abs=1e-4)
    assert namespace["resp"].dte.size == 51200
    assert namespace["sig"].fs == 51200.0
