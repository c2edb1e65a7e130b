"""Bad input: one clear message naming the field, the value and what is allowed; CLI exit 2."""

import json

import pytest
from typer.testing import CliRunner

from rotordrop.cli import app
from rotordrop.errors import InputError, SolverError
from rotordrop.scenario import load_scenario
from rotordrop.simulate import simulate
from rotordrop.solve.integrate import _advance as REAL_ADVANCE

runner = CliRunner()

BAD = [
    ({"rotor.mass": 0}, "rotor.mass", "greater than 0"),
    ({"rotor.mass": "-45 kg"}, "rotor.mass", "greater than 0"),
    ({"rotor.polar_inertia": 0}, "rotor.polar_inertia", "greater than 0"),
    ({"upper.clearance.radial": "-0.2 mm"}, "upper.clearance.radial", "greater than 0"),
    ({"rotor.mass": "45 blorbs"}, "rotor.mass", "cannot parse"),
    ({"rotor.mass": "45 m"}, "rotor.mass", "wrong dimension"),
    ({"drop.speed": "nan rpm"}, "drop.speed", "finite"),
    ({"drop.speed": float("inf")}, "drop.speed", "finite"),
    ({"rotor.colour": "red"}, "rotor.colour", "unknown key"),
    ({"upper.contact.axial.law": "sticky"}, "upper.contact.axial.law", "impact"),
    ({"upper.friction.radial.law": "glue"}, "upper.friction.radial.law", "coulomb"),
    ({"upper.friction.radial.law": "Adams"}, "upper.friction.radial.law", "did you mean 'adams'?"),
    ({"rotor.mass": "none"}, "rotor.mass", "cannot parse"),  # "none" only for optional fields
]


@pytest.mark.parametrize("overrides, field, allowed", BAD)
def test_bad_field_names_field_value_and_allowed(overrides, field, allowed):
    with pytest.raises(InputError) as exc:
        load_scenario("Pang2023", overrides)
    assert exc.value.field == field
    assert allowed in str(exc.value)


def test_a_misspelt_table_in_a_file_suggests_the_table(tmp_path):
    """`[rotr]` in a scenario file: the error names the table it most likely meant (before: only
    the list of what is allowed), as a misspelt field does."""
    toml = tmp_path / "s.toml"
    toml.write_text('base = "Pang2023"\n[rotr]\nmass = "45 kg"\n')
    with pytest.raises(InputError, match="did you mean 'rotor'\\?"):
        load_scenario(str(toml))
    toml.write_text('base = "Pang2023"\n[upper.frction.axial]\nmu_static = 0.2\n')
    with pytest.raises(InputError, match="did you mean 'upper.friction'\\?"):
        load_scenario(str(toml))


def test_none_turns_an_optional_field_off_in_toml_and_on_the_command_line(tmp_path):
    """TOML has no null: an optional field takes the word "none" (any case) for absent."""
    assert load_scenario("Pang2023", {"solver.energy_rtol": "none"}).solver.energy_rtol is None
    assert load_scenario("Pang2023", {"solver.slip_atol": " None"}).solver.slip_atol is None
    assert load_scenario("Pang2023").solver.energy_rtol == 2e-3
    toml = tmp_path / "s.toml"
    toml.write_text('base = "Pang2023"\nname = "x"\n[solver]\nenergy_rtol = "none"\n')
    assert load_scenario(str(toml)).solver.energy_rtol is None
    assert load_scenario("Pang2023-coastdown").solver.energy_rtol is None  # the preset's choice


def test_a_text_field_on_the_command_line_takes_a_name_that_reads_as_a_number():
    """`--set lower.bearing=61809`: the deep-groove bearings' names are numbers; a text field takes
    the word as it is (before, "expected text (a quoted string)"). A number field still reads TOML."""
    from rotordrop.scenario import parse_override

    assert parse_override("lower.bearing=61809") == ("lower.bearing", "61809")
    assert parse_override('lower.bearing="61809"') == ("lower.bearing", "61809")
    assert parse_override("name=2024") == ("name", "2024")
    assert parse_override("rotor.mass=45") == ("rotor.mass", 45)
    res = runner.invoke(app, ["show", "--set", "lower.bearing=61809", "--set", "name=2024"])
    assert res.exit_code == 0 and 'name = "2024"' in res.output and 'bearing = "61809"' in res.output


def test_a_study_file_given_to_run_and_a_scenario_given_to_sweep_say_which_command(tmp_path):
    study = tmp_path / "st.toml"
    study.write_text('[study]\nname = "st"\nbase = "Pang2023"\n[[axis]]\npath = "rotor.mass"\nvalues = [40]\n')
    scenario = tmp_path / "mine.toml"
    scenario.write_text('base = "Pang2023"\n[rotor]\nmass = 60\n')
    res = runner.invoke(app, ["run", str(study), "--no-figures", "--out", str(tmp_path / "r")],
                        env={"COLUMNS": "300"})
    assert res.exit_code == 2
    assert f"a study file, not a scenario (it has a [study] table): `rotordrop sweep {study}` runs it" in res.output
    res = runner.invoke(app, ["sweep", str(scenario), "--out", str(tmp_path / "s")], env={"COLUMNS": "300"})
    assert res.exit_code == 2 and "mine.toml: study = 'missing': a study file starts with a [study] table" in res.output
    assert "which `rotordrop run` runs" in res.output
    res = runner.invoke(app, ["report", str(tmp_path / "nowhere")], env={"COLUMNS": "300"})
    assert res.exit_code == 2 and "no such directory; expected a run directory" in res.output


