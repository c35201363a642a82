"""``gearvib compare``: the model against a record it made itself (they must agree), against
the shared SpectraQuest recordings (where they do not, in numbers), and its errors."""

from __future__ import annotations

from pathlib import Path

import pytest

import gearvib as gv

pytest.importorskip("jinja2")


@pytest.fixture(scope="module")
def own_record(tmp_path_factory):
    """The reference pair's pinion-bearing acceleration with the errors compare gives its model
    (grade 6, seeds 0 and 1), written as a measured CSV file at 51.2 kHz."""
    import warnings

    from gearvib import gear_errors as ge
    from gearvib.dynamics import StaticTransmissionError
    from gearvib.measurement import Sensor, measure

    pair = gv.examples.reference_pair()
    errs = [ge.GearErrors.from_grade(g, 6, seed=k) for k, g in enumerate((pair.pinion, pair.gear))]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resp = gv.simulate(
            pair,
            duration=2.0,
            transmission_error=StaticTransmissionError.from_gear_errors(pair, *errs),
        )
    sig = measure(resp, [Sensor("pinion", "y")])
    path = tmp_path_factory.mktemp("cmp") / "own.csv"
    gv.io.write_csv(path, sig)
    return path


def test_the_model_agrees_with_its_own_record(own_record, tmp_path):
    from gearvib.report.compare import compare

    r = compare(own_record, out=tmp_path / "c.html")
    assert not r["orders_only"]
    assert r["measured"]["shaft_hz"] == pytest.approx(30.0, rel=1e-3)
    assert r["measured"]["mesh_order"] == pytest.approx(23.0, abs=0.05)
    rows = {row["quantity"]: row for row in r["rows"]}
    for k in range(2, 6):  # the harmonics' balance is the model's own
        assert abs(rows[f"mesh harmonic {k} re 1 [dB]"]["difference"]) < 1.0
    for name in ("crest_factor", "kurtosis", "FM0"):
        assert abs(rows[name]["difference"]) < 1.0, rows[name]
    assert r["agree"] >= len(r["rows"]) - 4  # the smallest sidebands sit near the floor
    html = Path(r["report"]).read_text(encoding="utf-8")
    assert html.count("data:image/png;base64,") == 2 and "Where they agree" in html


def test_a_disagreement_is_reported_in_numbers(own_record):
    """Against ideal gears the record's shaft-order sidebands are missing from the model: the
    comparison says so, with the difference."""
    from gearvib.report.compare import compare

    r = compare(own_record, grade=None)
    side = [row for row in r["rows"] if row["quantity"].startswith("sideband 1 x mesh")]
    assert side and all(not row["agree"] and row["difference"] < -20 for row in side)


def _spectraquest() -> Path | None:
    from gearvib.report.demo import shared_data

    return shared_data("gfd_spectraquest_broken_tooth")


@pytest.mark.skipif(_spectraquest() is None, reason="the shared SpectraQuest recordings are absent")
def test_the_spectraquest_broken_tooth_record_beside_its_model(cli, tmp_path):
    config = Path(__file__).parents[2] / "examples" / "spectraquest_32_80.toml"
    data = _spectraquest() / "b30hz50.csv.gz"
    code, out, err = cli("compare", data, "-c", config, "--channel", "a3",
                         "-f", "broken:radius=33mm", "-o", tmp_path / "c.html", "--json")  # fmt: skip
    assert code == 0, err
    import json

    r = json.loads(out)
    assert r["orders_only"] is True  # the file has no rate: compared in shaft orders
    assert r["measured"]["mesh_order"] == pytest.approx(32.0, abs=0.05)
    assert r["measured"]["revolutions"] > 150
    assert len(r["rows"]) == 17 and r["agree"] + r["disagree"] + r["not_comparable"] == 17
    assert (tmp_path / "c.html").is_file()


def test_wrong_input_is_named(cli, own_record, tmp_path):
    code, _, err = cli("compare", own_record, "--grade", "14", "-o", tmp_path / "x.html")
    assert code == 2 and "--grade" in err and err.count("\n") == 1
    code, _, err = cli("compare", own_record, "--channel", "zz", "-o", tmp_path / "x.html")
    assert code == 2 and "--channel" in err
