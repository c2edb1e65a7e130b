"""Command line: `rotordrop run | presets | show | fields | bearing | bearings | sweep | assess | verify | paper | report`."""

from __future__ import annotations

import functools
import gc
import inspect
import os
import sys
from contextlib import contextmanager
from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from .errors import InputError, SolverError

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="rotordrop: rotor drops onto touchdown bearings of AMB machines.")
console = Console()
err_console = Console(stderr=True)


def wide_console() -> Console:
    """The console for a table wider than 80 columns: the terminal's own, or in a pipe or a log
    160 columns, so that rows are not wrapped and numbers not cut to an ellipsis."""
    return console if console.is_terminal else Console(width=160)


DEFAULT_PRESET = "Pang2023"


# the options that several commands take, defined once so that they read alike everywhere
def _out_option(default: Path | None, what: str):
    return typer.Option(default, "--out", "-o", help=what)


def _progress_option(what: str = "show a progress bar (on a terminal)"):
    return typer.Option(True, "--progress/--no-progress", help=what)


def _workers_option():
    return typer.Option(None, "--workers", help="processes (default: all cores)")


def _executor_option():
    return typer.Option("processes", "--executor", help="serial | processes | dask")


def _scheduler_option():
    return typer.Option(None, "--scheduler", help="address of a running dask scheduler")


#: set by `main` (the console script): this process is the command's own and ends with it
_OWN_PROCESS = False


@contextmanager
def _loading():
    """Around a command's imports: Python's cyclic garbage collector held off while the modules
    load (they create ~200k long-lived objects, and the collections that allocation triggers
    walk them again and again), then, in the console script's own process, those objects
    frozen out of every later collection (`gc.freeze`), the one at exit included: ~0.3-0.6 s of
    a run's start-up and shutdown. The collector runs as usual afterwards: a long run or a
    study's cases are collected as ever. Called in-process (tests, an API user) nothing is
    frozen: the caller's objects stay collectable."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if _OWN_PROCESS:
            gc.freeze()
        if enabled:
            gc.enable()


#: the Python arguments the commands' options set, named in an error as the user typed them
OPTION_OF = {"executor": "--executor", "workers": "--workers", "scheduler": "--scheduler",
             "out_dir": "--out", "axial_N": "--axial", "radial_N": "--radial", "arrangement": "--pair"}


def _user_errors(fn):
    """Bad input: one clear line and exit status 2, no traceback."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except InputError as exc:
            if exc.field in OPTION_OF:
                exc = InputError(OPTION_OF[exc.field], exc.value, exc.allowed)
            # one line: no markup read into the message ("[study.set]"), no wrapping
            line = " ".join(str(exc).splitlines())
            err_console.print(f"[bold red]error:[/] {escape(line)}", highlight=False, soft_wrap=True)
            raise typer.Exit(2) from None

    return wrapper


def _checked_scenario(scenario: str, sets: list[str] | None):
    """The scenario with every check a run makes before it integrates (the model is built)."""
    from .scenario import load_scenario
    from .solve.model import build_model

    sc = load_scenario(scenario, _overrides(sets))
    build_model(sc)
    return sc


def _overrides(sets: list[str] | None) -> dict:
    """The --set options as overrides; a field set twice is an error, not the last one silently."""
    from .scenario import parse_override

    out, given = {}, {}
    for text in sets or []:
        path, value = parse_override(text)
        if path in out:
            raise InputError("--set", path, f"given twice ({given[path]!r} and {text!r}); set each field once")
        out[path], given[path] = value, text
    return out


def _version(value: bool):
    if value:
        from . import __version__

        typer.echo(f"rotordrop {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="print the version and exit"),
):
    """rotordrop: rotor drops onto touchdown bearings of AMB machines."""


def _summary_tables(summary: dict, title: str) -> list[Table]:
    """The rotor's metrics and both bearings' side by side, in engineering units (display.py)."""
    from .analysis.metrics import BEARINGS
    from .display import bearing_rows, rotor_rows

    rotor = Table(title=escape(title))
    bearings = Table(title="per bearing")
    for table, columns, rows in ((rotor, ("value",), rotor_rows(summary)),
                                 (bearings, BEARINGS, bearing_rows(summary))):
        table.add_column("metric", no_wrap=True)  # a wrapped label reads like two rows
        for c in columns:
            table.add_column(c, justify="right")
        table.add_column("unit")
        for row in rows:
            table.add_row(row.label, *row.values, row.unit)
    return [rotor, bearings]


