"""Input files, output paths and the dask scheduler: each failure one line (CLI exit 2)."""

import os
import socket
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from rotordrop.cli import app
from rotordrop.errors import InputError
from rotordrop.inputfiles import check_output_dir
from rotordrop.scenario import load_scenario
from rotordrop.studies import load_study
from rotordrop.studies.scheduler import check_scheduler

runner = CliRunner()


def _one_error_line(res, *words):
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    for w in words:
        assert w in lines[0], lines[0]


# ---------------------------------------------------------------- scenario and study files

@pytest.mark.parametrize("raw", [b"\xff\xfe[rotor]\n", 'name = "café"\n'.encode("latin-1"), b"\x00\x01\x02\x9c"])
def test_non_utf8_scenario_and_study_files(tmp_path, raw):
    path = tmp_path / "bad.toml"
    path.write_bytes(raw)
    with pytest.raises(InputError, match="UTF-8"):
        load_scenario(path)
    with pytest.raises(InputError, match="UTF-8"):
        load_study(path)
    _one_error_line(runner.invoke(app, ["show", str(path)]), "scenario", "UTF-8")
    _one_error_line(runner.invoke(app, ["sweep", str(path), "--executor", "serial"]), "study", "UTF-8")


def test_base_chain_that_loops(tmp_path):
    (tmp_path / "a.toml").write_text('base = "b.toml"\n[rotor]\nmass = "40 kg"\n')
    (tmp_path / "b.toml").write_text('base = "a.toml"\n')
    (tmp_path / "self.toml").write_text('base = "self.toml"\n')
    with pytest.raises(InputError, match=r"loops \(a.toml -> b.toml -> a.toml\)"):
        load_scenario(tmp_path / "a.toml")
    with pytest.raises(InputError, match="loops"):
        load_scenario(tmp_path / "self.toml")
    _one_error_line(runner.invoke(app, ["show", str(tmp_path / "a.toml")]), "loops")


