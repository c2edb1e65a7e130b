"""Running a whole study: validate, skip what is finished, execute, record, report progress."""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from pathlib import Path

from ..errors import InputError
from .executors import Task, check_options, execute
from .runner import atomic_write_text, run_case
from .scheduler import check_scheduler
from .spec import Study, load_study
from .storage import StudyStore

__all__ = ["default_out_dir", "execute_study", "run_study", "validate_study"]

_MAX_PROBES = 64
_DATASET_EVERY_S = 1.0  # rewrite study.nc at most this often (cases.jsonl is written every case)


def _probe_cases(study: Study) -> list[tuple[str, dict]]:
    """The first case, then every value of every axis once: enough to meet every key and value.
    Each probe comes with the words that say where it came from, for an error message."""
    if not study.cases:
        return []
    first = study.cases[0]
    probes = [("case 1", first.overrides)]
    seen = {tuple(sorted((k, str(v)) for k, v in first.overrides.items()))}
    for a in study.axes:
        for i, v in enumerate(a.values):
            ov = dict(first.overrides)
            ov[a.path] = v
            key = tuple(sorted((k, str(x)) for k, x in ov.items()))
            if key not in seen:
                seen.add(key)
                probes.append((_origin(study, a.path, i, len(a.values)), ov))
            if len(probes) >= _MAX_PROBES:
                return probes
    return probes


def _origin(study: Study, path: str, i: int, n: int) -> str:
    if study.mode == "random":
        return (f"sample {i + 1} of {n} drawn by [[random]] {path}; every draw must be in range: "
                "narrow the distribution, or take one that stays in it (uniform, lognormal)")
    return f"value {i + 1} of {n} of [[axis]] {path}"


def validate_study(study: Study) -> str | None:
    """Load the scenario of the first case (and of every axis value) before anything runs.

    Raises InputError at once on an unknown path or a bad value, naming the study file and the
    case or axis value it came from. Returns the resolved base scenario as TOML text (None if it
    cannot be rendered), or None, doing nothing, if the scenario layer is not importable.
    """
    try:
        from ..scenario import load_scenario
    except ImportError:
        return None
    where = f"{study.source_path.name}: " if study.source_path is not None else ""
    for origin, ov in _probe_cases(study):
        try:
            load_scenario(study.base, ov)
        except InputError as e:
            raise InputError(f"{where}{e.field}", e.value, f"{e.allowed} ({origin})") from None
    try:
        sc = load_scenario(study.base)
        return sc.to_toml() if hasattr(sc, "to_toml") else None
    except Exception:  # noqa: BLE001 - a nicety, never a reason to stop
        return None


class _Progress:
    """A rich progress bar (cases done, failed, time left), or nothing."""

    def __init__(self, enabled: bool, title: str, total: int, done: int, failed: int):
        self.enabled = enabled
        self.failed = failed
        if not enabled:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.table import Column

        def whole():  # a column never cut: the bar alone gives way to a long study name
            return Column(no_wrap=True)

        self.bar = Progress(
            TextColumn("[bold]{task.description}", table_column=Column(no_wrap=True, overflow="ellipsis")),
            BarColumn(bar_width=None, table_column=Column(ratio=1)),
            MofNCompleteColumn(table_column=whole()),
            TextColumn("[red]{task.fields[failed]} failed", table_column=whole()),
            TextColumn("•", table_column=whole()),
            TimeElapsedColumn(table_column=whole()),
            TextColumn("elapsed •", table_column=whole()),
            TimeRemainingColumn(table_column=whole()),
            TextColumn("left", table_column=whole()),
            transient=False, expand=True)
        self.task = self.bar.add_task(title, total=total, completed=done, failed=failed)

    def __enter__(self):
        if self.enabled:
            self.bar.start()
        return self

    def advance(self, ok: bool):
        if not ok:
            self.failed += 1
        if self.enabled:
            self.bar.update(self.task, advance=1, failed=self.failed)

    def __exit__(self, *exc):
        if self.enabled:
            self.bar.stop()


