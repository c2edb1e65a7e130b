"""Regression ranges for both presets (full 0.5 s drops: slow) and preset hygiene."""

import math

import numpy as np
import pytest

from rotordrop.scenario import list_presets, load_scenario
from rotordrop.simulate import simulate

G = 9.80665


def test_presets_listed_with_citation_and_assumptions():
    names = list_presets()
    assert {"Pang2023", "Pang2023-centric"} <= set(names)
    for name in ("Pang2023", "Pang2023-centric"):
        sc = load_scenario(name)
        assert "Lubricants 2023" in sc.citation
        assert "rotor.polar_inertia" in sc.assumptions
    assert load_scenario("Pang2023").eccentric.angle == pytest.approx(math.radians(0.05))
    assert load_scenario("Pang2023-centric").eccentric.angle == 0.0


def test_presets_are_listed_by_name_the_default_first():
    """By preset name, not by file name (where "Pang2023.toml" sorted after every
    "Pang2023-….toml" and "-spindown-long" before "-spindown")."""
    names = list(list_presets())
    assert names == sorted(names) and names[0] == "Pang2023"


def test_an_assumption_about_a_value_that_is_changed_is_retracted(tmp_path):
    """A derived file or an override that sets a value drops the base's note justifying it (the
    note describes the base's value): the coast-down sets its solver and housings, whose
    Pang2023 notes say "rosw at atol 1e-10" and "fixed outer rings"."""
    coast = load_scenario("Pang2023-coastdown").assumptions
    assert "solver" not in coast and "housing" not in coast and "upper.housing" in coast
    assert "rotor.polar_inertia" in coast and "friction" in coast
    notes = load_scenario("Pang2023", {"rotor.polar_inertia": 0.2,
                                       "lower.friction.radial.mu_dynamic": 0.2}).assumptions
    assert "rotor.polar_inertia" not in notes and "friction" not in notes
    assert "rotor.transverse_inertia" in notes and "amb" in notes
    mine = tmp_path / "mine.toml"
    mine.write_text('base = "Pang2023"\n[amb]\nstiffness = 2e6\n[assumptions]\namb = "ours"\n')
    assert load_scenario(str(mine)).assumptions["amb"] == "ours"
    mine.write_text('base = "Pang2023"\n[amb]\nstiffness = 2e6\n')
    assert "amb" not in load_scenario(str(mine)).assumptions


def test_a_scenario_that_changes_its_base_says_so_in_its_description(tmp_path):
    """The base's description describes the base's values ("the seed's 45 kg vertical rotor at
    20 000 r/min"): a file or an override that changes them without a description of its own
    names what it changes, and keeps the base's words after it."""
    centric = load_scenario("Pang2023-centric").description
    mine = tmp_path / "mine.toml"
    mine.write_text('name = "mine"\nbase = "Pang2023-centric"\n[rotor]\nmass = "40 kg"\n'
                    '[drop]\nspeed = "15000 rpm"\n')
    assert load_scenario(str(mine)).description == (
        f"Pang2023-centric with rotor.mass, drop.speed changed; Pang2023-centric: {centric}")
    assert load_scenario("Pang2023-centric", {"rotor.mass": 40}).description == (
        f"Pang2023-centric with rotor.mass changed; Pang2023-centric: {centric}")
    mine.write_text('name = "mine"\nbase = "Pang2023-centric"\n')  # a new name changes nothing
    assert load_scenario(str(mine)).description == centric
    mine.write_text('base = "Pang2023-centric"\ndescription = "ours"\n[rotor]\nmass = 40\n')
    assert load_scenario(str(mine), {"drop.speed": 1000}).description == (
        f"{mine} with drop.speed changed; {mine}: ours")
    assert load_scenario(str(mine), {"description": "mine"}).description == "mine"


REFERENCE = {"solver.method": "dopri5", "solver.atol": 1e-9}
# The shipped solver against the reference on both presets: tests/test_validation_set.py (the
# presets are the first two scenarios of the validation set, with the chaotic metrics found and
# kept out of the comparison, docs/solver.md §5).


def _impulse_balance(r, t0=0.1):
    """Time means over t ≥ t0 of the axial forces on the rotor: the pad's normal force, the
    bores' axial friction (both bearings), and m g + m Δv_z/T from the motion."""
    ds = r.dataset.sel(time=slice(t0, None))
    t = ds.time.values
    pad = ds.axial_force.sel(bearing="upper").values
    bores = ds.friction_force_axial.sum("bearing").values
    m = ds.attrs["rotor_mass_kg"]
    z = ds.rotor_z.values
    dvz = (z[-1] - z[-2]) / (t[-1] - t[-2]) - (z[1] - z[0]) / (t[1] - t[0])
    span = t[-1] - t[0]
    return np.trapezoid(pad, t) / span, np.trapezoid(bores, t) / span, m * G + m * dvz / span


@pytest.mark.slow
def test_centric_preset_regression():
    r = simulate(load_scenario("Pang2023-centric", REFERENCE))
    s = r.summary
    # the rotor's axial impulse balance: the pad carries the weight less what the whirling
    # rotor's bores carry by axial friction (docs/reproduction.md)
    pad, bores, weight = _impulse_balance(r)
    assert pad + bores == pytest.approx(weight, rel=2e-3)
    assert pad == pytest.approx(s["mean_axial_force_after_0p1s_N"], rel=1e-3)
    assert s["first_axial_contact_time_s"] == pytest.approx(math.sqrt(2 * 2e-4 / G), rel=0.01)
    assert 2300 < s["peak_axial_force_N"] < 3300          # seed ≈ 1990–2250 N; ours 2794 N
    # seed 2390 N; ours 3538 N, reached at 0.49 s in the growing forward whirl (2427 N before
    # the slip and Adams-law corrections of docs/model.md §5.3 and docs/laws.md)
    assert 2400 < s["peak_radial_force_upper_N"] < 4500
    assert s["energy_residual_relative"] < 1e-5
    assert not s["penetration_suspect_upper"] or s["max_penetration_axial_upper_m"] < 1.1e-4


@pytest.mark.slow
def test_eccentric_preset_regression():
    r = simulate(load_scenario("Pang2023", REFERENCE))
    s = r.summary
    c = simulate(load_scenario("Pang2023-centric", REFERENCE)).summary
    # the tilted pad lands on its edge: a lower axial peak than centric (docs/eccentric.md §2)
    assert s["peak_axial_force_N"] < c["peak_axial_force_N"]
    # radial impacts two to four times the centric ones (seed: 5400 vs 2390 N)
    assert 2.0 < s["peak_radial_force_upper_N"] / c["peak_radial_force_upper_N"] < 4.0
    assert s["energy_residual_relative"] < 1e-5
    pad, bores, weight = _impulse_balance(r)
    assert pad + bores == pytest.approx(weight, rel=2e-3)