def test_unknown_preset_and_bearing():
    with pytest.raises(InputError, match="Pang2023") as err:
        load_scenario("NoSuchPreset")
    assert "did you mean" not in str(err.value)
    with pytest.raises(InputError, match="did you mean 'Pang2023-centric'"):
        load_scenario("pang2023-centrik")
    with pytest.raises(InputError, match="known bearings"):
        simulate(load_scenario("Pang2023", {"upper.bearing": "6205-XYZ"}))


def test_contact_stiffness_with_wrong_unit_is_rejected():
    with pytest.raises(InputError, match="upper.contact.axial.stiffness"):
        simulate(load_scenario("Pang2023", {"upper.contact.axial.stiffness": "1e5 N/mm"}))


def test_initial_overlap_is_rejected():
    # a 0.5° inclined axis puts the bearing planes 0.87 mm off centre: already in the bores
    with pytest.raises(InputError) as exc:
        simulate(load_scenario("Pang2023", {"eccentric.angle": "0.5 deg"}))
    assert "already touches" in str(exc.value)
    assert exc.value.field.endswith("clearance.radial")


@pytest.mark.parametrize("args", [
    ["run", "--set", "rotor.mass=-1", "--no-figures"],
    ["run", "NoSuchPreset"],
    ["run", "--set", "drop.speed='20000 blorbs'"],
    ["run", "--set", "rotor.mas=45"],
    ["run", "--set", "eccentric.angle='0.5 deg'", "--no-figures"],
    ["show", "--set", "upper.support=springy"],
    ["bearing", "NOPE"],
])
def test_cli_user_errors_exit_2_without_traceback(args, tmp_path):
    res = runner.invoke(app, args + (["--out", str(tmp_path)] if args[0] == "run" else []))
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    assert "error:" in res.output


def test_solver_failure_keeps_partial_results(tmp_path):
    sc = load_scenario("Pang2023-centric", {"solver.max_steps": 400, "drop.duration": 0.05})
    with pytest.raises(SolverError) as exc:
        simulate(sc)
    part = exc.value.partial
    assert part is not None
    t = part.dataset.time.values
    assert 0 < t[-1] < 0.05 and t.size > 10
    # the CLI writes what was computed and exits non-zero (not 2: not a user error)
    res = runner.invoke(app, ["run", "Pang2023-centric", "--set", "solver.max_steps=400",
                              "--set", "drop.duration=0.05", "--out", str(tmp_path), "--no-figures"])
    assert res.exit_code == 1
    assert (tmp_path / "results.nc").exists()
    assert json.loads((tmp_path / "summary.json").read_text())["rotor_speed_end_rad_s"] > 0


def _ctrl_c_after(monkeypatch, calls: int):
    """Ctrl-C as the user presses it: a KeyboardInterrupt between two compiled chunks."""
    from rotordrop.solve import integrate

    seen = []

    def advance(*args):
        seen.append(1)
        if len(seen) > calls:
            raise KeyboardInterrupt
        return REAL_ADVANCE(*args)

    monkeypatch.setattr(integrate, "_advance", advance)


def test_ctrl_c_keeps_the_results_so_far(tmp_path, monkeypatch):
    """Interrupted carries the Result up to the last whole chunk (status 5, ok false); the CLI
    writes it as a failed run's and exits 130, as a shell reports Ctrl-C."""
    from rotordrop.errors import Interrupted

    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.05})
    _ctrl_c_after(monkeypatch, 3)  # three chunks of solver.chunk = 5 ms
    with pytest.raises(Interrupted) as exc:
        simulate(sc)
    part = exc.value.partial
    assert part.summary["ok"] is False and part.summary["solver_status"] == 5
    assert part.dataset.time.values[-1] == pytest.approx(0.015)
    assert "interrupted (Ctrl-C) (t = 0.015 s)" in part.summary["solver_message"]
    _ctrl_c_after(monkeypatch, 3)
    res = runner.invoke(app, ["run", "Pang2023-centric", "--set", "drop.duration=0.05",
                              "--out", str(tmp_path), "--no-figures"], env={"COLUMNS": "200"})
    assert res.exit_code == 130 and "INTERRUPTED" in res.output  # the table title, wrapped
    assert "interrupted (Ctrl-C) (t = 0.015 s)" in res.output
    assert "partial results written to" in res.output and "Traceback" not in res.output
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["ok"] is False and saved["solver_status"] == 5
    from rotordrop.report.html import write_report

    assert "RUN INTERRUPTED: interrupted (Ctrl-C)" in write_report(tmp_path).read_text(encoding="utf-8")


def test_ctrl_c_still_stops_whoever_does_not_want_the_results(monkeypatch):
    """Interrupted is a KeyboardInterrupt and no Exception: an `except Exception` (a study's
    case runner) lets it through."""
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.02})
    _ctrl_c_after(monkeypatch, 1)
    with pytest.raises(KeyboardInterrupt):
        try:
            simulate(sc)
        except Exception:  # noqa: BLE001 - what must not catch it
            pytest.fail("an except Exception caught Ctrl-C")


def test_run_writes_results_summary_and_figures(tmp_path):
    import xarray as xr

    res = runner.invoke(app, ["run", "Pang2023-centric", "--set", "drop.duration=0.02", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    ds = xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf")
    assert ds.axial_force.attrs["units"] == "N"
    assert "Pang2023-centric" in ds.attrs["scenario_toml"]
    assert ds.attrs["rotordrop_version"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    from rotordrop.analysis.metrics import metric

    for k, v in summary.items():  # every number is a registered metric, its unit in its key
        if isinstance(v, float) and (m := metric(k)) is not None and m.unit:
            assert k.endswith(("_N", "_m", "_s", "_J", "_Pa", "_rad_s", "_K")), k
    unregistered = [k for k, v in summary.items() if isinstance(v, float) and metric(k) is None]
    assert unregistered == [], unregistered
    assert (tmp_path / "orbit.png").stat().st_size > 10_000