def print_summary(summary: dict, title: str) -> None:
    """The summary tables and a warning line per flag (the verdict line is printed last, by the
    command)."""
    from .display import warnings

    for table in _summary_tables(summary, title):
        console.print(table)
    for line in warnings(summary):
        console.print(f"[bold yellow]warning:[/] {escape(line)}", highlight=False)


@app.command()
@_user_errors
def run(
    scenario: str = typer.Argument(DEFAULT_PRESET, help="preset name or scenario TOML file"),
    set_: list[str] | None = typer.Option(None, "--set", help="override a field: path=value, e.g. rotor.mass='50 kg' (repeatable; `rotordrop fields` lists them)"),
    out: Path = _out_option(Path("runs/latest"), "output directory"),
    figures: bool = typer.Option(True, "--figures/--no-figures", help="write PNG figures"),
    progress: bool = _progress_option(),
    check: bool = typer.Option(False, "--check", help="exit with 3 when the verdict is FAIL (docs/assessment.md §3)"),
):
    """Simulate one drop and write results.nc, summary.json and figures; the last line is the
    verdict against the scenario's \\[limits], PASS or FAIL (docs/assessment.md).

    Exit status: 0 the run finished (whatever the verdict, unless --check); 1 the integration
    failed (its partial results and a summary with ok = false are written); 2 bad input or an
    output that cannot be written (checked before the integration: unwritable, locked, busy or
    too full); 3 with --check, the run finished and its verdict is FAIL; 130 interrupted by
    Ctrl-C (its partial results are written, as a failed run's)."""
    with _loading():
        from .display import title
        from .inputfiles import check_output_dir
        from .rundir import RunDir
        from .scenario import load_scenario
        from .simulate import expected_output_bytes
        from .solve.integrate import is_cached

    check_output_dir(out, "--out")
    sc = load_scenario(scenario, _overrides(set_))
    rd = RunDir(out)
    with rd.locked():  # one writer per run directory, from the probe to the last file
        rd.probe(expected_output_bytes(sc, figures))
        console.print(f"[bold]{escape(title(sc.name, sc.overrides))}[/]: {sc.drop.duration:g} s after "
                      f"the AMB failure at {sc.drop.speed * 30 / 3.141592653589793:.0f} r/min")
        if is_cached(sc.solver.method) is False:
            console.print("compiling the model (first run only, about 10 s; not in the wall time)")
        result, failure, code = _simulate_kept(sc, out, progress)
        if result is not None:
            result.save(out, figures=figures)
    if result is not None:
        _print_run(result.summary, title(sc.name, sc.overrides), out, figures)
    if failure is not None:
        head = "" if code == INTERRUPTED else "solver failed: "  # the message says "interrupted"
        err_console.print(f"[bold red]{head}[/]{failure}"
                          + (f"\npartial results written to {out}" if result is not None else ""),
                          highlight=False, soft_wrap=True)
        raise typer.Exit(code)
    if check and not result.summary["assessment"]["passed"]:
        raise typer.Exit(3)


#: exit status of a command stopped by Ctrl-C (128 + SIGINT, as a shell reports it)
INTERRUPTED = 130


@contextmanager
def _resumable(hint: str):
    """Ctrl-C in a study, an ensemble or the paper: one line on what is kept and how to go on,
    exit status INTERRUPTED (the finished cases are already on disk)."""
    try:
        yield
    except KeyboardInterrupt:
        err_console.print(f"[bold red]interrupted:[/] {hint}", highlight=False, soft_wrap=True)
        raise typer.Exit(INTERRUPTED) from None


