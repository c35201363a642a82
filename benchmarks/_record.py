"""Where benchmarks write their figures: ``benchmarks/results/<name>.json`` and a section of
``benchmarks/results/README.md`` between ``<!-- name:start -->`` and ``<!-- name:end -->``."""

from __future__ import annotations

import json
import os
import platform
import re
import time
from datetime import UTC, datetime
from pathlib import Path

RESULTS = Path(__file__).parent / "results"


def machine() -> dict:
    import numpy as np

    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "processor": platform.machine(),
        "cpus": os.cpu_count(),
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
    }


def record(name: str, data: dict, markdown: str) -> None:
    RESULTS.mkdir(exist_ok=True)
    data = {**data, "machine": machine()}
    (RESULTS / f"{name}.json").write_text(json.dumps(data, indent=2))
    readme = RESULTS / "README.md"
    text = (
        readme.read_text()
        if readme.exists()
        else (
            "# Benchmark results\n\nLatest figures, rewritten by each benchmark script; the JSON files "
            "beside this one hold the full numbers.\n"
        )
    )
    block = (
        f"<!-- {name}:start -->\n{markdown.strip()}\n\n_{data['machine']['date']}, Python "
        f"{data['machine']['python']}, {data['machine']['cpus']} CPUs_\n<!-- {name}:end -->"
    )
    pattern = re.compile(
        rf"<!-- {re.escape(name)}:start -->.*?<!-- {re.escape(name)}:end -->", re.S
    )
    text = (
        pattern.sub(block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block + "\n"
    )
    readme.write_text(text)


def machine_parallelism(workers: int) -> float:
    """Speed-up of a trivial GIL-free numba loop on ``workers`` threads (1.0: no free core)."""
    from concurrent.futures import ThreadPoolExecutor

    import numba as nb

    @nb.njit(nogil=True)
    def spin(n):
        s = 0.0
        for i in range(n):
            s += (i % 7) * 1e-9
        return s

    spin(10)
    n = 100_000_000
    t0 = time.perf_counter()
    spin(n)
    one = time.perf_counter() - t0
    t0 = time.perf_counter()
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(spin, [n] * workers))
    return workers * one / (time.perf_counter() - t0)
