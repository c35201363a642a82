"""The model-convention figure is drawn to scale, in the model's frame, with every coordinate."""

from __future__ import annotations

import numpy as np
import pytest

from gearvib.errors import ParameterError
from gearvib.plotting import plot_model


def test_model_figure_is_to_scale_with_every_coordinate(pair, tmp_path):
    fig = plot_model(pair)
    (ax,) = fig.axes
    (path,) = [ln for ln in ax.lines if ln.get_gid() == "path-of-contact"]
    x, y = path.get_data()
    # the path of contact lies on the line x = R_bp, from s_start to s_end (mm)
    assert np.allclose(x, pair.pinion.base_radius * 1e3)
    assert np.allclose(sorted(y), [pair.s_start * 1e3, pair.s_end * 1e3])
    assert np.ptp(y) == pytest.approx(pair.length_of_action * 1e3)
    texts = " ".join(t.get_text() for t in ax.texts)
    for name in ("x_p", "y_p", "x_g", "y_g", r"\theta_p", r"\theta_g", "k_m", "c_m", "T_p", "T_g"):
        assert name in texts, name
    # the gear centre lies where the convention puts it: (R_bp + R_bg, T1T2) from the pinion's
    centres = [c.center for c in ax.patches if hasattr(c, "center")]
    expected = (
        (pair.pinion.base_radius + pair.gear.base_radius) * 1e3,
        pair.line_of_action_length * 1e3,
    )
    assert any(np.allclose(c, expected) for c in centres)
    assert np.hypot(*expected) == pytest.approx(pair.centre_distance * 1e3)
    fig.savefig(tmp_path / "model.png")
    assert (tmp_path / "model.png").stat().st_size > 10_000


def test_model_figure_refuses_a_contact_point_off_the_path(pair):
    with pytest.raises(ParameterError, match="contact"):
        plot_model(pair, contact=1.5)
