"""Studies: study files, executors, resumable storage, the paper study (fast, fake runners)."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from rotordrop.errors import InputError
from rotordrop.studies import (
    load_study,
    open_study,
    read_records,
    run_paper,
    run_study,
    study_from_dict,
)
from rotordrop.testing import FakeRunner

GRID = """
[study]
name = "mass-angle"
base = "Pang2023"
mode = "grid"
keep_results = { "eccentric.angle" = ["0 deg"] }

[study.set]
"drop.speed" = "20000 rpm"

[[axis]]
path = "rotor.mass"
values = ["25 kg", "35 kg", "45 kg"]

[[axis]]
path = "eccentric.angle"
start = 0.0
stop = 0.05
num = 2
unit = "deg"
"""


def _write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text), encoding="utf-8")
    return p


def _metrics_table(out: Path) -> dict:
    return {i: r["metrics"] for i, r in read_records(out / "cases.jsonl").items()}


# ------------------------------------------------------------------ study files


def test_grid_expands_in_order_with_units(tmp_path):
    s = load_study(_write(tmp_path, GRID))
    assert s.dims == ("rotor.mass", "eccentric.angle") and s.shape == (3, 2)
    assert len(s.cases) == 6
    c = s.cases[3]
    assert c.overrides == {"drop.speed": "20000 rpm", "rotor.mass": "35 kg", "eccentric.angle": "0.05 deg"}
    assert c.position == (1, 1)
    assert s.axes[0].coords == (25.0, 35.0, 45.0) and s.axes[0].unit == "kg"
    assert s.axes[1].coords == (0.0, 0.05) and s.axes[1].unit == "deg"
    assert [s.keeps(c) for c in s.cases] == [True, False] * 3


def test_zip_and_random_modes():
    z = study_from_dict({"study": {"name": "z", "mode": "zip"},
                         "axis": [{"path": "rotor.mass", "values": ["25 kg", "45 kg"]},
                                  {"path": "drop.speed", "values": [1000.0, 2000.0], "unit": "rpm"}]})
    assert z.dims == ("case",) and [c.overrides for c in z.cases] == [
        {"rotor.mass": "25 kg", "drop.speed": "1000.0 rpm"}, {"rotor.mass": "45 kg", "drop.speed": "2000.0 rpm"}]
    spec = {"study": {"name": "r", "mode": "random", "seed": 7},
            "random": [{"path": "rotor.mass", "distribution": "uniform", "parameters": {"low": 25, "high": 65},
                        "unit": "kg", "samples": 20},
                       {"path": "upper.support", "distribution": "choice", "samples": 20,
                        "parameters": {"values": ["balls", "rigid"], "weights": [3, 1]}}]}
    r1, r2 = study_from_dict(spec), study_from_dict(spec)
    assert [c.overrides for c in r1.cases] == [c.overrides for c in r2.cases]  # seeded
    masses = np.array(r1.axes[0].coords)
    assert len(masses) == 20 and masses.min() >= 25 and masses.max() <= 65
    assert set(r1.axes[1].coords) <= {"balls", "rigid"}
    spec["study"]["seed"] = 8
    assert [c.overrides for c in study_from_dict(spec).cases] != [c.overrides for c in r1.cases]


@pytest.mark.parametrize("data, field", [
    ({"study": {"name": "x", "colour": 1}, "axis": [{"path": "a", "values": [1]}]}, "colour"),
    ({"study": {"name": "x"}, "axis": [{"path": "a", "values": [1], "num": 3}]}, "axis[0]"),
    ({"study": {"name": "x", "mode": "zip"}, "axis": [{"path": "a", "values": [1, 2]}, {"path": "b", "values": [1]}]}, "axis"),
    ({"study": {"name": "x", "mode": "cube"}, "axis": [{"path": "a", "values": [1]}]}, "mode"),
    ({"study": {"name": "x", "mode": "random", "samples": 3},
      "random": [{"path": "a", "distribution": "normal", "parameters": {"mean": 1}}]}, "random[0]"),
    ({"study": {"name": "x", "set": {"a": 1}}, "axis": [{"path": "a", "values": [1]}]}, "axis.path"),
    ({"study": {"name": "x"}}, "axis"),
])
def test_bad_study_files_name_the_field(data, field):
    with pytest.raises(InputError) as e:
        study_from_dict(data)
    assert field in e.value.field


@pytest.mark.parametrize("data, says", [
    ({"study": {"name": "x", "axes": [{"path": "a", "values": [1]}]}},
     "allowed here: name, base, mode, description, samples, seed, keep_results, set; [[axis]] and "
     "[[random]] are tables of their own, after [study]"),
    ({"study": {"name": "x"}, "axes": [{"path": "a", "values": [1]}]},
     "allowed here: study, axis, random; did you mean 'axis'?"),
    ({"study": {"name": "x"}, "axis": [{"path": "a", "valus": [1]}]}, "did you mean 'values'?"),
    ({"study": {"name": "x", "colour": 1}, "axis": [{"path": "a", "values": [1]}]}, "allowed here: name,"),
])
def test_an_unknown_key_in_a_study_file_gets_what_is_allowed_there(data, says):
    """Not pydantic's bare "Extra inputs are not permitted": the keys that table takes, the one
    most likely meant, and where the axes go when they were put inside [study]."""
    with pytest.raises(InputError) as e:
        study_from_dict(data)
    assert "unknown key" in e.value.allowed and says in e.value.allowed


def test_unknown_scenario_path_fails_before_launch(tmp_path):
    pytest.importorskip("rotordrop.scenario").load_scenario  # noqa: B018
    from rotordrop.scenario import load_scenario

    load_scenario("Pang2023")  # the scenario layer must work for this test to mean anything
    p = _write(tmp_path, GRID.replace('"rotor.mass"', '"rotor.mas"'))
    out = tmp_path / "out"
    with pytest.raises(InputError):
        run_study(p, out, executor="serial", progress=False, runner=FakeRunner(), validate=True)
    assert not (out / "cases.jsonl").exists()


RANDOM_OUT_OF_RANGE = """
[study]
name = "mc"
base = "Pang2023"
mode = "random"
samples = 4
seed = 1