def _simulate_kept(sc, out: Path, progress: bool):
    """(result, None, 0) or, for a failed or interrupted integration, (its partial result or
    None, the message, the exit status: 1 or INTERRUPTED). A streamed run's file is already on
    disk: interrupted, it is left as a kill leaves it (complete = 0), not saved again."""
    from .errors import Interrupted
    from .simulate import simulate

    stream_to = out / "results.nc" if sc.solver.stream else None
    try:
        return simulate(sc, progress=progress and sys.stderr.isatty(), stream_to=stream_to), None, 0
    except SolverError as exc:
        return exc.partial, str(exc), 1
    except Interrupted as exc:
        if exc.partial is None:  # streamed
            return None, f"{exc.run.message}; {stream_to} holds the samples written so far (complete = 0)", INTERRUPTED
        return exc.partial, exc.run.message, INTERRUPTED


def _print_run(summary: dict, name: str, out: Path, figures: bool) -> None:
    from .display import stopped_label

    title = f"{name} — summary" if summary.get("ok") else f"{name} — {stopped_label(summary)}, metrics of its valid part only"
    print_summary(summary, title)
    console.print(f"results in [bold]{escape(str(out))}[/] (results.nc, summary.json"
                  f"{', figures' if figures else ''})", soft_wrap=True)
    _print_verdict(summary["assessment"])


def _print_verdict(assessment: dict) -> None:
    """The verdict line, last (docs/assessment.md §3)."""
    from .assess.verdict import verdict_line

    line = verdict_line(assessment)
    colour = "green" if assessment["passed"] else "red"
    console.print(f"[bold {colour}]{escape(line)}[/]", highlight=False, soft_wrap=True)


@app.command()
def presets():
    """List the presets."""
    from .scenario import list_presets

    table = Table(title="presets")
    table.add_column("name")
    table.add_column("description")
    for name, desc in list_presets().items():
        table.add_row(name, desc)
    console.print(table)


@app.command()
@_user_errors
def show(
    scenario: str = typer.Argument(DEFAULT_PRESET, help="preset name or scenario TOML file"),
    set_: list[str] | None = typer.Option(None, "--set", help="override a field: path=value"),
):
    """Print the fully resolved scenario (SI units) as TOML, checked exactly as `run` checks it."""
    sc = _checked_scenario(scenario, set_)
    typer.echo("# rotordrop resolved scenario; every number in SI (m, kg, s, N, rad)")
    typer.echo(sc.to_toml())


@app.command()
@_user_errors
def fields(prefix: str = typer.Argument("", help="only the paths that start with this, e.g. upper.contact")):
    """List the scenario fields: dotted path and default, what each means and what it takes (SI
    unit, range)."""
    from rich.padding import Padding

    from .scenario.fields import default_text, leaf_fields, suggest_prefix

    listed = {path: spec for path, spec in leaf_fields().items() if path.startswith(prefix)}
    if not listed:
        hint = suggest_prefix(prefix)
        groups = " | ".join(dict.fromkeys(p.split(".")[0] for p in leaf_fields()))
        raise InputError("prefix", prefix, "no scenario field starts with it"
                         + (f"; did you mean {_one_of(hint)}?" if hint else f"; the fields start with {groups}"))
    console.print("[dim]path = default, then what it means and what it takes (in SI)[/]", highlight=False)
    for path, spec in listed.items():  # a list, not a table: a path is never cut, at any width
        console.print(f"[bold]{path}[/] = {escape(default_text(path))}", highlight=False, soft_wrap=True)
        for line in (spec.description, f"takes {spec.allowed_text()}"):
            console.print(Padding(escape(line), (0, 0, 0, 4), expand=False), highlight=False)


def _one_of(names: list[str], most: int = 8) -> str:
    """"'a', 'b' or 'c'" (at most `most` names, then how many more)."""
    quoted = [repr(n) for n in names[:most]] + ([f"{len(names) - most} more"] if len(names) > most else [])
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def _load(text: str, option: str):
    """A load option: a plain number (N) or a quantity with its unit ("441 N", "2.5 kN")."""
    from .units import to_si

    try:
        return float(text)
    except ValueError:
        return to_si(text, "N", option)


