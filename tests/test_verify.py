"""`rotordrop verify`: any scenario's solver against the validation set's tight references
(docs/solver.md §5, "Your own scenario")."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from rotordrop.cli import app
from rotordrop.validation import CHECKS, METRICS, TARGET, VERIFY_RUNS, verify

runner = CliRunner()
#: the centric preset's first 50 ms: the first axial impact and the rings' first spin-up
SHORT = ["Pang2023-centric", "--set", "drop.duration=0.05", "--executor", "serial"]
#: a solver far too loose for a drop: the error norm alone, at atol 1e-5 m and rtol 1e-3, with
#: steps of up to 0.1 ms (the shipped 20 µs cap alone keeps these 50 ms within 0.04 %)
LOOSE = [
    "--set",
    "solver.atol=1e-5",
    "--set",
    "solver.rtol=1e-3",
    "--set",
    "solver.slip_atol=none",
    "--set",
    "solver.energy_rtol=none",
    "--set",
    "solver.max_step=0.1 ms",
]


@pytest.fixture(scope="module")
def shipped():
    done = []
    result = verify(
        "Pang2023-centric",
        {"drop.duration": 0.05},
        executor="serial",
        on_done=lambda run, wall: done.append(run),
    )
    return result, done


def test_every_run_is_made_once_in_order(shipped):
    _, done = shipped
    assert done == list(VERIFY_RUNS) and len(VERIFY_RUNS) == 2 + len(CHECKS)


def test_the_shipped_solver_meets_the_references_on_the_first_impact(shipped):
    result, _ = shipped
    rows = {r["metric"]: r for r in result["rows"]}
    assert set(rows) <= set(METRICS)
    impact = rows["peak_axial_force_N"]
    # the first impact is not chaotic: four tight references agree on it to far below 2 %
    assert not impact["chaotic"] and abs(impact["spread"]) < 1e-3
    assert abs(impact["error"]) <= TARGET
    assert abs(result["energy_residual_reference"]) < 1e-6


def test_cli_prints_the_table_and_the_claim(tmp_path):
    out = tmp_path / "sub" / "verify.json"
    res = runner.invoke(app, ["verify", *SHORT, "--json", str(out), "--check"])
    assert res.exit_code == 0, res.output
    assert "reference: done in" in res.output
    # each metric in words and in the unit `run` shows it in (kN, mm, ms, r/min), not in SI
    cells = {
        line.split("│")[1].strip(): [c.strip() for c in line.split("│")[2:-1]]
        for line in res.output.splitlines()
        if "│" in line
    }
    assert cells["peak axial force"][2] == "kN" and cells["orbit max radius, upper"][2] == "µm"
    assert cells["ring speed end, lower"][2] == "r/min" and "peak_axial_force_N" not in res.output
    assert (
        res.output.strip().splitlines()[-1].startswith("met: every non-chaotic metric within 2 %")
    )
    written = json.loads(out.read_text())
    assert written["scenario"] == "Pang2023-centric" and written["rows"]


def test_a_loose_solver_is_reported_missed_and_the_references_stay_tight(shipped, tmp_path):
    out = tmp_path / "loose.json"
    res = runner.invoke(app, ["verify", *SHORT, *LOOSE, "--json", str(out), "--check"])
    assert res.exit_code == 3, res.output
    assert "MISSED" in res.output and "energy residual" in res.output
    loose = json.loads(out.read_text())
    assert abs(loose["energy_residual_fast"]) > 1e-3
    # the user's tolerances reach the run as given only: the references are the shipped ones
    tight = {r["metric"]: r["reference"] for r in shipped[0]["rows"]}
    assert {r["metric"]: r["reference"] for r in loose["rows"]} == tight
    # without --check the outcome is printed, and the command succeeds
    assert runner.invoke(app, ["verify", *SHORT, *LOOSE]).exit_code == 0


@pytest.mark.parametrize(
    "args, field",
    [
        (["--set", "solver.rtol=-1"], "solver.rtol"),
        (["--executor", "bogus"], "executor"),
        (["--json", "."], "--json"),
    ],
)
def test_bad_input_exits_2_before_any_drop(args, field):
    res = runner.invoke(app, ["verify", *SHORT, *args])
    assert res.exit_code == 2, res.output
    assert field in res.output and "done in" not in res.output


def test_a_failed_run_exits_1_and_names_it():
    res = runner.invoke(app, ["verify", *SHORT, "--set", "solver.max_steps=100"])
    assert res.exit_code == 1, res.output
    assert "solver as given" in res.output and "too many steps" in res.output