[[random]]
path = "upper.friction.axial.mu_dynamic"
distribution = "normal"
parameters = { mean = 0.1, std = 0.2 }
"""


@pytest.mark.parametrize("text, says", [
    # a draw out of the field's range: the file, the draw and what to change, before anything runs
    (RANDOM_OUT_OF_RANGE, ["s.toml: upper.friction.axial.mu_dynamic = -0.16", "must be at least 0",
                           "sample 4 of 4 drawn by [[random]] upper.friction.axial.mu_dynamic",
                           "narrow the distribution"]),
    # a grid value out of range: the file and the axis value
    (GRID.replace('"45 kg"', '"-45 kg"'), ["s.toml: rotor.mass = '-45 kg'", "value 3 of 3 of [[axis]] rotor.mass"]),
])
def test_a_case_out_of_range_names_the_file_and_the_case(tmp_path, text, says):
    p = tmp_path / "s.toml"
    p.write_text(text)
    out = tmp_path / "out"
    with pytest.raises(InputError) as info:
        run_study(p, out, executor="serial", progress=False, runner=FakeRunner(), validate=True)
    for part in says:
        assert part in str(info.value)
    assert not (out / "cases.jsonl").exists()


# ------------------------------------------------------------------ running and storage


def test_serial_study_records_and_dataset(tmp_path):
    p = _write(tmp_path, GRID)
    out = run_study(p, tmp_path / "out", executor="serial", progress=False,
                    runner=FakeRunner(fail_if=("rotor.mass", "35 kg")))
    recs = read_records(out / "cases.jsonl")
    assert sorted(recs) == list(range(6))
    assert [recs[i]["status"] for i in range(6)] == ["ok", "ok", "failed", "failed", "ok", "ok"]
    assert "fake failure" in recs[2]["error"] and "RuntimeError" in recs[2]["traceback"]
    assert (out / "study.toml").read_text() == p.read_text()
    assert (out / "cases" / "00000" / "results.nc").exists() and not (out / "cases" / "00001").exists()
    ds = open_study(out)
    assert ds["peak_axial_force_N"].dims == ("rotor.mass", "eccentric.angle")
    assert ds["rotor.mass"].attrs["units"] == "kg" and ds["eccentric.angle"].values.tolist() == [0.0, 0.05]
    assert ds["peak_axial_force_N"].attrs["units"] == "N"
    assert ds["status"].values.tolist() == [["ok", "ok"], ["failed", "failed"], ["ok", "ok"]]
    assert np.isnan(ds["peak_axial_force_N"].values[1]).all()
    assert ds["whirl_type.upper"].dtype.kind in "OU" and ds["whirl_type.upper"].values[0, 0] in ("forward", "bouncing")
    assert ds["peak_radial_force_N.upper"].values[2, 1] == pytest.approx(50 + (20000 + 45 + 0.05) ** 2)
    assert "fake failure" in str(ds["error"].values[1, 0])
    assert ds.attrs["cases_failed"] == 2


def test_existing_directory_needs_resume_and_the_same_study(tmp_path):
    p = _write(tmp_path, GRID)
    out = run_study(p, tmp_path / "out", executor="serial", progress=False, runner=FakeRunner())
    with pytest.raises(InputError, match="resume"):
        run_study(p, out, executor="serial", progress=False, runner=FakeRunner())
    other = _write(tmp_path, GRID.replace('"45 kg"', '"55 kg"'), "other.toml")
    with pytest.raises(InputError, match="different study"):
        run_study(other, out, executor="serial", progress=False, runner=FakeRunner(), resume=True)


def test_resume_reruns_only_missing_and_survives_a_torn_line(tmp_path):
    p = _write(tmp_path, GRID)
    log = tmp_path / "calls.jsonl"
    out = run_study(p, tmp_path / "out", executor="serial", progress=False, runner=FakeRunner(log=str(log)))
    lines = (out / "cases.jsonl").read_text().splitlines(keepends=True)
    # drop two finished cases and leave a torn half line, as a kill in mid-write would
    (out / "cases.jsonl").write_text("".join(lines[:4]) + lines[4][: len(lines[4]) // 2])
    log.unlink()
    run_study(p, out, executor="serial", progress=False, runner=FakeRunner(log=str(log)), resume=True)
    rerun = [json.loads(x)["overrides"] for x in log.read_text().splitlines()]
    assert len(rerun) == 2
    recs = read_records(out / "cases.jsonl")
    assert sorted(recs) == list(range(6)) and all(r["status"] == "ok" for r in recs.values())
    assert all(line.endswith("\n") for line in (out / "cases.jsonl").read_text().splitlines(keepends=True))


def test_executors_give_the_same_numbers(tmp_path):
    p = _write(tmp_path, GRID)
    runs = {}
    for ex in ("serial", "processes", "dask"):
        out = run_study(p, tmp_path / ex, executor=ex, workers=2, progress=False, runner=FakeRunner())
        recs = read_records(out / "cases.jsonl")
        runs[ex] = ({i: r["metrics"] for i, r in recs.items()}, open_study(out))
    for ex in ("processes", "dask"):
        assert runs[ex][0] == runs["serial"][0]
        a, b = runs[ex][1].drop_vars("wall_time_s"), runs["serial"][1].drop_vars("wall_time_s")
        xr.testing.assert_identical(a, b)


def test_a_dead_worker_is_recorded_as_lost_and_rerun_on_resume(tmp_path):
    p = _write(tmp_path, GRID)
    out = run_study(p, tmp_path / "out", executor="processes", workers=2, progress=False,
                    runner=FakeRunner(crash_if=("rotor.mass", "45 kg"), sleep=0.05))
    recs = read_records(out / "cases.jsonl")
    assert sorted(recs) == list(range(6))
    lost = [i for i, r in recs.items() if r.get("lost")]
    assert 4 in lost or 5 in lost  # the cases of the crashing worker, at least
    assert all(recs[i]["status"] == "failed" and "worker lost" in recs[i]["error"] for i in lost)
    run_study(p, out, executor="processes", workers=2, progress=False, runner=FakeRunner(), resume=True)
    after = read_records(out / "cases.jsonl")
    assert all(after[i]["status"] == "ok" for i in lost)


_KILL_SCRIPT = """
import sys
from rotordrop.studies import run_study
from rotordrop.testing import FakeRunner
run_study(sys.argv[1], sys.argv[2], executor=sys.argv[4], workers=2, progress=False,
          runner=FakeRunner(log=sys.argv[3], sleep=0.15))
