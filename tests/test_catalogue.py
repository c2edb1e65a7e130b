"""Bearing catalogue: names, sources, estimates flagged, derived properties (docs/data.md §1)."""

import dataclasses
import math

import pytest

from rotordrop.bearings.catalogue import BearingData, get_bearing, list_bearings
from rotordrop.errors import InputError

NAMES = ["71913C", "71913C-FC", "71913C-hybrid", "71913C-FC-hybrid", "61809"]


def test_names_and_unknown_bearing():
    assert set(NAMES) <= set(list_bearings())
    with pytest.raises(InputError) as err:
        get_bearing("6205")
    assert err.value.field == "bearing" and err.value.value == "6205"
    assert "known bearings" in str(err.value) and "71913C" in str(err.value)
    assert "did you mean" not in str(err.value)  # nothing is close to it


@pytest.mark.parametrize("typed, meant", [("71913c", "71913C"), ("71913C-fc", "71913C-FC"),
                                          ("61908", "61809"), ("71913C-hybird", "71913C-hybrid")])
def test_a_misspelt_bearing_name_suggests_the_closest(typed, meant):
    with pytest.raises(InputError, match=f"known bearings: .*; did you mean '{meant}'\\?$"):
        get_bearing(typed)


@pytest.mark.parametrize("name", NAMES)
def test_every_value_has_a_source(name):
    b = get_bearing(name)
    for f in dataclasses.fields(BearingData):
        if f.name not in ("name", "sources", "estimates"):
            assert b.sources[f.name], f.name
    for key, note in b.estimates.items():
        assert note and key in b.sources
    # the fitted geometry is never presented as catalogue data
    for key in ("D_w", "Z", "d1"):
        assert b.is_estimate(key)


def test_geometry_and_types():
    b = get_bearing("71913C")
    assert (b.d, b.D, b.B) == pytest.approx((0.065, 0.090, 0.013))
    assert b.Z == 26 and b.alpha0 == pytest.approx(math.radians(15))
    assert b.type == "angular_contact" and b.angular
    assert b.gamma == pytest.approx(0.0890, abs=5e-4)
    assert b.A == pytest.approx(0.05 * 7.144e-3)
    assert b.d1 == pytest.approx(0.072) and b.is_estimate("preload")
    assert b.mu == 0.002 and b.C_r == 20.8e3 and b.C_0r == 21.2e3
    g = get_bearing("61809")
    assert g.type == "deep_groove" and not g.angular and g.Z == 22
    assert g.gamma == pytest.approx(0.0771, abs=5e-4)
    assert g.P_d == pytest.approx(13e-6) and g.is_estimate("P_d") and g.mu == 0.0015


def test_variants():
    fc = get_bearing("71913C-FC")
    assert fc.Z == 33 < math.pi / math.asin(fc.D_w / fc.d_m)
    assert fc.C_0r == pytest.approx(21.2e3 * 33 / 26, rel=0.01)
    assert fc.d == get_bearing("71913C").d  # inherited
    hy, fch = get_bearing("71913C-hybrid"), get_bearing("71913C-FC-hybrid")
    assert hy.ball_material == fch.ball_material == "si3n4"
    assert hy.Z == 26 and fch.Z == 33
    assert hy.K_n == pytest.approx(9.78e9, rel=0.01)
    assert hy.ball_mass < get_bearing("71913C").ball_mass


def test_hertz_constants():
    assert get_bearing("71913C").K_n == pytest.approx(8.25e9, rel=0.01)
    assert get_bearing("61809").K_n == pytest.approx(6.15e9, rel=0.01)
    assert get_bearing("71913C").C_p > 1e8


def test_ring_mass_and_inertia():
    b = get_bearing("71913C")
    assert b.ring_mass == pytest.approx(0.077, rel=0.01)
    assert b.ring_inertia == pytest.approx(9.0e-5, rel=0.01)
    g = b.gamma
    assert b.ball_train_inertia_factor == pytest.approx((1 - g) ** 2 / 4 + (1 - g * g) ** 2 / 10)
    assert b.ball_train_inertia == pytest.approx(
        b.ball_train_inertia_factor * 26 * 7850 * math.pi / 6 * 7.144e-3**3 * (0.0775 / 2) ** 2
    )


def test_frozen():
    b = get_bearing("71913C")
    with pytest.raises(dataclasses.FrozenInstanceError):
        b.Z = 3


# --- a scenario's own bearings ([catalogue], docs/bearings.md §3.1) ------------------------

OWN = """
base = "Pang2023"
[upper]
bearing = "7013C-mine"
[catalogue."7013C-mine"]
base = "71913C"
description = { value = "our 7013C", source = "drawing 4711" }
D = { value = 100.0, unit = "mm", source = "drawing 4711" }
d_m = { value = 82.5, unit = "mm", source = "drawing 4711" }
D_w = { value = 11.112, unit = "mm", source = "drawing 4711" }
Z = { value = 20, source = "drawing 4711" }
"""


def _own(tmp_path, text=OWN, extra=""):
    path = tmp_path / "own.toml"
    path.write_text(text + extra, encoding="utf-8")
    return path