def _record(out: dict, store: StudyStore) -> dict:
    """The cases.jsonl line of one executor outcome."""
    case_dir = out.get("case_dir")
    record = {
        "index": out["index"],
        "overrides": out["overrides"],
        "status": out["status"],
        "metrics": out.get("metrics"),
        "error": out.get("error"),
        "traceback": out.get("traceback"),
        "wall_time_s": out.get("wall_time_s"),
        "pid": out.get("pid"),
        "case_dir": str(Path(case_dir).relative_to(store.dir)) if case_dir else None,
        "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    if out.get("partial_metrics") is not None:
        record["partial_metrics"] = out["partial_metrics"]
    if out.get("lost"):
        record["lost"] = True
    return record


def execute_study(study: Study, out_dir, *, executor: str = "processes", scheduler: str | None = None,
                  resume: bool = False, workers: int | None = None, progress: bool = True,
                  runner: Callable | None = None, validate: bool | None = None,
                  retry_failed: bool = False) -> Path:
    """Run an expanded Study into `out_dir` (see run_study)."""
    check_options(executor, workers, scheduler)  # before anything is written or shown
    if executor == "dask" and scheduler:
        check_scheduler(scheduler)
    runner = run_case if runner is None else runner
    store = StudyStore(default_out_dir(study) if out_dir is None else out_dir, study)
    if validate is None:  # fake runners need no scenario; the real ones get checked up front
        validate = bool(getattr(runner, "uses_scenario", False))
    base_toml = validate_study(study) if validate else None
    with store.locked():
        _execute(study, store, base_toml, runner, {
            "executor": executor, "scheduler": scheduler, "resume": resume, "workers": workers,
            "progress": progress, "retry_failed": retry_failed})
    return store.dir


def default_out_dir(study: Study) -> Path:
    """runs/<study name>, the name made safe as one directory name."""
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", study.name).strip("._") or "study"
    return Path("runs") / safe


def _execute(study: Study, store: StudyStore, base_toml, runner: Callable, opt: dict) -> None:
    """The locked part of execute_study: prepare, run what is not finished, record."""
    records = store.prepare(opt["resume"])
    if base_toml:
        atomic_write_text(store.dir / "base_scenario.toml", base_toml)
    finished = {i for i, r in records.items()
                if r.get("status") == "ok"
                or (r.get("status") == "failed" and not opt["retry_failed"] and not r.get("lost"))}
    tasks = [Task(c.index, study.base, dict(c.overrides),
                  str(store.case_dir(c.index)) if study.keeps(c) else None)
             for c in study.cases if c.index not in finished]
    n_failed = sum(1 for i in finished if records[i].get("status") == "failed")
    store.write_dataset(records)
    last_write = time.monotonic()
    with _Progress(opt["progress"], study.name, len(study.cases), len(finished), n_failed) as bar:
        try:
            for out in execute(tasks, runner, opt["executor"], workers=opt["workers"],
                               scheduler=opt["scheduler"]):
                record = _record(out, store)
                store.append(record)
                records[record["index"]] = record
                bar.advance(record["status"] == "ok")
                if time.monotonic() - last_write >= _DATASET_EVERY_S:
                    store.write_dataset(records)
                    last_write = time.monotonic()
        finally:  # interrupted or not, study.nc shows every recorded case
            store.write_dataset(records)
    _draw_design_map(store, study, records)


def _draw_design_map(store: StudyStore, study: Study, records: dict) -> None:
    """figures/design_map.png of a grid study (docs/assessment.md §3.4); a figure that cannot be
    drawn is a warning, never a lost study."""
    import warnings

    from .figures import DESIGN_MAP, design_map
    from .storage import build_dataset

    if study.mode != "grid":
        return
    try:
        design_map(build_dataset(study, records), store.dir / "figures" / DESIGN_MAP)
    except Exception as exc:  # noqa: BLE001 - the cases matter more than the picture
        warnings.warn(f"{store.dir}: design map not drawn ({type(exc).__name__}: {exc})",
                      RuntimeWarning, stacklevel=3)


def run_study(study_path, out_dir=None, executor: str = "processes", scheduler: str | None = None,
              resume: bool = False, workers: int | None = None, progress: bool = True, *,
              runner: Callable | None = None, validate: bool | None = None,
              retry_failed: bool = False) -> Path:
    """Run the study file `study_path` into the directory `out_dir` (None: runs/<study name>);
    returns that directory. One process at a time writes a study directory: a second one is
    refused with an InputError.

    executor: ``serial`` | ``processes`` (all cores, or `workers`) | ``dask`` (a local
    cluster, or the scheduler at `scheduler`). resume: keep every finished case of `out_dir`
    and run the rest (failed cases count as finished unless `retry_failed`). runner: the
    per-case function (default `run_case`). validate: load the scenario of the first case (and
    of every axis value) before launching — default: for runners that use the scenario
    (`run_case` and the paper's runner; any runner with ``uses_scenario = True``).
    """
    study = study_path if isinstance(study_path, Study) else load_study(study_path)
    return execute_study(study, out_dir, executor=executor, scheduler=scheduler, resume=resume,
                         workers=workers, progress=progress, runner=runner, validate=validate,
                         retry_failed=retry_failed)
