"""SI values shown in engineering units (rotordrop.units_display), as the report and the CLI
show them."""

from __future__ import annotations

import math

import pytest

from rotordrop.units_display import (
    canonical_key,
    display_unit,
    format_metric,
    format_number,
    format_quantity,
    metric_label,
    metric_unit,
    pretty_unit,
)


@pytest.mark.parametrize(
    "value, unit, shown",
    [
        (4.15e9, "Pa", "4150 MPa"),  # MPa at any size: ISO 76 states its limit in MPa
        (2.0884e9, "Pa", "2088 MPa"),  # was "2.0884e+09 Pa"
        (850e6, "Pa", "850 MPa"),
        (12_345.6, "N", "12.3 kN"),
        (441.3, "N", "441 N"),
        (999.7, "N", "1 kN"),  # rounds up into the next prefix, never "1000 N"
        (2.1e-4, "m", "0.21 mm"),
        (1.5e-6, "m", "1.5 µm"),
        (-2e-4, "m", "-0.2 mm"),
        (20_000 * math.pi / 30, "rad/s", "20 000 r/min"),
        (358.15, "K", "85 °C"),
        (0.05 * math.pi / 180, "rad", "0.05°"),
        (6.387e-3, "s", "6.39 ms"),
        (0.0, "Pa", "0 MPa"),  # a zero in the unit of its neighbours, not "0 Pa"
        (0.0, "m", "0 mm"),
        (0.0, "s", "0 s"),
        (0.0, "N", "0 N"),
        (0.19, "s", "0.19 s"),
        (307e3, "J", "307 kJ"),
        (1.4e-3, "", "0.0014"),
        (2e-10, "", "2e-10"),
        (183_000, "", "183 000"),
        (1234, "", "1234"),
        (45.0, "kg", "45 kg"),
        (0.14, "kg*m**2", "0.14 kg·m²"),
        (None, "N", "—"),
        (True, "", "yes"),
        (float("nan"), "N", "n/a"),
        ("forward", "", "forward"),
    ],
)
def test_format_quantity(value, unit, shown):
    assert format_quantity(value, unit) == shown


def test_a_column_keeps_one_unit():
    """display_unit chooses by the column's largest value; every cell then uses it."""
    name, factor, offset = display_unit("N", 12_500.0)
    assert name == "kN"
    assert [format_number(v, "N", factor, offset) for v in (12_500.0, 441.3, 0.0)] == [
        "12.5",
        "0.441",
        "0",
    ]


def test_a_value_far_below_its_columns_unit_gets_an_exponent():
    """A wear depth of 3.1e-13 m in a µm column reads "3.1e-7", not "0.000000312"."""
    name, factor, offset = display_unit("m", 3.0e-9)
    assert name == "µm"
    cells = [format_number(v, "m", factor, offset) for v in (3.0e-9, 3.12e-13, 8.0e-10, -5e-14)]
    assert cells == ["0.003", "3.1e-7", "8e-4", "-5e-8"]


def test_metric_keys_in_words_and_units():
    assert format_metric("peak_axial_force_N", 2795.3) == "2.8 kN"
    assert format_metric("max_hertz_pressure_lower_Pa", 5.3e9) == "5300 MPa"
    assert format_metric("rotor_speed_end_rad_s", 2094.395) == "20 000 r/min"
    assert format_metric("paper.orbit_max_radius_m", 2.2e-4) == "0.22 mm"
    assert metric_label("mean_axial_force_after_0p1s_N") == "mean axial force after 0.1 s"
    assert metric_label("axial_depth_amplitude_0p2_0p5s_m") == "axial depth amplitude 0.2–0.5 s"
    assert metric_label("peak_radial_force_upper_N") == "peak radial force, upper"
    assert metric_label("whirl_lower") == "whirl, lower"
    # a flattened study key with its sub-key after a dot reads as the summary key would
    assert canonical_key("peak_radial_force_N.upper") == "peak_radial_force_upper_N"
    assert metric_unit("peak_radial_force_N.upper") == "N"
    assert metric_unit("energy_residual_relative") == ""


def test_pretty_unit():
    assert pretty_unit("N/m**1.5") == "N/m^1.5"
    assert pretty_unit("N*s/m") == "N·s/m"
    assert pretty_unit("rpm") == "r/min"