def test_a_scenario_brings_its_own_bearing_from_a_built_in_one(tmp_path):
    from rotordrop.scenario import load_scenario
    from rotordrop.solve.model import build_model

    sc = load_scenario(_own(tmp_path))
    data, builtin = sc.upper.data, get_bearing("71913C")
    assert (data.name, data.Z, data.D, data.D_w) == (
        "7013C-mine",
        20,
        pytest.approx(0.1),
        pytest.approx(11.112e-3),
    )
    assert (
        data.sources["Z"] == "drawing 4711" and data.sources["C_r"] == builtin.sources["C_r"]
    )  # inherited
    assert (data.d, data.alpha0, data.preload) == (builtin.d, builtin.alpha0, builtin.preload)
    assert data.K_n != builtin.K_n  # its own Hertz constants, from its own balls and pitch
    assert build_model(sc).bearings[0].balls == 2 * 20  # the face-to-face pair of it
    assert sc.lower.data == get_bearing("61809")


@pytest.mark.parametrize(
    ("extra", "field", "message"),
    [
        (
            '\n[catalogue.bad]\nbase = "71913C"\nZ = { value = 20 }\n',
            "catalogue.bad.Z",
            "needs its source",
        ),
        (
            '\n[catalogue.bad]\nbase = "71913C"\nZ = { value = 2.5, source = "x" }\n',
            "catalogue.bad.Z",
            "a whole number",
        ),
        (
            '\n[catalogue.bad]\nbase = "71913C"\nD_w = { value = 20, unit = "mm", source = "x" }\n',
            "catalogue.bad.D_w",
            "a ball diameter > 0 that fits between the rings",
        ),
        (
            '\n[catalogue.bad]\nbase = "71913C"\nD = { value = 70, unit = "mm", source = "x" }\n',
            "catalogue.bad.d_m",
            "a pitch diameter between d and D",
        ),  # an inherited value that no longer fits
        (
            '\n[catalogue.bad]\nbase = "71913C"\nD = { value = 9, unit = "in", source = "x" }\n',
            "catalogue.bad.D",
            "unit one of",
        ),
        (
            '\n[catalogue.bad]\nbase = "71913C"\nwidth = { value = 9, source = "x" }\n',
            "catalogue.bad.width",
            "not a catalogue field",
        ),
        ('\n[catalogue.bad]\nbase = "7999X"\n', "catalogue.bad.base", "no entry '7999X'"),
        (
            '\n[catalogue.bad]\nZ = { value = 20, source = "x" }\n',
            "catalogue.bad.description",
            "missing",
        ),
        (
            '\n[catalogue."61809"]\nbase = "71913C"\n',
            "catalogue.61809",
            "the name of a built-in bearing",
        ),
    ],
)
def test_a_wrong_entry_names_its_field_and_what_it_takes(tmp_path, extra, field, message):
    from rotordrop.scenario import load_scenario

    with pytest.raises(InputError) as err:
        load_scenario(_own(tmp_path, extra=extra))
    assert err.value.field == field and message in err.value.allowed and "\n" not in str(err.value)


def test_a_bearing_neither_catalogue_has_is_refused_naming_both(tmp_path):
    from rotordrop.scenario import load_scenario

    with pytest.raises(InputError) as err:
        load_scenario(_own(tmp_path), {"lower.bearing": "6209"})
    assert err.value.field == "lower.bearing" and "61809, 7013C-mine" in err.value.allowed
    with pytest.raises(InputError, match=r"\[catalogue\] \(docs/bearings.md §3.1\)"):
        load_scenario("Pang2023", {"upper.bearing": "6209"})


def test_the_calculator_and_the_listing_take_the_scenario_s_bearings(tmp_path):
    from typer.testing import CliRunner

    from rotordrop.cli import app

    own = str(_own(tmp_path))
    res = CliRunner().invoke(app, ["bearing", "7013C-mine", "--axial", "441 N", "--scenario", own])
    assert res.exit_code == 0 and "7013C-mine (single)" in res.output
    res = CliRunner().invoke(app, ["bearings", "--scenario", own])
    assert res.exit_code == 0 and "7013C-mine: our 7013C" in res.output and "71913C" in res.output
    assert CliRunner().invoke(app, ["bearing", "7013C-mine"]).exit_code == 2  # not built in


def test_the_example_scenario_with_its_own_bearing_loads():
    from pathlib import Path

    from rotordrop.scenario import load_scenario

    sc = load_scenario(Path(__file__).parents[1] / "examples" / "own_bearing.toml")
    assert sc.upper.data.name == "7013C-example" and sc.upper.data.Z == 20
    assert "Z" in sc.upper.data.estimates and "d" not in sc.upper.data.estimates  # d from 71913C


def test_a_scenario_with_its_bearings_pickles_and_copies(tmp_path):
    """A loaded scenario holds its bearings' records and goes to worker processes (dask,
    processes) and through deep copies; a record's mappingproxies cannot be pickled as they are."""
    import copy
    import pickle

    from rotordrop.scenario import load_scenario

    sc = load_scenario(_own(tmp_path))
    for twin in (pickle.loads(pickle.dumps(sc)), copy.deepcopy(sc)):
        assert twin.upper.data == sc.upper.data and twin.upper.data.sources == sc.upper.data.sources
        assert (
            twin.upper.data.estimates == sc.upper.data.estimates
            and twin.lower.data == sc.lower.data
        )
        assert twin.upper.data.K_n == sc.upper.data.K_n  # its cached Hertz constants recomputed