@app.command()
@_user_errors
def bearing(
    name: str = typer.Argument(..., help="catalogue name, e.g. 71913C (`rotordrop bearings` lists them)"),
    axial: str = typer.Option("0", "--axial", help="axial load pushing the inner ring down: N, or with a unit ('441 N', '2 kN')"),
    radial: str = typer.Option("0", "--radial", help="radial load: N, or with a unit ('1.2 kN')"),
    pair: bool = typer.Option(False, "--pair", help="a face-to-face pair instead of one bearing"),
    scenario: str | None = typer.Option(None, "--scenario", help="also the bearings of this scenario's \\[catalogue]"),
):
    """The bearing calculator: ball loads, contact angles, Hertz pressure, stiffness."""
    from .bearings.calculator import calculate, format_table
    from .bearings.catalogue import get_bearing

    result = calculate(get_bearing(name, _own_bearings(scenario)), _load(axial, "--axial"),
                       _load(radial, "--radial"), arrangement="pair" if pair else "single")
    console.print(format_table(result))


def _own_bearings(scenario: str | None) -> dict:
    """The bearings of a scenario's `[catalogue]` (none without one)."""
    if scenario is None:
        return {}
    from .bearings.catalogue import scenario_catalogue
    from .scenario import load_scenario

    return scenario_catalogue(load_scenario(scenario).catalogue)


@app.command()
@_user_errors
def bearings(
    scenario: str | None = typer.Option(None, "--scenario", help="also the bearings of this scenario's \\[catalogue]"),
):
    """List the bearing catalogue: name, bore x outside x width, contact angle, balls, ratings."""
    import math

    from .bearings.catalogue import get_bearing, list_bearings

    table = Table(title="bearing catalogue (docs/bearings.md; sources in catalogue.toml)")
    table.add_column("name", no_wrap=True)
    for col in ("d x D x B [mm]", "angle [°]", "balls", "C_r [kN]", "C_0r [kN]"):
        table.add_column(escape(col), justify="right", no_wrap=True)
    notes = []
    own = _own_bearings(scenario)
    for name in [*list_bearings(), *own]:
        b = get_bearing(name, own)
        table.add_row(name, f"{b.d * 1e3:g} x {b.D * 1e3:g} x {b.B * 1e3:g}", f"{math.degrees(b.alpha0):g}",
                      str(b.Z), f"{b.C_r / 1e3:.3g}", f"{b.C_0r / 1e3:.3g}")
        notes.append(f"[bold]{name}[/]: {escape(b.description)}")
    console.print(table)  # 75 columns: the descriptions below it, a line each, fit any terminal
    for line in notes:
        console.print(line, highlight=False)


#: the metrics of `sweep`'s case table (registry keys, shown in engineering units)
SWEEP_METRICS = {"peak_axial_force_N": "axial peak", "peak_radial_force_upper_N": "radial peak up",
                 "peak_radial_force_lower_N": "radial peak low", "max_hertz_pressure_upper_Pa": "Hertz up",
                 "max_hertz_pressure_lower_Pa": "Hertz low", "whirl_upper": "whirl up"}


#: how many failed or flagged cases `sweep` names under its table (the rest: counted)
CASES_NOTED = 10


def _case_records(directory: Path) -> list[dict]:
    from .studies.storage import CASES_FILE, read_records

    return [r for _, r in sorted(read_records(directory / CASES_FILE).items())]


def _case_flags(record: dict) -> list[str]:
    """A finished case's flags on its numbers (display.number_warnings), as `run` prints them."""
    from .display import number_warnings

    return number_warnings(record.get("metrics") or {}) if record.get("status") == "ok" else []


def _case_table(directory: Path) -> Table:
    """One row per case: what the study varies, its status ("ok, flagged" where a number of it
    is flagged; both named under the table) and the key metrics."""
    from .analysis.metrics import REGISTRY
    from .display import row

    records = _case_records(directory)
    varied = [k for k in dict.fromkeys(k for r in records for k in (r.get("overrides") or {}))
              if len({str((r.get("overrides") or {}).get(k)) for r in records}) > 1]
    table = Table(title=f"{directory.name}: {len(records)} cases (all metrics: study.nc)")
    table.add_column("case", justify="right", min_width=4)
    for k in varied:
        table.add_column(k, no_wrap=True)
    table.add_column("status", min_width=6)
    # one column per metric, each in the one display unit its cases call for
    columns = [row(label, REGISTRY[k].unit, [(r.get("metrics") or {}).get(k) for r in records])
               for k, label in SWEEP_METRICS.items()]
    for c in columns:  # never narrower than its widest value: a number is not cut to "1.…"
        table.add_column(escape(f"{c.label} [{c.unit}]") if c.unit else c.label, justify="right",
                         min_width=max([len(v) for v in c.values] + [0 if c.unit else 8]))
    for i, r in enumerate(records):
        table.add_row(str(r.get("index")), *(str(r["overrides"].get(k)) for k in varied),
                      str(r.get("status")) + (", flagged" if _case_flags(r) else ""),
                      *(c.values[i] for c in columns))
    return table


