"""The command line's summary, options and listings, and the Python API (`import rotordrop as rd`)."""

from __future__ import annotations

import io
import json
import math
import re
import subprocess
import sys

import pytest
import xarray as xr
from typer.testing import CliRunner

import rotordrop as rd
from rotordrop import display
from rotordrop.analysis.metrics import METRICS
from rotordrop.bearings.catalogue import list_bearings
from rotordrop.cli import _case_table, _comparison_table, app
from rotordrop.errors import InputError

runner = CliRunner()
SHORT = ["--set", "drop.duration=0.01", "--no-figures", "--no-progress"]


@pytest.fixture(scope="module")
def short_result():
    return rd.simulate("Pang2023", overrides={"drop.duration": 0.01, "rotor.mass": "55 kg"})


# --- the summary in engineering units --------------------------------------------------


def test_every_metric_is_one_row_of_one_table():
    summary = {m.key: 1.0 for m in METRICS}
    labels = [r.label for r in display.rotor_rows(summary)]
    per_bearing = display.bearing_rows(summary)
    shown = len(labels) + 2 * len(per_bearing) + len(display._NOT_SHOWN)
    assert shown == len(METRICS) and len(set(labels)) == len(labels)
    assert all(len(r.values) == 2 for r in per_bearing)


def test_no_row_label_wraps_in_an_80_column_terminal():
    from rich.console import Console

    from rotordrop.cli import _summary_tables

    summary = {m.key: 12345.6 for m in METRICS}
    summary |= {f"whirl_dominant_{b}": "forward_whirl_locked" for b in ("upper", "lower")}
    console = Console(width=80, record=True, file=io.StringIO())
    for table in _summary_tables(summary, "Pang2023"):
        console.print(table)
    lines = console.export_text().splitlines()
    labels = [r.label for r in display.rotor_rows(summary) + display.bearing_rows(summary)]
    assert all(any(f"│ {label} " in line for line in lines) for label in labels)


def test_units_are_engineering_and_bearings_side_by_side():
    summary = {
        "peak_radial_force_upper_N": 11539.0,
        "peak_radial_force_lower_N": 12496.0,
        "max_hertz_pressure_upper_Pa": 4.2e9,
        "orbit_max_radius_lower_m": 2.2e-4,
        "ring_speed_end_upper_rad_s": 2094.395,
        "first_axial_contact_time_s": 0.005522,
    }
    rows = {r.label: r for r in display.bearing_rows(summary) + display.rotor_rows(summary)}
    assert (
        rows["peak radial force"].values == ("11.54", "12.5")
        and rows["peak radial force"].unit == "kN"
    )
    assert (
        rows["max Hertz pressure"].values == ("4200", "—")
        and rows["max Hertz pressure"].unit == "MPa"
    )
    assert (
        rows["orbit max radius"].values == ("—", "0.22") and rows["orbit max radius"].unit == "mm"
    )
    assert rows["ring speed end"].values[0] == "20 000" and rows["ring speed end"].unit == "r/min"
    first = rows["first axial contact time"]
    assert first.values == ("5.522",) and first.unit == "ms"
    hot = display.row("max temperature", "K", [423.15, 300.0])
    assert hot.values == ("150", "26.85") and hot.unit == "°C"


def test_a_warning_for_every_flag():
    assert display.warnings({"ok": True, "solver_status": 0, "complete": True}) == []
    flagged = display.warnings(
        {
            "ok": False,
            "solver_status": 1,
            "solver_message": "step size collapsed",
            "complete": False,
            "metrics_valid_until_s": 0.1,
            "penetration_suspect_lower": True,
            "max_penetration_radial_lower_m": 3e-5,
            "penetration_suspect_upper": True,  # a horizontal drop's: the pad never touched
            "max_penetration_axial_upper_m": -1.07e-4,
            "max_penetration_radial_upper_m": 7.74e-5,
            "energy_residual_relative": 1.08e-3,
        }
    )
    assert len(flagged) == 5
    assert "incomplete" in flagged[0] and "solver status 1: step size collapsed" in flagged[1]
    assert flagged[2].startswith("upper bearing: contact penetration (radial 0.0774 mm) beyond")
    assert flagged[3].startswith("lower bearing: contact penetration (radial 0.03 mm) beyond 10 %")
    assert "valid" in flagged[3]  # and no "axial —": the lower bearing has no axial contact
    assert flagged[4].startswith(
        "energy residual 0.00108 of the dissipated energy, beyond the 0.001 "
    )
    assert "rotordrop verify" in flagged[4] and "shorter drop.duration" in flagged[4]


