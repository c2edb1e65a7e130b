"""Studies under faults: two writers on one directory, a dead worker, a killed parent, a
corrupt record, and the default output directory of `rotordrop sweep`."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rotordrop.cli import app
from rotordrop.errors import InputError, SolverError
from rotordrop.studies import load_study, read_records, run_study
from rotordrop.studies.run import default_out_dir
from rotordrop.studies.runner import run_case
from rotordrop.testing import FakeRunner

GRID = """
[study]
name = "faults"
base = "Pang2023"

[[axis]]
path = "rotor.mass"
values = [{masses}]

[[axis]]
path = "eccentric.angle"
values = ["0 deg", "0.05 deg"]
"""


def _study(tmp_path: Path, masses=("25 kg", "35 kg", "45 kg")) -> Path:
    p = tmp_path / "study.toml"
    p.write_text(GRID.format(masses=", ".join(f'"{m}"' for m in masses)), encoding="utf-8")
    return p


def _wait_for(predicate, proc, timeout=40.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        assert proc.poll() is None, proc.stderr.read().decode()
        time.sleep(0.02)
    pytest.fail("timed out")


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has ended
    except FileNotFoundError:
        return False


_SWEEP = """
import sys
from rotordrop.studies import run_study
from rotordrop.testing import FakeRunner
run_study(sys.argv[1], sys.argv[2], executor=sys.argv[4], workers=2, progress=False,
          runner=FakeRunner(log=sys.argv[3], sleep=float(sys.argv[5])))
"""


def _sweep(study, out, log, executor="serial", sleep=0.2):
    return subprocess.Popen([sys.executable, "-c", _SWEEP, str(study), str(out), str(log), executor, str(sleep)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def test_a_second_writer_on_one_study_is_refused(tmp_path):
    p, out, log = _study(tmp_path), tmp_path / "out", tmp_path / "calls.jsonl"
    first = _sweep(p, out, log)
    try:
        _wait_for(lambda: log.exists() and log.read_text().count("\n") >= 1, first)
        with pytest.raises(InputError, match="in use by another study run"):
            run_study(p, out, executor="serial", progress=False, runner=FakeRunner(), resume=True)
        assert first.wait(timeout=60) == 0, first.stderr.read().decode()
    finally:
        first.kill()
        first.wait()
    lines = (out / "cases.jsonl").read_text().splitlines()
    assert sorted(json.loads(x)["index"] for x in lines) == list(range(6))  # each case once
    assert log.read_text().count("\n") == 6


def test_a_dead_worker_fails_only_its_own_case(tmp_path):
    p = _study(tmp_path)
    out = run_study(p, tmp_path / "out", executor="processes", workers=2, progress=False,
                    runner=FakeRunner(crash_if=("rotor.mass", "35 kg"), sleep=0.05))
    recs = read_records(out / "cases.jsonl")
    assert sorted(recs) == list(range(6))
    assert {i for i, r in recs.items() if r["status"] != "ok"} == {2, 3}  # the 35 kg cases
    assert all(recs[i]["lost"] and "worker lost" in recs[i]["error"] for i in (2, 3))


def test_workers_end_when_the_parent_is_killed(tmp_path):
    p, out, log = _study(tmp_path), tmp_path / "out", tmp_path / "calls.jsonl"
    parent = _sweep(p, out, log, executor="processes", sleep=60)
    workers = []
    try:
        _wait_for(lambda: log.exists() and log.read_text().count("\n") >= 2, parent)
        workers = [json.loads(x)["pid"] for x in log.read_text().splitlines()]
        assert parent.pid not in workers and all(_alive(w) for w in workers)
        parent.send_signal(signal.SIGKILL)  # the parent alone: nothing gets to clean up
        parent.wait()
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not any(_alive(w) for w in workers)
    finally:
        parent.kill()
        for w in workers:  # only if the test failed: leave nothing running
            if _alive(w):
                os.kill(w, signal.SIGKILL)


def test_a_corrupt_record_warns_with_file_and_line(tmp_path):
    p = _study(tmp_path)
    out = run_study(p, tmp_path / "out", executor="serial", progress=False, runner=FakeRunner())
    path = out / "cases.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    lines[2] = lines[2][:10] + "\n"
    path.write_text("".join(lines))
    with pytest.warns(RuntimeWarning, match=r"cases\.jsonl:3: unreadable case record skipped"):
        recs = read_records(path)
    assert len(recs) == 5


def test_sweep_without_out_writes_runs_study_name(tmp_path, monkeypatch):
    p = tmp_path / "tiny.toml"
    p.write_text(textwrap.dedent("""
        [study]
        name = "tiny sweep/1"
        base = "Pang2023"
        keep_results = "none"
        [study.set]
        "drop.duration" = "0.002 s"
        [[axis]]
        path = "rotor.mass"
        values = ["45 kg"]
        """), encoding="utf-8")
    assert default_out_dir(load_study(p)) == Path("runs") / "tiny_sweep_1"
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["sweep", str(p), "--executor", "serial"])
    assert res.exit_code == 0, res.output
    recs = read_records(tmp_path / "runs" / "tiny_sweep_1" / "cases.jsonl")
    assert [r["status"] for r in recs.values()] == ["ok"]
    # again into the same directory: the option that chose it is named, as the user typed it
    res = CliRunner().invoke(app, ["sweep", str(p), "--executor", "serial"])
    assert res.exit_code == 2 and res.output.startswith("error: --out = '")
    assert "tiny_sweep_1': already holds a study with finished cases; pass --resume" in res.output


def test_ctrl_c_in_a_sweep_says_what_is_kept_and_how_to_go_on(tmp_path, monkeypatch):
    """Ctrl-C stops the study (finished cases are on disk already): one line, exit 130."""
    import rotordrop.studies

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(rotordrop.studies, "run_study", interrupted)
    study, out = _study(tmp_path), tmp_path / "out"
    res = CliRunner().invoke(app, ["sweep", str(study), "--out", str(out)], env={"COLUMNS": "300"})
    assert res.exit_code == 130 and "Traceback" not in res.output
    assert f"interrupted: the finished cases are kept in {out}; `rotordrop sweep {study} --out {out} " \
           "--resume` runs the rest" in res.output


def test_a_failed_kept_case_keeps_its_partial_results(tmp_path):
    with pytest.raises(SolverError):
        run_case("Pang2023-centric", {"solver.max_steps": 100}, str(tmp_path / "case"))
    s = json.loads((tmp_path / "case" / "summary.json").read_text())
    assert s["ok"] is False and s["solver_status"] == 3
    assert (tmp_path / "case" / "results.nc").stat().st_size > 0


def test_a_full_disk_while_recording_cuts_the_line_and_says_so(tmp_path, monkeypatch):
    from rotordrop.studies import storage

    p = _study(tmp_path)
    out = run_study(p, tmp_path / "out", executor="serial", progress=False, runner=FakeRunner())
    before = (out / "cases.jsonl").read_bytes()
    real_write = os.write

    def half_then_full(fd, data):  # the first half goes out, then the disk is full
        if len(data) > 8:
            return real_write(fd, bytes(data[: len(data) // 2]))
        raise OSError(28, "No space left on device")

    store = storage.StudyStore(out, load_study(p))
    monkeypatch.setattr(storage.os, "write", half_then_full)
    with pytest.raises(storage.OutputError, match="No space left on device.*--resume"):
        store.append({"index": 0, "status": "ok"})
    monkeypatch.undo()
    assert (out / "cases.jsonl").read_bytes() == before
