"""Nothing lost, nothing silent (the output side): a run directory holds one run's files as a set,
streamed runs survive a kill, a failed run says so, and every output fault is one line, exit 2.

Fault injection: a process killed inside the write and inside the commit, a writer raising
mid-write, a full disk (a small tmpfs when the test may mount one, else an injected ENOSPC), a
results.nc held open by another program, a second writer, a streamed run killed after its first
blocks."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from rotordrop.analysis.status import summarize_run
from rotordrop.cli import app
from rotordrop.errors import OutputError, SolverError
from rotordrop.report.html import write_report
from rotordrop.rundir import RunDir
from rotordrop.scenario import load_scenario
from rotordrop.simulate import Result, simulate
from test_plots import make_result_dataset

runner = CliRunner()
TESTS = Path(__file__).parent
SHORT = ["--set", "drop.duration=0.01", "--no-figures", "--no-progress"]


def _result(tag: str, n: int = 40) -> Result:
    ds = make_result_dataset(n)
    ds.attrs.update(solver_status=0, solver_message="fine", complete=1, tag=tag)
    return Result(ds, {"ok": True, "tag": tag})


def _snapshot(directory: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir()) if p.is_file()
            and not p.name.startswith(".")}


def _tag(directory: Path) -> tuple:
    with xr.open_dataset(directory / "results.nc", engine="h5netcdf") as ds:
        nc = ds.attrs["tag"]
    return nc, json.loads((directory / "summary.json").read_text())["tag"]


@contextmanager
def _held_by_another_process(script, path, ready):
    """Run `script` on `path` in a subprocess until the block ends; it prints `ready` first."""
    holder = subprocess.Popen([sys.executable, "-c", script, str(path)], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert holder.stdout.readline().strip() == ready
        yield
    finally:
        holder.kill()
        holder.wait()


def _one_line_error(res, *words):
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    lines = [ln for ln in res.output.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, res.output
    assert all(w in lines[0] for w in words), res.output  # the whole message on that line


# ------------------------------------------------------------------ the run set


def test_a_new_set_replaces_the_old_one_whole_and_leaves_other_files(tmp_path):
    old = _result("old")
    old.save(tmp_path)  # with figures
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "report.html").write_text("<p>old report</p>")
    assert (tmp_path / "orbit.png").exists()
    _result("new").save(tmp_path, figures=False)
    names = {p.name for p in tmp_path.iterdir() if not p.name.startswith(".")}
    assert names == {"results.nc", "summary.json", "notes.txt"}  # no stale figures or report
    assert _tag(tmp_path) == ("new", "new")
    assert not (tmp_path / ".rotordrop-staging").exists()


def test_a_writer_failing_mid_write_leaves_the_old_set(tmp_path, monkeypatch):
    import rotordrop.simulate as sim

    _result("old").save(tmp_path, figures=False)
    before = _snapshot(tmp_path)

    def boom(path, text):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(sim, "atomic_write_text", boom)  # results.nc is staged, summary fails
    with pytest.raises(OutputError, match="No space left on device.*keeps its previous files"):
        _result("new").save(tmp_path, figures=False)
    assert _snapshot(tmp_path) == before
    assert not (tmp_path / ".rotordrop-staging").exists()


_KILL_IN_WRITE = """
import os, sys, time
sys.path.insert(0, sys.argv[3])
import rotordrop.simulate as sim
from test_plots import make_result_dataset
ds = make_result_dataset(40)
ds.attrs.update(solver_status=0, complete=1, tag="new")
real_text, real_replace = sim.atomic_write_text, os.replace
def hang(msg):
    print(msg, flush=True)
    time.sleep(60)
