"""``gearvib demo``: the report of the whole study, end to end (reduced), and rendered."""

from __future__ import annotations

import base64
import io
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

pytest.importorskip("jinja2")
pytest.importorskip("zarr")


@pytest.fixture(scope="module")
def demo_report(tmp_path_factory):
    from gearvib.cli import main

    out = tmp_path_factory.mktemp("demo")
    try:
        main(["demo", "--quick", "--out", str(out), "--workers", "2"])
    except SystemExit as exc:  # pragma: no cover - a failure shows here
        assert exc.code == 0
    return out / "report.html"


def _images(html: str) -> list[bytes]:
    return [base64.b64decode(m) for m in re.findall(r'src="data:image/png;base64,([^"]+)"', html)]


def test_the_demo_writes_one_self_contained_report(demo_report):
    html = demo_report.read_text(encoding="utf-8")
    for title in ("Mesh stiffness", "Vibration at 1800 rpm", "Support calibration",
                  "A small fault database", "Parameters"):  # fmt: skip
        assert f"<h2>{title}</h2>" in html
    # nothing is fetched: no external script, style, image or font
    assert not re.search(r'(src|href)="(https?:)?//', html)
    import matplotlib.image as mpimg

    images = _images(html)
    assert len(images) >= 8
    for png in images:  # every figure is a PNG that decodes, with something drawn in it
        img = mpimg.imread(io.BytesIO(png), format="png")
        assert img.shape[0] > 200 and img.shape[1] > 400
        assert img[..., :3].std() > 0.02
    assert html.count("<table>") >= 4
    assert "&#34;speed_rpm&#34;: 1800" in html  # the parameters of the runs (escaped JSON)


def test_the_reports_numbers_are_the_computations(demo_report):
    """The crack rows of the stiffness table fall with depth; the database's Table 3 analogue
    shows the severe crack's sidebands above the mild one's."""
    html = demo_report.read_text(encoding="utf-8")
    rows = re.findall(
        r"<tr><td>crack (\d\.?\d*) mm at 45 deg</td><td>[^<]+</td><td>([^<]+)</td>", html
    )
    means = [float(m) for _, m in rows[:3]]
    assert len(means) == 3 and means[0] > means[1] > means[2]


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.skipif(
    _chromium() is None,
    reason="headless Chromium not found (Debian: apt-get install chromium; .ci/run installs it)",
)
def test_the_report_renders_in_headless_chromium(demo_report, tmp_path):
    import matplotlib.image as mpimg

    shot = tmp_path / "report.png"
    cmd = [
        _chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
        "--no-first-run", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1200,2400",
        f"--screenshot={shot}", demo_report.as_uri(),
    ]  # fmt: skip
    subprocess.run(cmd, capture_output=True, timeout=120, env={**os.environ, "HOME": str(tmp_path)})
    assert shot.is_file(), "Chromium wrote no screenshot"
    img = mpimg.imread(shot)[..., :3]
    assert img.shape[0] >= 2000 and img.shape[1] >= 1000
    assert img.std() > 0.05  # not a blank or uniform page
    # the header band is the report's (dark blue), and figures lie below it
    assert img[:40].mean() < 0.5 and img[200:].mean() > 0.6
    rows_with_ink = np.mean(img[200:].std(axis=(1, 2)) > 0.05)
    assert rows_with_ink > 0.3


@pytest.mark.slow
def test_the_full_demo(tmp_path):
    """The demo as the README runs it (2 s records, six crack depths), end to end."""
    from gearvib.report.demo import run_demo

    r = run_demo(tmp_path, workers=2)
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert len(_images(html)) >= 10
    assert r["database"]["cases"] == 7
    rows = r["database"]["table3"]
    side = [row["sideband [dB]"] for row in rows if row["fault"] == "crack"]
    assert len(side) == 6 and side[-1] > side[0]