"""


@pytest.mark.parametrize("executor", ["serial", "processes"])
def test_kill_9_mid_study_loses_nothing_and_resume_redoes_nothing(tmp_path, executor):
    text = GRID.replace('values = ["25 kg", "35 kg", "45 kg"]',
                        'values = ["25 kg", "30 kg", "35 kg", "40 kg", "45 kg", "50 kg", "55 kg", "60 kg"]')
    p = _write(tmp_path, text)
    out, log = tmp_path / "out", tmp_path / "calls.jsonl"
    proc = subprocess.Popen([sys.executable, "-c", _KILL_SCRIPT, str(p), str(out), str(log), executor],
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 40
    try:
        while time.monotonic() < deadline:
            if len(read_records(out / "cases.jsonl")) >= 4:
                break
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.02)
        else:
            pytest.fail("the study did not get going")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the study and its workers: nothing gets to clean up
        proc.wait()
    before = read_records(out / "cases.jsonl")
    assert 4 <= len(before) < 16
    finished = {json.dumps(r["overrides"], sort_keys=True) for r in before.values()}
    log.unlink()
    run_study(p, out, executor=executor, workers=2, progress=False, runner=FakeRunner(log=str(log)), resume=True)
    rerun = {json.dumps(json.loads(x)["overrides"], sort_keys=True) for x in log.read_text().splitlines()}
    assert not rerun & finished  # nothing that finished ran again
    after = read_records(out / "cases.jsonl")
    assert sorted(after) == list(range(16)) and all(r["status"] == "ok" for r in after.values())
    assert {i: before[i]["metrics"] for i in before} == {i: after[i]["metrics"] for i in before}
    assert (open_study(out)["status"] == "ok").all()


# ------------------------------------------------------------------ the paper study


def test_paper_study_quick_with_a_fake_runner(tmp_path):
    out = run_paper(tmp_path / "paper", executor="serial", quick=True, progress=False,
                    runner=FakeRunner(paper=True))
    for t in ("table2", "table3", "table4"):
        ds = open_study(out / t)
        assert ds.sizes["eccentric.angle"] == 2 and (ds["status"] == "ok").all()
        assert "paper.peak_axial_force_N" in ds
    cmp = json.loads((out / "comparison.json").read_text())
    ids = {r["id"] for r in cmp["numbers"]}
    assert {"axial_peak_nonecc", "axial_peak_ecc", "radial_peak_ecc", "orbit_major_ecc", "housing_peak_ecc"} <= ids
    row = next(r for r in cmp["numbers"] if r["id"] == "axial_peak_ecc")
    assert row["seed"] == 2270.0 and row["ours"] > 0 and row["ratio"] == pytest.approx(row["ours"] / 2270.0)
    assert any(t["holds"] is not None for t in cmp["trends"])
    assert "| claim |" in (out / "comparison.md").read_text()
    figs = {p.name for p in (out / "figures").glob("*.png")}
    assert {"fig05_orbits.png", "fig06_axial_force.png", "fig10_maxima_table2.png", "fig23_housing_force.png"} <= figs


def test_full_paper_grid_shape():
    from rotordrop.studies.paper import paper_studies

    st = paper_studies()
    assert {k: s.shape for k, s in st.items()} == {"table2": (5, 6), "table3": (5, 6), "table4": (4, 6)}
    assert st["table2"].fixed == {"upper.clearance.axial": "0.25 mm", "drop.speed": "20000 rpm"}
    assert sum(s.keeps(c) for s in st.values() for c in s.cases) == 2 * (5 + 5 + 4)


# ------------------------------------------------------------------ one tiny real study


def _without_timing(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if "wall_time" not in k}


@pytest.mark.slow  # ~17 s on 2 cores with numba's cache warm; compiling in each worker takes longer
def test_tiny_real_study_same_numbers_serial_and_processes(tmp_path):
    pytest.importorskip("rotordrop.simulate")
    p = _write(tmp_path, """
        [study]
        name = "tiny-real"
        base = "Pang2023"
        keep_results = "all"
        [study.set]
        "drop.duration" = "0.01 s"
        [[axis]]
        path = "eccentric.angle"
        values = ["0 deg", "0.05 deg"]
        """)
    a = run_study(p, tmp_path / "serial", executor="serial", progress=False)
    b = run_study(p, tmp_path / "processes", executor="processes", workers=2, progress=False)
    ra, rb = read_records(a / "cases.jsonl"), read_records(b / "cases.jsonl")
    assert all(r["status"] == "ok" for r in ra.values()), [r.get("error") for r in ra.values()]
    assert {i: _without_timing(r["metrics"]) for i, r in ra.items()} == \
        {i: _without_timing(r["metrics"]) for i, r in rb.items()}
    assert (a / "base_scenario.toml").exists()
    ds = open_study(a)
    assert ds["peak_axial_force_N"].dims == ("eccentric.angle",)
    assert np.all(ds["peak_axial_force_N"].values > 0)
    with xr.open_dataset(a / "cases" / "00001" / "results.nc", engine="h5netcdf") as res:
        assert "axial_force" in res and res.attrs.get("scenario_toml")


def test_comparison_of_an_empty_directory_has_every_row_and_no_numbers(tmp_path):
    from rotordrop.studies.compare import write_comparison

    cmp = write_comparison(tmp_path)
    assert len(cmp["numbers"]) > 20 and all(r["ours"] is None for r in cmp["numbers"])
    assert all(t["holds"] is None for t in cmp["trends"])
    assert (tmp_path / "comparison.md").exists()


def test_progress_line_keeps_its_counts_and_times_whole_on_80_columns(monkeypatch):
    """A long study name beside the bar: the bar gives way, not the counts and times (they
    read '0:00… elapsed • 0:00:… left' before)."""
    import rich
    from rich.console import Console

    from rotordrop.studies.run import _Progress

    console = Console(width=80, record=True, force_terminal=False)
    monkeypatch.setattr(rich, "_console", console)
    with _Progress(True, "Pang2023-table4-clearance-quick", 4, 0, 0) as bar:
        for ok in (True, False, True, True):
            bar.advance(ok)
    line = console.export_text().strip().splitlines()[-1]
    assert line.startswith("Pang2023-table4-clearance-quick ")
    assert re.search(r" 4/4 1 failed • \d:\d\d:\d\d elapsed • \d:\d\d:\d\d left$", line), line


EXAMPLES = Path(__file__).parents[1] / "examples"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_every_example_file_loads_as_what_it_is(path):
    """The shipped examples keep up with the schema: each study's cases (every axis value)
    and each scenario load as `sweep` and `run` would load them, before anything runs."""
    from rotordrop.scenario import load_scenario
    from rotordrop.studies.run import validate_study

    if "[study]" in path.read_text(encoding="utf-8"):
        study = load_study(path)
        assert study.cases and validate_study(study) is not None
    else:
        assert load_scenario(str(path)).name