def in_write(path, text):  # results.nc is staged, summary.json is being written
    real_text(path, text[: len(text) // 2])
    hang("in-write")
def in_commit(src, dst):  # the journal is written, results.nc has just moved in
    real_replace(src, dst)
    if str(dst).endswith("results.nc") and "staging" not in str(dst):
        hang("in-commit")
if sys.argv[2] == "write":
    sim.atomic_write_text = in_write
else:
    os.replace = in_commit
sim.Result(ds, {"ok": True, "tag": "new"}).save(sys.argv[1], figures=False)
"""


def _kill_inside(stage: str, directory: Path) -> None:
    proc = subprocess.Popen([sys.executable, "-c", _KILL_IN_WRITE, str(directory), stage, str(TESTS)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == f"in-{stage}", proc.stderr.read()
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()


def test_kill_inside_the_write_keeps_the_old_set(tmp_path):
    _result("old").save(tmp_path, figures=False)
    before = _snapshot(tmp_path)
    _kill_inside("write", tmp_path)
    assert _snapshot(tmp_path) == before  # the torn summary is in the staging directory only
    RunDir(tmp_path).recover_now()
    assert _snapshot(tmp_path) == before and not (tmp_path / ".rotordrop-staging").exists()


def test_kill_inside_the_commit_is_rolled_forward(tmp_path):
    _result("old").save(tmp_path, figures=False)
    _kill_inside("commit", tmp_path)
    assert not (tmp_path / "summary.json").exists()  # never the old summary beside new results
    write_report(tmp_path)  # any later writer or report finishes the commit first
    assert _tag(tmp_path) == ("new", "new")
    assert not (tmp_path / ".rotordrop-commit.json").exists()


# ------------------------------------------------------------------ refused before the integration


def _mount_tmpfs(path: Path, size: str) -> bool:
    path.mkdir(parents=True, exist_ok=True)
    if sys.platform != "linux" or os.geteuid() != 0:
        return False
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                         capture_output=True, check=False)
    return res.returncode == 0


@pytest.fixture
def small_disk(tmp_path):
    """A 400 kB filesystem (a tmpfs), or None where this test may not mount one."""
    disk = tmp_path / "disk"
    if not _mount_tmpfs(disk, "400k"):
        yield None
        return
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True, check=False)


def test_a_full_disk_is_refused_before_the_run(small_disk, tmp_path, monkeypatch):
    if small_disk is None:  # no tmpfs: pretend the disk has 100 kB free
        import shutil

        free = shutil.disk_usage(tmp_path)._replace(free=100_000)
        monkeypatch.setattr("rotordrop.fsutil.shutil.disk_usage", lambda p: free)
        small_disk = tmp_path / "disk"
    res = runner.invoke(app, ["run", "Pang2023-centric", "--out", str(small_disk / "run"), *SHORT])
    _one_line_error(res, "not enough free space", "MB needed")
    assert not (small_disk / "run" / "results.nc").exists()


def test_a_full_disk_while_writing_is_an_error_not_a_crash(small_disk, tmp_path):
    """Written past the probe (Result.save itself has none): ENOSPC is a clean OutputError and
    the process lives on (it crashed in HDF5 with exit 139 before)."""
    if small_disk is None:
        pytest.skip("needs a small tmpfs (root on Linux)")
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(TESTS)!r})
        from test_plots import make_result_dataset
        from rotordrop.errors import OutputError
        from rotordrop.simulate import Result
        try:
            Result(make_result_dataset(6000), {{"ok": True}}).save({str(small_disk / 'run')!r}, figures=False)
        except OutputError as exc:
            print("refused:", exc)
        """)
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60,
                         check=False)
    assert res.returncode == 0, res.stderr
    assert "No space left on device" in res.stdout
    assert not any((small_disk / "run").glob("*.nc"))  # no torn file either


def test_a_results_nc_open_elsewhere_is_refused_and_untouched(tmp_path):
    _result("old").save(tmp_path, figures=False)
    size = (tmp_path / "results.nc").stat().st_size
    hold = ("import h5py, sys, time; f = h5py.File(sys.argv[1], 'r'); print('open', flush=True); "
            "time.sleep(60)")
    with _held_by_another_process(hold, tmp_path / "results.nc", "open"):
        res = runner.invoke(app, ["run", "Pang2023-centric", "--out", str(tmp_path), *SHORT])
        _one_line_error(res, "results.nc is open in another program")
        sc = load_scenario("Pang2023-centric", {"drop.duration": 0.01})
        with pytest.raises(OutputError, match="open in another program"):
            simulate(sc, stream_to=tmp_path / "results.nc")
    assert (tmp_path / "results.nc").stat().st_size == size and _tag(tmp_path) == ("old", "old")


def test_a_second_writer_and_an_unwritable_target_are_refused(tmp_path):
    lock = ("import fcntl, os, sys, time; fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT); "
            "fcntl.flock(fd, fcntl.LOCK_EX); os.write(fd, b'4242'); print('held', flush=True); time.sleep(60)")
    with _held_by_another_process(lock, tmp_path / ".rotordrop.lock", "held"):
        res = runner.invoke(app, ["run", "Pang2023-centric", "--out", str(tmp_path), *SHORT])
        _one_line_error(res, "another rotordrop process", "4242")
    (tmp_path / "a_file").write_text("x")
    res = runner.invoke(app, ["run", "Pang2023-centric", "--out", str(tmp_path / "a_file" / "run"), *SHORT])
    _one_line_error(res, "is a file, so no directory can be made below it")


