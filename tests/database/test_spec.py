"""Sweep specs: the cases they list, their labels and seeds, and the errors of a wrong spec."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearvib.database import load_spec, parse_spec
from gearvib.errors import ParameterError


def test_grid_crosses_every_list(small_spec):
    spec = parse_spec(
        {
            "operating": {
                "speed": ["1500rpm", "1800rpm"],
                "torque": [10, 20],
                "grade": ["ideal", 6],
            },
            "sampling": {"repeats": 2},
            "faults": [{"type": "healthy"}, {"type": "crack", "values": ["0.5mm", "1mm", "3mm"]}],
        }
    )
    cases = spec.cases()
    assert len(cases) == (1 + 3) * 2 * 2 * 2 * 2
    assert [c.index for c in cases] == list(range(len(cases)))
    labels = [c.labels for c in cases]
    depths = sorted({lab["severity"] for lab in labels if lab["fault_type"] == "crack"})
    assert depths == pytest.approx([0.5e-3, 1e-3, 3e-3])
    assert {lab["speed_rpm"] for lab in labels} == {1500.0, 1800.0}
    assert {lab["grade"] for lab in labels} == {-1, 6}
    # every case has its own seed, from the spec's seed and its index only
    seeds = [c.seed for c in cases]
    assert len(set(seeds)) == len(seeds)
    other = parse_spec({**spec.data.model_dump(), "seed": spec.data.seed + 1})
    assert [c.seed for c in other.cases()] != seeds


def test_latin_hypercube_fills_each_stratum_once():
    n = 16
    spec = parse_spec(
        {
            "seed": 3,
            "sampling": {"method": "lhs", "samples": n},
            "operating": {"speed": "1200rpm..1800rpm", "torque": ["20N*m"]},
            "faults": [{"type": "crack", "range": ["0.5mm", "3mm"]}],
        }
    )
    labels = [c.labels for c in spec.cases()]
    assert len(labels) == n
    depth = np.array([lab["severity"] for lab in labels])
    rpm = np.array([lab["speed_rpm"] for lab in labels])
    assert depth.min() >= 0.5e-3 and depth.max() <= 3e-3
    assert rpm.min() >= 1200 and rpm.max() <= 1800
    # one point in each of the n strata of each dimension
    for x, lo, hi in ((depth, 0.5e-3, 3e-3), (rpm, 1200.0, 1800.0)):
        strata = np.floor((x - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n))


def test_the_reference_preset_is_the_studys_table3():
    spec = load_spec("reference-table3")
    rows = [(c.labels["fault_type"], c.labels["severity"]) for c in spec.cases()]
    assert rows[0] == ("healthy", 0.0)
    assert [s for k, s in rows if k == "crack"] == pytest.approx([0.5e-3, 1.5e-3, 3e-3])
    assert [s for k, s in rows if k == "pitting"] == pytest.approx([0.05, 0.15, 0.30])
    # a spec may start from the preset and override a table
    more = parse_spec({"preset": "reference-table3", "operating": {"torque": [10, 20]}})
    assert len(more) == 2 * len(spec)


def test_labels_carry_every_parameter(small_spec):
    lab = small_spec.cases()[2].labels
    assert lab["fault_type"] == "crack" and lab["severity_field"] == "depth"
    assert lab["severity"] == pytest.approx(2e-3) and lab["severity_display"] == "2 mm"
    assert lab["fault_gear"] == "pinion" and lab["fault_tooth"] == 0
    assert lab["speed_rpm"] == 1800.0 and lab["torque"] == 20.0
    assert lab["snr_db"] == 30.0 and lab["grade"] == -1
    assert '"angle": 0.785398' in lab["fault"]
    assert small_spec.channels == ["acc_pinion_y", "acc_gear_x"]
    assert small_spec.samples == 5120


@pytest.mark.parametrize(
    "data, name",
    [
        ({"operating": {"speeds": ["1800rpm"]}}, "key operating.speeds"),
        ({"colour": "red"}, "key colour"),
        ({"faults": [{"type": "scuffing"}]}, "faults[0].type"),
        ({"faults": [{"type": "crack", "values": ["1mm", "10mm"]}]}, "faults[0].values[1]"),
        ({"faults": [{"type": "pitting", "values": ["150%"]}]}, "faults[0].values[0]"),
        ({"faults": [{"type": "crack", "values": ["1mm"], "colour": 2}]}, "crack.colour"),
        ({"faults": [{"type": "crack"}]}, "faults[0].values"),
        ({"faults": [{"type": "crack", "range": ["1mm", "2mm"]}]}, "faults[0].range"),
        ({"operating": {"speed": "1000rpm..1800rpm"}}, "operating.speed"),
        ({"operating": {"grade": [14]}}, "operating.grade[0]"),
        ({"operating": {"noise_snr": ["loud"]}}, "operating.noise_snr[0]"),
        ({"measurement": {"sensors": ["roof-z"]}}, "measurement.sensors[0]"),
        ({"sampling": {"method": "sobol"}}, "sampling.method"),
        ({"preset": "table9"}, "preset"),
        ({"record": {"duration": "0s"}}, "record.duration"),
        ({"record": {"duration": "0.05s"}}, "record.duration"),  # under two revolutions
        ({"record": {"oversample": 0}}, "record.oversample"),
        ({"measurement": {"tacho": "bogus"}}, "measurement.tacho"),
        ({"measurement": {"sensors": ["pinion-y", "pinion-y"]}}, "measurement.sensors[1]"),
        ({"measurement": {"sensors": ["housing-y"]}}, "measurement.sensors[0]"),
        ({"simulation": {"frictoin": 0.1}}, "simulation.frictoin"),
        ({"analysis": {"sidebands": 0}}, "analysis.sidebands"),
        ({"operating": {"noise_snr": ["nan"]}}, "operating.noise_snr[0]"),
        ({"operating": {"grade": []}}, "operating.grade"),
        ({"faults": []}, "faults"),
        ({"faults": [{"type": "missing", "tooth": 999}]}, "faults[0] (missing)"),
        ({"seed": -1}, "seed"),
        (
            {"sampling": {"method": "lhs"}, "operating": {"speed": "-1800rpm..1000rpm"}},
            "operating.speed",
        ),
    ],
)
def test_a_wrong_spec_names_what_is_wrong(data, name):
    with pytest.raises(ParameterError) as err:
        parse_spec(data, source="spec.toml")
    msg = str(err.value)
    assert name in msg and msg.startswith("spec.toml: "), msg
    assert "\n" not in msg


def test_a_spec_file_is_read_and_its_faults_checked(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('name = "x"\n[[faults]]\ntype = "crack"\nvalues = ["1mm"]\nangle = "30deg"\n')
    spec = load_spec(f)
    assert spec.name == "x" and len(spec) == 1
    assert math.isclose(float(spec.cases()[0].labels["severity"]), 1e-3)
    f.write_text("name = \n")
    with pytest.raises(ParameterError, match="valid TOML"):
        load_spec(f)
    with pytest.raises(ParameterError, match="existing TOML file or a preset"):
        load_spec(tmp_path / "missing.toml")


def test_the_example_spec_is_valid():
    from pathlib import Path

    spec = load_spec(Path(__file__).parents[2] / "examples" / "sweep.toml")
    assert len(spec) == 2 * 2 * 7
    assert spec.channels == ["acc_pinion_y", "acc_gear_x"]
    # the cases of one gearbox are consecutive
    assert [c.labels["repeat"] for c in spec.cases()] == [0] * 14 + [1] * 14


def test_a_severity_of_another_field_keeps_its_unit():
    spec = parse_spec(
        {
            "faults": [
                {"type": "crack", "severity": "angle", "values": ["30deg", "60deg"], "depth": "1mm"}
            ]
        }  # fmt: skip
    )
    labels = [c.labels for c in spec.cases()]
    assert [lab["severity_display"] for lab in labels] == ["30 deg", "60 deg"]
    assert labels[0]["severity"] == pytest.approx(math.radians(30))
    assert '"angle": 0.5235987755982' in labels[0]["fault"]
    assert '"depth": 0.001' in labels[0]["fault"]


def test_latin_hypercube_operating_points_are_shared_by_every_fault():
    spec = parse_spec(
        {
            "sampling": {"method": "lhs", "samples": 5},
            "operating": {"speed": "1200rpm..1800rpm"},
            "faults": [{"type": "healthy"}, {"type": "crack", "range": ["0.5mm", "3mm"]}],
        }
    )
    labels = [c.labels for c in spec.cases()]
    healthy = [lab["speed_rpm"] for lab in labels if lab["fault_type"] == "healthy"]
    crack = [lab["speed_rpm"] for lab in labels if lab["fault_type"] == "crack"]
    assert len(healthy) == 5 and healthy == crack  # a healthy baseline at every point
    depth = [lab["severity"] for lab in labels if lab["fault_type"] == "crack"]
    assert len(set(depth)) == 5


def test_the_pits_of_a_gearbox_are_the_same_at_every_operating_point():
    spec = parse_spec(
        {
            "operating": {"speed": ["1500rpm", "1800rpm"]},
            "sampling": {"repeats": 2},
            "faults": [{"type": "pitting", "values": ["10%"]}],
        }
    )
    seeds = [(c.labels["repeat"], c.fault["seed"]) for c in spec.cases()]
    assert seeds[0][1] == seeds[1][1] and seeds[2][1] == seeds[3][1]
    assert seeds[0][1] != seeds[2][1]  # another gearbox, other pits