def _print_case_notes(directory: Path) -> None:
    """Why each failed case failed and each flag of a flagged one, a line each, for the first
    CASES_NOTED cases that have any; then how many more."""
    notes = ((r.get("index"), [f"failed: {r.get('error')}"] if r.get("status") == "failed" else _case_flags(r))
             for r in _case_records(directory))
    noted = [(index, lines) for index, lines in notes if lines]
    for index, lines in noted[:CASES_NOTED]:
        for line in lines:
            console.print(f"[bold yellow]case {index}:[/] {escape(str(line))}", highlight=False)
    if len(noted) > CASES_NOTED:
        console.print(f"[bold yellow]{len(noted) - CASES_NOTED} more cases failed or flagged[/] (their "
                      "errors are in cases.jsonl; what flags a case, penetration_suspect_* and "
                      "energy_residual_relative, is in study.nc)", highlight=False)


@app.command()
@_user_errors
def sweep(
    study: Path = typer.Argument(..., help="study TOML file"),
    out: Path | None = _out_option(None, "study directory (default runs/<study name>)"),
    executor: str = _executor_option(),
    scheduler: str | None = _scheduler_option(),
    resume: bool = typer.Option(False, "--resume", help="continue an interrupted study"),
    workers: int | None = _workers_option(),
    progress: bool = _progress_option("show the cases-done bar (on a terminal)"),
):
    """Run a parameter study (grid, zip or random) and store its metrics case by case."""
    from .inputfiles import check_output_dir
    from .studies import load_study, run_study
    from .studies.run import default_out_dir

    if out is not None:
        check_output_dir(out, "--out")
    spec = load_study(study)
    target = out or default_out_dir(spec)
    with _resumable(f"the finished cases are kept in {target}; `rotordrop sweep {study} --out {target} "
                    "--resume` runs the rest"):
        path = run_study(spec, target, executor=executor, scheduler=scheduler, resume=resume,
                         workers=workers, progress=progress)
    wide_console().print(_case_table(Path(path)))
    _print_case_notes(Path(path))
    console.print(f"study written to [bold]{escape(str(path))}[/] (cases.jsonl, study.nc; "
                  f"`rotordrop report {escape(str(path))}`)", soft_wrap=True)


#: how many of the comparison's numbers `paper` prints (the rest: comparison.md)
PAPER_HEADLINE_ROWS = 8


def _comparison_table(directory: Path) -> Table:
    """The comparison's headline numbers (seed beside ours) and how many trends hold."""
    import json

    cmp = json.loads((directory / "comparison.json").read_text(encoding="utf-8"))
    trends = cmp.get("trends") or []
    held = sum(1 for t in trends if t.get("holds"))
    table = Table(title=f"rotordrop vs the seed paper — {held} of {len(trends)} claimed trends hold"
                        + (" (quick run: not a reproduction)" if cmp.get("quick") else ""))
    for col in ("quantity", "condition", "seed", "ours", "unit", "ours / seed"):
        table.add_column(col, justify="right" if col in ("seed", "ours", "ours / seed") else "left")
    from .units_display import format_number

    for r in cmp["numbers"][:PAPER_HEADLINE_ROWS]:  # in the comparison's own units
        table.add_row(escape(r["quantity"]), escape(r["condition"]),
                      *(format_number(r[k], "", digits=4) for k in ("seed", "ours")), r["unit"],
                      format_number(r["ratio"], "", digits=3))
    return table