def test_a_run_and_a_study_never_share_a_directory(tmp_path):
    """A run into a study's directory, or a study into a run's, would leave neither a set:
    both are refused before anything runs, and the directory keeps what it had."""
    from rotordrop.studies import run_study
    from rotordrop.testing import FakeRunner

    study_file = tmp_path / "s.toml"
    study_file.write_text('[study]\nname = "s"\nbase = "Pang2023"\nmode = "zip"\n'
                          '[[axis]]\npath = "rotor.mass"\nvalues = ["40 kg", "50 kg"]\n')
    study = run_study(study_file, tmp_path / "study", executor="serial", progress=False,
                      runner=FakeRunner())
    before = _snapshot(study)
    res = runner.invoke(app, ["run", "Pang2023-centric", "--out", str(study), *SHORT])
    _one_line_error(res, "holds a study (cases.jsonl", "choose another --out")
    with pytest.raises(OutputError, match="holds a study"):
        _result("x").save(study)
    assert _snapshot(study) == before

    run = tmp_path / "run"
    _result("mine").save(run, figures=False)
    before = _snapshot(run)
    res = runner.invoke(app, ["sweep", str(study_file), "--out", str(run), "--executor", "serial"])
    _one_line_error(res, "holds a run's results (results.nc, summary.json)")
    res = runner.invoke(app, ["assess", "Pang2023-centric", "--samples", "2", "--out", str(run)])
    _one_line_error(res, "holds a run's results")
    assert _snapshot(run) == before


# ------------------------------------------------------------------ streamed runs


_STREAM = """
import sys
import rotordrop.simulate as sim
sim._NetCDFStream.FLUSH_SECONDS = 0.05
sync = sim._NetCDFStream._sync
def announce(self):
    sync(self)
    print(self.n, flush=True)
sim._NetCDFStream._sync = announce
sim.simulate("Pang2023-coastdown", overrides={"drop.duration": 20}, stream_to=sys.argv[1])
"""


def test_a_killed_stream_leaves_a_readable_file_marked_incomplete(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", _STREAM, str(tmp_path / "results.nc")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        written = [int(proc.stdout.readline()) for _ in range(4)]  # creation + 3 blocks
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert written[-1] > written[1] > 0, proc.stderr.read()
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as ds:
        assert ds.attrs["complete"] == 0 and "solver_status" not in ds.attrs
        assert ds.sizes["time"] >= written[-1]
        assert np.isfinite(ds["rotor_speed"].values).all()
        s = summarize_run(ds)
    assert s["ok"] is False and s["complete"] is False and "incomplete" in s["solver_message"]
    assert s["metrics_valid_until_s"] > 0 and s["peak_axial_force_N"] > 0
    text = write_report(tmp_path).read_text(encoding="utf-8")
    assert "INCOMPLETE RUN" in text and "no summary.json" in text


def test_a_finished_stream_is_complete(tmp_path):
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.01, "solver.stream": True})
    r = simulate(sc, stream_to=tmp_path / "results.nc")
    assert r.dataset.attrs["complete"] == 1 and r.summary["ok"] is True
    assert r.summary["solver_status"] == 0


def test_a_full_disk_mid_stream_stops_with_a_readable_file(tmp_path, monkeypatch):
    import rotordrop.simulate as sim

    monkeypatch.setattr(sim._NetCDFStream, "FLUSH_SAMPLES", 20)
    calls = {"n": 0}

    def fills_up(directory, needed):
        calls["n"] += 1
        if calls["n"] > 1:  # the first block passes, then the disk is full
            raise OutputError(directory, "not enough free space: injected")

    monkeypatch.setattr(sim, "check_free_space", fills_up)
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.01, "solver.output_rate": "10 kHz"})
    with pytest.raises(OutputError, match="injected"):
        simulate(sc, stream_to=tmp_path / "results.nc")
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as ds:
        assert ds.attrs["complete"] == 0 and 0 < ds.sizes["time"] < 101


# ------------------------------------------------------------------ failed runs say so


def test_a_failed_run_says_so_and_keeps_its_partial_results(tmp_path):
    res = runner.invoke(app, ["run", "Pang2023-centric", "--set", "solver.max_steps=100",
                              "--out", str(tmp_path), "--no-progress"])
    assert res.exit_code == 1, res.output
    assert "RUN FAILED" in res.output and "solver failed" in res.output
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["ok"] is False and s["solver_status"] == 3 and "too many steps" in s["solver_message"]
    assert 0 < s["metrics_valid_until_s"] < 0.01 and s["settled_axial_force_N"] is None
    assert "settled_axial_force_N" in s["metrics_omitted"]
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as ds:
        assert ds.attrs["solver_status"] == 3 and ds.sizes["time"] > 1
    assert "RUN FAILED" in write_report(tmp_path).read_text(encoding="utf-8")