@pytest.mark.parametrize("residual", [None, 0.0, 2.4e-4, 1e-3])
def test_no_energy_warning_within_the_solver_target(residual):
    summary = {"ok": True, "solver_status": 0, "complete": True}
    assert display.warnings({**summary, "energy_residual_relative": residual}) == []


def test_a_non_finite_energy_residual_is_flagged():
    summary = {"ok": True, "solver_status": 0, "complete": True}
    flagged = display.warnings({**summary, "energy_residual_relative": math.nan})
    assert len(flagged) == 1 and flagged[0].startswith("energy residual not finite ")


# --- the CLI -----------------------------------------------------------------------------


def test_version():
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output.strip() == f"rotordrop {rd.__version__}"


def test_run_title_and_attrs_carry_the_overrides(tmp_path):
    res = runner.invoke(
        app, ["run", "Pang2023", "--out", str(tmp_path), "--set", "rotor.mass=55 kg", *SHORT]
    )
    assert res.exit_code == 0, res.output
    assert "Pang2023 (rotor.mass=55 kg, drop.duration=0.01)" in res.output
    assert "per bearing" in res.output and "upper" in res.output and "lower" in res.output
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as ds:
        assert ds.attrs["overrides"] == "rotor.mass=55 kg, drop.duration=0.01"
        assert (
            ds.attrs["title"] == "rotordrop result: Pang2023 (rotor.mass=55 kg, drop.duration=0.01)"
        )


def test_bearing_loads_take_units():
    plain = runner.invoke(app, ["bearing", "71913C", "--axial", "441", "--radial", "200"])
    units = runner.invoke(app, ["bearing", "71913C", "--axial", "441 N", "--radial", "0.2 kN"])
    assert plain.exit_code == units.exit_code == 0 and plain.output == units.output
    bad = runner.invoke(app, ["bearing", "71913C", "--axial", "441 kg"])
    assert bad.exit_code == 2 and "--axial" in bad.output and "441 kg" in bad.output


def test_bearings_lists_the_catalogue():
    res = runner.invoke(app, ["bearings"], env={"COLUMNS": "80"})
    assert res.exit_code == 0
    assert all(name in res.output for name in list_bearings())
    # whole numbers and readable descriptions in an 80-column terminal
    assert "65 x 90 x 13" in res.output and "45 x 58 x 7" in res.output
    assert (
        "71913C: angular-contact ball bearing 65x90x13 mm, 15 deg, caged, steel balls" in res.output
    )


def test_help_breaks_no_sentence_mid_line():
    """The docstrings wrap at 95 columns; the help wraps them at the terminal's width only (typer's
    rich mode used to keep their line breaks: "the last line is the" / "verdict against ...")."""
    wide = runner.invoke(app, ["--help"], env={"COLUMNS": "200"}).output
    assert "the last line is the verdict against the scenario's [limits], PASS or FAIL" in wide
    own = runner.invoke(app, ["run", "--help"], env={"COLUMNS": "200"}).output
    assert "1 the integration failed (its partial results" in own
    assert "Exit status:" in own  # the paragraphs stay apart


def test_every_option_has_help():
    import typer.main

    command = typer.main.get_command(app)
    missing = [
        f"{name} {p.name}"
        for name, sub in command.commands.items()
        for p in sub.params
        if getattr(p, "help", None) is None and p.param_type_name == "option"
    ]
    assert missing == []


def test_no_help_text_loses_a_bracketed_word_to_rich_markup():
    """`--help` renders its texts as rich markup, where a bare "[catalogue]" is a style tag and
    vanishes ("also the bearings of this scenario's" and nothing after it): each must be
    written "\\[catalogue]"."""
    import typer.main
    from rich.text import Text

    command = typer.main.get_command(app)
    texts = [(name, sub.help or "") for name, sub in command.commands.items()]
    texts += [
        (f"{name} {p.name}", getattr(p, "help", None) or "")
        for name, sub in command.commands.items()
        for p in sub.params
    ]
    lost = [
        where for where, text in texts if Text.from_markup(text).plain != text.replace("\\[", "[")
    ]
    assert lost == []


def test_the_commands_that_run_drops_take_the_same_options():
    """-o/--out, --progress/--no-progress and --workers read alike wherever they apply: `sweep
    -o DIR` failed with "No such option: -o" where `run -o DIR` worked."""
    import typer.main

    commands = typer.main.get_command(app).commands

    def flags(name):
        return {f for p in commands[name].params for f in (*p.opts, *p.secondary_opts)}

    for name in ("run", "sweep", "assess", "paper"):
        assert {"-o", "--out", "--progress", "--no-progress"} <= flags(name), name
    for name in ("sweep", "assess", "paper"):
        assert {"--workers", "--executor"} <= flags(name), name