@app.command()
@_user_errors
def assess(
    scenario: str = typer.Argument(DEFAULT_PRESET, help="preset name or scenario TOML file"),
    samples: int | None = typer.Option(None, "--samples", help="drops in the ensemble (default uncertainty.samples, 64)"),
    workers: int | None = _workers_option(),
    executor: str = _executor_option(),
    scheduler: str | None = _scheduler_option(),
    out: Path | None = _out_option(None, "ensemble directory (default runs/assess-<scenario name>)"),
    set_: list[str] | None = typer.Option(None, "--set", help="override a field: path=value, e.g. uncertainty.friction_band=0.3"),
    check: bool = typer.Option(False, "--check", help="exit 3 unless the ensemble passes"),
    progress: bool = _progress_option("show the cases-done bar (on a terminal)"),
):
    """Run an ensemble of drops over what nobody controls (\\[uncertainty]: phases, friction) and
    report every check as median, P95 [CI], worst and P(exceed) [CI], with the ensemble verdict.
    Rerunning the same command reuses the finished drops (docs/assessment.md, the spread).

    Exit status: 0 done (any verdict without --check); 2 bad input; 3 with --check, the
    ensemble did not pass (or judged nothing)."""
    from .assess.ensemble import run_ensemble, spread_table, verdict_text
    from .inputfiles import check_output_dir

    if out is not None:
        check_output_dir(out, "--out")
    with _resumable("the finished drops are kept; the same command again reuses them"):
        path, report = run_ensemble(scenario, _overrides(set_), out, samples=samples, executor=executor,
                                    workers=workers, scheduler=scheduler, progress=progress)
    wide_console().print(spread_table(report))
    console.print(verdict_text(report), highlight=False, soft_wrap=True)
    console.print(f"ensemble written to [bold]{escape(str(path))}[/] (ensemble.json, ensemble_cases.csv, "
                  "ensemble_margins.png)", soft_wrap=True)
    if check and not report["passed"]:
        raise typer.Exit(3)


@app.command()
@_user_errors
def verify(
    scenario: str = typer.Argument(DEFAULT_PRESET, help="preset name or scenario TOML file"),
    set_: list[str] | None = typer.Option(None, "--set", help="override a field: path=value, e.g. drop.duration=0.2"),
    workers: int | None = _workers_option(),
    executor: str = _executor_option(),
    json_out: Path | None = typer.Option(None, "--json", help="also write the comparison to this file"),
    check: bool = typer.Option(False, "--check", help="exit 3 when the accuracy claim is missed"),
):
    """Check the solver on your scenario: run it with its own solver settings and with the
    tight references of the validation set (five drops; docs/solver.md §5), and print every
    metric against the reference, the chaotic ones marked *, and whether the accuracy claim
    holds (every non-chaotic metric within 2 %, energy residual <= 1e-3).

    Exit status: 0 done (whatever the outcome, unless --check); 1 a run failed; 2 bad input;
    3 with --check, the claim is missed on this scenario."""
    import json

    from .display import title
    from .fsutil import atomic_write_text
    from .inputfiles import check_output_dir
    from .validation import claim_text, failures
    from .validation import verify as compare_runs

    if json_out is not None:
        check_output_dir(json_out.parent, "--json")
        if json_out.is_dir():
            raise InputError("--json", str(json_out), "a file to write, not a directory")

    def start(sc) -> None:
        console.print(f"[bold]{escape(title(sc.name, sc.overrides))}[/]: the solver as given "
                      f"({sc.solver.method}) against the references, five drops",
                      highlight=False, soft_wrap=True)

    def done(run: str, wall: float) -> None:
        console.print(f"  {run}: done in {wall:.1f} s", highlight=False)

    try:
        result = compare_runs(scenario, _overrides(set_), executor=executor, workers=workers,
                              on_start=start, on_done=done)
    except SolverError as exc:
        err_console.print(f"[bold red]solver failed:[/] {exc}", highlight=False, soft_wrap=True)
        raise typer.Exit(1) from None
    wide_console().print(_verify_table(result))
    if json_out is not None:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(json_out, json.dumps(result, indent=1))
    missed = bool(failures(result))
    console.print(f"[bold {'red' if missed else 'green'}]{escape(claim_text(result))}[/]",
                  highlight=False, soft_wrap=True)
    if check and missed:
        raise typer.Exit(3)