def test_an_ok_run_summary_carries_its_status(tmp_path):
    res = runner.invoke(app, ["run", "Pang2023-centric", "--out", str(tmp_path), *SHORT])
    assert res.exit_code == 0, res.output
    s = json.loads((tmp_path / "summary.json").read_text())
    assert list(s)[:4] == ["ok", "solver_status", "solver_message", "complete"]
    assert s["ok"] is True and s["solver_status"] == 0 and s["metrics_scope"] == "whole run"


def test_garbage_after_a_blow_up_stays_out_of_the_metrics():
    # stopped at 17 ms: past the first impact's peak (8.1 ms), so the clean metrics hold it
    sc = load_scenario("Pang2023-centric", {"solver.max_steps": 1200, "drop.duration": 0.05})
    with pytest.raises(SolverError) as exc:
        simulate(sc)
    ds = exc.value.partial.dataset.load()
    clean = summarize_run(ds)
    n = ds.sizes["time"]
    bad = ds.copy(deep=True)
    for name, value in (("rotor_speed", 6.5e66), ("energy_kinetic", 1e135), ("energy_residual", 1e135)):
        bad[name].values[n - 3:] = value
    bad["axial_force"].values[n - 3:] = 1e70
    s = summarize_run(bad)
    assert s["ok"] is False
    assert s["metrics_valid_until_s"] == pytest.approx(float(ds.time[n - 4]))
    assert s["rotor_speed_end_rad_s"] < 1.1 * sc.drop.speed
    assert s["peak_axial_force_N"] == clean["peak_axial_force_N"] < 1e5


@pytest.mark.parametrize("duration", [0.05, 0.035])
def test_the_last_sample_is_not_dropped(duration):
    """Ten 5 ms chunks sum to 0.049999999999999996 s: the loop ended there and lost t = 0.05."""
    from rotordrop.solve.integrate import integrate, output_times
    from rotordrop.solve.model import build_model

    sc = load_scenario("Pang2023-centric", {"drop.duration": duration})
    run = integrate(build_model(sc))
    np.testing.assert_array_equal(run.t, output_times(duration, sc.solver.output_rate))


@pytest.mark.parametrize("duration, rate", [(0.05, 1e4), (0.035, 1e4), (367.9823, 1e3), (2.0, 3e3), (1e-6, 1e4)])
def test_output_times_made_a_slice_at_a_time_equal_the_array(duration, rate):
    """The integration's output grid is not held as an array (a day at 1 kHz: 0.7 GB): its
    slices, items, length and searchsorted equal those of the whole array."""
    from rotordrop.solve.integrate import OutputTimes

    grid = OutputTimes(duration, rate)
    n = int(np.floor(duration * rate + 1e-9))
    t = np.arange(n + 1) / rate
    t = np.append(t, duration) if t[-1] < duration * (1 - 1e-12) else t
    np.testing.assert_array_equal(np.asarray(grid), t)
    assert len(grid) == t.size and grid[-1] == t[-1] and grid[0] == 0.0
    np.testing.assert_array_equal(grid[2:7], t[2:7])
    probes = np.concatenate([t, np.nextafter(t, np.inf), np.nextafter(t, -np.inf), [-1.0, duration + 1]])
    for q in probes:
        for side in ("left", "right"):
            assert grid.searchsorted(q, side) == np.searchsorted(t, q, side), (q, side)


def test_a_results_nc_this_process_still_reads_is_replaced(tmp_path):
    """An earlier streamed Result's lazy dataset holds its file: a new stream replaces it, and
    the old dataset keeps its data."""
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.004})
    first = simulate(sc, stream_to=tmp_path / "results.nc")
    n = first.dataset.sizes["time"]
    second = simulate(load_scenario("Pang2023-centric", {"drop.duration": 0.008}),
                      stream_to=tmp_path / "results.nc")
    assert second.dataset.sizes["time"] > n
    assert first.dataset["rotor_z"].values.size == n


def test_a_real_runs_dataset_matches_the_output_registry():
    from rotordrop.output_registry import OUTPUTS

    ds = simulate("Pang2023", overrides={"drop.duration": 0.003, "solver.store_ball_loads": True}).dataset
    assert set(ds.data_vars) == {o.name for o in OUTPUTS}  # the verdict's included
    for o in OUTPUTS:
        v = ds[o.name]
        assert v.dims == o.dims, o.name
        assert (v.attrs["units"], v.attrs["long_name"]) == (o.units, o.long_name), o.name