def test_base_resolves_relative_to_the_file_that_names_it(tmp_path, monkeypatch):
    sub = tmp_path / "machines" / "m1"
    sub.mkdir(parents=True)
    (tmp_path / "machines" / "common.toml").write_text('base = "Pang2023"\n[rotor]\nmass = "50 kg"\n')
    (sub / "m1.toml").write_text('base = "../common.toml"\nname = "m1"\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    sc = load_scenario(sub / "m1.toml")
    assert sc.name == "m1" and sc.rotor.mass == 50.0 and sc.drop.speed > 0
    (sub / "lost.toml").write_text('base = "nowhere.toml"\n')
    with pytest.raises(InputError, match="looked for") as exc:
        load_scenario(sub / "lost.toml")
    assert exc.value.field == "base (in lost.toml)"


@pytest.mark.parametrize("text", ["", "# only a comment\n", "\n\n"])
def test_empty_scenario_file_is_an_error(tmp_path, text):
    path = tmp_path / "empty.toml"
    path.write_text(text)
    with pytest.raises(InputError, match="sets nothing"):
        load_scenario(path)


def test_directory_and_bad_toml_and_bad_base(tmp_path):
    with pytest.raises(InputError, match="not a directory"):
        load_scenario(tmp_path)
    (tmp_path / "x.toml").write_text("rotor = = 3\n")
    with pytest.raises(InputError, match=r"not valid TOML: .*\(at line 1, column 9\); in `rotor = = 3`$"):
        load_scenario(tmp_path / "x.toml")
    (tmp_path / "u.toml").write_text('base = "Pang2023"\n[rotor]\nmass = 60 kg\n')
    with pytest.raises(InputError, match='in `mass = 60 kg`: a value with a unit is a quoted string'):
        load_scenario(tmp_path / "u.toml")
    (tmp_path / "v.toml").write_text('[study]\nname = "v"\nbase = "Pang2023"\n[[axis]]\npath = "rotor.mass"\n'
                                     'values = ["40 kg", 50 kg]\n')
    with pytest.raises(InputError, match=r'in `values = \["40 kg", 50 kg\]`: a value with a unit is a quoted'):
        load_study(tmp_path / "v.toml")
    (tmp_path / "w.toml").write_text('base = "Pang2023"\n[rotor]\nmass = 60\nmass = 4\n')
    with pytest.raises(InputError, match=r"in `mass = 4`$"):  # no unit hint where none is wanted
        load_scenario(tmp_path / "w.toml")
    (tmp_path / "y.toml").write_text("base = 5\n")
    with pytest.raises(InputError, match="a preset name or a scenario file path"):
        load_scenario(tmp_path / "y.toml")


# ---------------------------------------------------------------- --out

def test_out_at_an_existing_file_fails_before_the_run(tmp_path):
    target = tmp_path / "file"
    target.write_text("keep me")
    res = runner.invoke(app, ["run", "--out", str(target), "--no-figures"])
    _one_error_line(res, "--out", "an existing file")
    assert target.read_text() == "keep me"
    with pytest.raises(InputError, match="is a file"):
        check_output_dir(target / "below")


def test_out_in_a_read_only_directory_fails_before_the_run(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("this user can write into read-only directories (root)")
        res = runner.invoke(app, ["run", "--out", str(ro / "out"), "--no-figures"])
        _one_error_line(res, "--out", "writable")
    finally:
        ro.chmod(0o755)


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_out_on_a_filesystem_that_takes_no_files():
    res = runner.invoke(app, ["run", "--out", "/proc/rotordrop-out", "--no-figures"])
    _one_error_line(res, "--out", "writable")


def test_out_checks_create_nothing(tmp_path):
    target = tmp_path / "a" / "b"
    assert check_output_dir(target) == target
    assert not (tmp_path / "a").exists()


# ---------------------------------------------------------------- dask scheduler

@pytest.mark.parametrize("address, words", [
    ("tcp://localhost:notaport", "tcp://host:8786"),
    ("::1", "brackets"),
    ("foo://bar", "known protocols"),
    ("tcp://:8786", "a host and a port"),
    ("tcp://host:99999", "a host and a port"),
])
def test_malformed_scheduler_address(address, words):
    with pytest.raises(InputError, match=words):
        check_scheduler(address)


def test_unreachable_scheduler_fails_within_the_timeout():
    with socket.socket() as s:  # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(InputError, match="cannot reach"):
        check_scheduler(f"tcp://127.0.0.1:{port}", timeout=1.0)


def test_a_silent_listener_is_no_scheduler():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        with pytest.raises(InputError, match="no dask scheduler answered within 0.5 s"):
            check_scheduler(f"tcp://127.0.0.1:{s.getsockname()[1]}", timeout=0.5)


def test_sweep_with_a_bad_scheduler_is_one_line(tmp_path):
    study = tmp_path / "s.toml"
    study.write_text('[study]\nname = "s"\n[[axis]]\npath = "rotor.mass"\nvalues = ["45 kg"]\n')
    res = runner.invoke(app, ["sweep", str(study), "--out", str(tmp_path / "o"), "--executor", "dask",
                              "--scheduler", "tcp://localhost:notaport"])
    _one_error_line(res, "scheduler")
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- the real command line

@pytest.mark.parametrize("args, words", [
    (["show", "--set", "drop.speed=20 000 rpm"], ("drop.speed", "second number")),
    (["run", "--set", "rotor.mass=45 55 kg", "--no-figures"], ("rotor.mass", "second number")),
])
def test_subprocess_exit_2_and_one_line_on_stderr(args, words, tmp_path):
    res = subprocess.run([sys.executable, "-m", "rotordrop.cli", *args], capture_output=True, text=True,
                         cwd=tmp_path, timeout=120, check=False)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    assert all(w in lines[0] for w in words) and "Traceback" not in res.stderr


# ---------------------------------------------------------------- a run that cannot finish

def test_a_run_that_cannot_finish_says_so_early(monkeypatch):
    from rotordrop.errors import SolverError
    from rotordrop.simulate import simulate
    from rotordrop.solve import integrate

    monkeypatch.setattr(integrate, "WATCH_MIN", 1000)
    monkeypatch.setattr(integrate, "WATCH_STEPS", 500)
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.05, "solver.max_step": 1e-7,
                                            "solver.max_steps": 40_000})
    with pytest.raises(SolverError, match="cannot finish within solver.max_steps") as exc:
        simulate(sc)
    ds = exc.value.partial.dataset
    assert ds.attrs["solver_steps"] < 2000 and ds.attrs["solver_status"] == integrate.STATUS_NO_PROGRESS
    assert "needs about" in ds.attrs["solver_message"] and ds.time.size > 1