def _verify_table(result: dict) -> Table:
    """`verify`'s comparison as a table: the rows of the validation set's table for one scenario,
    each metric in words and both its values in the one engineering unit `run` shows it in."""
    from .display import row
    from .units_display import metric_label, metric_unit
    from .validation import TABLE_HEAD, table_rows

    table = Table(title=escape(f"{result['scenario']}: the solver as given against the reference"))
    heads = (*TABLE_HEAD[1:4], "unit", *TABLE_HEAD[4:])
    for i, head in enumerate(heads):
        table.add_column(head, justify="left" if i in (0, 3) else "right")
    n = len(result["rows"])
    for i, text in enumerate(table_rows(result)):
        if i < n:  # a metric: its value cells from the display rules, its error cells as given
            r = result["rows"][i]
            key = r["metric"]
            shown = row(metric_label(key), metric_unit(key), (r["fast"], r["reference"]))
            text = [text[0], shown.label, *shown.values, shown.unit, *text[4:]]
        else:
            text = [*text[:4], "", *text[4:]]
        table.add_row(*map(escape, text[1:]))
    return table


@app.command()
@_user_errors
def paper(
    out: Path = _out_option(Path("runs/paper"), "study directory"),
    executor: str = _executor_option(),
    resume: bool = typer.Option(False, "--resume", help="continue an interrupted paper study"),
    quick: bool = typer.Option(False, "--quick", help="a reduced grid (for a quick look)"),
    workers: int | None = _workers_option(),
    progress: bool = _progress_option("show the cases-done bar (on a terminal)"),
):
    """Reproduce the seed paper's study (Tables 2–4 × eccentric angles) and its comparison table."""
    from .inputfiles import check_output_dir
    from .studies import run_paper

    check_output_dir(out, "--out")
    with _resumable(f"the finished cases are kept in {out}; `rotordrop paper --out {out} --resume"
                    f"{' --quick' if quick else ''}` runs the rest"):
        path = Path(run_paper(out, executor=executor, resume=resume, quick=quick, workers=workers,
                              progress=progress))
    console.print(_comparison_table(path))
    console.print(f"paper study written to [bold]{escape(str(path))}[/]: every number and trend in "
                  f"{escape(str(path / 'comparison.md'))}, the figures in {escape(str(path / 'figures'))}",
                  soft_wrap=True)


@app.command()
@_user_errors
def report(directory: Path = typer.Argument(..., help="a run or study directory")):
    """Write an HTML report of a run or a study."""
    from .report.html import write_report

    path = write_report(directory)
    console.print(f"report: [bold]{escape(str(path))}[/]", soft_wrap=True)


def _reflowed_help(typer_app: typer.Typer) -> None:
    """Give each command its docstring with every paragraph on one line (short help: the first).
    In rich mode typer keeps a docstring's line breaks, so `rotordrop --help` and `rotordrop run
    --help` broke sentences mid-line ("the last line is the" / "verdict against ..."). The
    docstrings are prose, paragraphs apart; the console wraps them at its width."""
    for info in typer_app.registered_commands:
        if info.help is None and info.callback.__doc__:
            paragraphs = [" ".join(p.split()) for p in inspect.cleandoc(info.callback.__doc__).split("\n\n")]
            info.help, info.short_help = "\n\n".join(paragraphs), paragraphs[0]


_reflowed_help(app)


#: BLAS thread pools of the console script (a user's own setting wins): rotordrop's matrices
#: are a few dozen rows at most (thermal network, ring rest position), which no second thread
#: speeds up, while numpy's and scipy's OpenBLAS each start a pool at import and keep its
#: threads spinning after a call: ~0.2-0.3 s CPU of a warm run on two cores. A study's worker
#: processes inherit it, where one thread per process is what keeps cores from oversubscribing.
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1"}


def main():  # pragma: no cover - the console script `rotordrop` (pyproject.toml)
    global _OWN_PROCESS
    _OWN_PROCESS = True
    for name, value in BLAS_THREADS.items():  # before numpy loads its BLAS
        os.environ.setdefault(name, value)
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