def test_sweep_and_paper_pass_out_progress_and_workers_on(tmp_path, monkeypatch):
    import rotordrop.studies as studies

    seen = {}

    def fake(*args, **kwargs):
        seen[kwargs.get("progress")] = kwargs
        out = tmp_path / "out"
        out.mkdir(exist_ok=True)
        (out / "cases.jsonl").write_text("")
        (out / "comparison.json").write_text(json.dumps({"numbers": [], "trends": []}))
        return out

    monkeypatch.setattr(studies, "run_study", fake)
    monkeypatch.setattr(studies, "run_paper", fake)
    spec = tmp_path / "study.toml"
    spec.write_text(
        '[study]\nname = "s"\nbase = "Pang2023"\nmode = "grid"\n'
        '[[axis]]\npath = "rotor.mass"\nvalues = [40, 50]\n'
    )
    res = runner.invoke(app, ["sweep", str(spec), "-o", str(tmp_path / "a"), "--no-progress"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["paper", "-o", str(tmp_path / "b"), "--progress", "--workers", "3"])
    assert res.exit_code == 0, res.output
    assert seen[True]["workers"] == 3 and False in seen


def test_sweep_table_shows_what_varies_and_the_key_metrics(tmp_path):
    cases = [
        {
            "index": i,
            "status": "ok",
            "overrides": {"drop.duration": "0.1 s", "rotor.mass": m},
            "metrics": {"peak_axial_force_N": f, "whirl_upper": "forward"},
        }
        for i, (m, f) in enumerate([("25 kg", 1500.0), ("45 kg", 2355.0)])
    ]
    (tmp_path / "cases.jsonl").write_text("".join(json.dumps(c) + "\n" for c in cases))
    console = display_console()
    console.print(_case_table(tmp_path))
    text = console.export_text()
    assert "rotor.mass" in text and "drop.duration" not in text  # only what varies
    assert "2.355" in text and "1.5" in text and "[kN]" in text and "forward" in text


def test_sweep_table_keeps_every_number_whole_in_a_narrow_terminal(tmp_path):
    from rich.console import Console

    metrics = {
        "peak_radial_force_upper_N": 11043.3,
        "peak_radial_force_lower_N": 11901.0,
        "max_hertz_pressure_upper_Pa": 2.426e9,
        "max_hertz_pressure_lower_Pa": 5.17e9,
        "whirl_upper": "bouncing",
    }
    cases = [
        {
            "index": i,
            "status": "ok",
            "overrides": {"eccentric.angle": a, "rotor.mass": m},
            "metrics": {**metrics, "peak_axial_force_N": f},
        }
        for i, (a, m, f) in enumerate([("0.0 deg", "25 kg", 1869.4), ("0.09 deg", "45 kg", 2355.1)])
    ]
    (tmp_path / "cases.jsonl").write_text("".join(json.dumps(c) + "\n" for c in cases))
    console = Console(width=80, record=True, file=io.StringIO())
    console.print(_case_table(tmp_path))
    text = console.export_text()
    assert "1.869" in text and "2.355" in text and "11.04" in text and "case" in text


def test_sweep_marks_the_flagged_cases_and_says_why_cases_failed(tmp_path, monkeypatch):
    from rotordrop import cli

    flagged = {
        "penetration_suspect_upper": True,
        "max_penetration_radial_upper_m": 4.2e-5,
        "max_penetration_axial_upper_m": -1e-4,
        "energy_residual_relative": 2.5e-3,
    }
    cases = [
        {
            "index": 0,
            "status": "ok",
            "overrides": {"rotor.mass": "25 kg"},
            "metrics": {"peak_axial_force_N": 1500.0, "energy_residual_relative": 1e-4},
        },
        {
            "index": 1,
            "status": "ok",
            "overrides": {"rotor.mass": "45 kg"},
            "metrics": {"peak_axial_force_N": 2355.0, **flagged},
        },
        {
            "index": 2,
            "status": "failed",
            "overrides": {"rotor.mass": "65 kg"},
            "metrics": None,
            "error": "SolverError: too many steps (t = 0.006 s)",
        },
    ]
    (tmp_path / "cases.jsonl").write_text("".join(json.dumps(c) + "\n" for c in cases))
    console = display_console()
    monkeypatch.setattr(cli, "console", console)
    console.print(_case_table(tmp_path))
    cli._print_case_notes(tmp_path)
    text = console.export_text()
    rows = {
        line.split()[1]: line for line in text.splitlines() if line[:1] in "│|" and "kg" in line
    }
    assert "flagged" not in rows["0"] and "ok, flagged" in rows["1"] and "flagged" not in rows["2"]
    flags = [line for line in text.splitlines() if line.startswith("case ")]
    assert len(flags) == 3 and all(line.startswith("case 1: ") for line in flags[:2])
    assert "radial 0.042 mm" in flags[0] and "axial" not in flags[0].split("(")[1].split(")")[0]
    assert "energy residual 0.0025" in flags[1]
    assert flags[2] == "case 2: failed: SolverError: too many steps (t = 0.006 s)"


def test_paper_prints_the_headline_rows(tmp_path):
    rows = [
        {
            "quantity": f"q{i}",
            "condition": "c",
            "seed": 100.0,
            "ours": 90.0 + i,
            "unit": "N",
            "ratio": (90.0 + i) / 100,
        }
        for i in range(12)
    ]
    trends = [{"holds": True}, {"holds": False}]
    (tmp_path / "comparison.json").write_text(json.dumps({"numbers": rows, "trends": trends}))
    console = display_console()
    console.print(_comparison_table(tmp_path))
    text = console.export_text()
    assert (
        "1 of 2 claimed trends hold" in text
        and "q7" in text
        and "q8" not in text
        and "0.97" in text
    )


def display_console():
    from rich.console import Console

    return Console(record=True, width=200, file=open("/dev/null", "w"))  # noqa: SIM115


# --- the Python API ----------------------------------------------------------------------


def test_import_is_light():
    """`import rotordrop` and the CLI's import load none of the heavy libraries (a command
    imports what it uses)."""
    code = (
        "import sys, rotordrop, rotordrop.cli; "
        "print(sorted(m for m in ('numba', 'xarray', 'dask', 'matplotlib', 'scipy', 'pint') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


def test_api_names(short_result):
    assert "Pang2023" in rd.presets()
    sc = rd.load_scenario("Pang2023", {"drop.speed": "25000 rpm"})
    assert sc.overrides == {"drop.speed": "25000 rpm"} and "overrides" not in sc.to_toml()
    assert callable(rd.simulate) and callable(rd.run_study)
    # overrides that are no mapping of dotted paths are named, not an AttributeError
    for bad, says in (
        ([("rotor.mass", 45)], "overrides = [('rotor.mass', 45)]: a mapping"),
        ({("rotor", "mass"): 45}, "overrides key = ('rotor', 'mass'): a dotted field path"),
    ):
        with pytest.raises(InputError, match=re.escape(says)):
            rd.load_scenario("Pang2023", bad)
    assert isinstance(short_result, rd.Result)


def test_result_repr_is_short_and_html_has_both_tables(short_result):
    text = repr(short_result)
    assert "\n" not in text and len(text) < 300
    assert text.startswith("<rotordrop Result Pang2023 (drop.duration=0.01, rotor.mass=55 kg): ok")
    html = short_result._repr_html_()
    assert "<th>upper</th><th>lower</th>" in html and "peak radial force" in html


def test_plot_returns_figures_and_writes_only_when_asked(short_result, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    monkeypatch.chdir(tmp_path)
    fig = short_result.plot("orbit")
    assert isinstance(fig, Figure) and list(tmp_path.iterdir()) == []
    short_result.plot("forces", out_dir=tmp_path / "figs")
    assert [p.name for p in (tmp_path / "figs").iterdir()] == ["forces.png"]
    with pytest.raises(InputError, match="plot = 'nope'.*orbit"):
        short_result.plot("nope")
    with pytest.raises(InputError, match="plot = 'Orbt'.*did you mean 'orbit'"):
        short_result.plot("Orbt")


def test_the_tour_notebook_is_committed_without_outputs():
    """examples/rotordrop_tour.ipynb is executed by .ci/run (nbclient); the file keeps none."""
    from pathlib import Path

    nb = json.loads((Path(__file__).parents[1] / "examples" / "rotordrop_tour.ipynb").read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code and all(c["outputs"] == [] and c["execution_count"] is None for c in code)


def test_jit_load_before_the_clock_has_the_runs_argument_types():
    """integrate() loads (or compiles) the compiled loop before it starts timing, by a call
    with the run's argument types: the run itself then adds no second specialisation, which
    would be compiled inside wall_time_s."""
    import numpy as np

    from rotordrop.solve import integrate as I
    from rotordrop.solve.model import build_model

    model = build_model(rd.load_scenario("Pang2023", {"drop.duration": 0.002}))
    y0 = model.y0.copy()
    I._load_compiled(model, I.rosw_chunk)
    assert np.array_equal(model.y0, y0)  # the warm-up call moves nothing
    before = list(I.rosw_chunk.signatures)
    I.integrate(model)
    assert len(before) == 1 and I.rosw_chunk.signatures == before
    assert I.is_cached("rosw") is True and I.is_cached("RK45") is None
