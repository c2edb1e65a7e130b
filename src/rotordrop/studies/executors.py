"""Where the cases run: in this process, in a pool of processes, or on a dask cluster.

Every executor takes the same tasks and the same picklable runner and yields one outcome per
case as it finishes (in completion order). A runner's exception never escapes: the case is
reported as failed with its message and a short traceback, and the others go on. A case
whose worker died (killed, out of memory) is reported failed with ``lost = True``; a resumed
study runs it again.
"""

from __future__ import annotations

import multiprocessing
import os
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass

from ..errors import InputError

__all__ = ["Task", "EXECUTORS", "execute", "call_runner"]

EXECUTORS = ("serial", "processes", "dask")
_TRACEBACK_LINES = 12


@dataclass(frozen=True)
class Task:
    index: int
    base: str
    overrides: dict
    case_dir: str | None


def call_runner(runner: Callable, task: Task) -> dict:
    """Run one case and turn the result or the exception into a plain, picklable outcome."""
    t0 = time.perf_counter()
    out = {"index": task.index, "overrides": task.overrides, "pid": os.getpid(),
           "case_dir": task.case_dir}
    try:
        metrics = runner(task.base, dict(task.overrides), task.case_dir)
        if not isinstance(metrics, dict):
            raise TypeError(f"the runner returned {type(metrics).__name__}, not a dict of metrics")
        out.update(status="ok", metrics=metrics, error=None, traceback=None)
    except BaseException as exc:  # noqa: BLE001 - a case's failure is data, not a crash
        if isinstance(exc, (KeyboardInterrupt, SystemExit)):
            raise
        tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
        lines = "".join(tb).rstrip().splitlines()
        out.update(status="failed", metrics=None, error=f"{type(exc).__name__}: {exc}",
                   traceback="\n".join(lines[-_TRACEBACK_LINES:]))
        partial = getattr(exc, "partial", None)  # SolverError: the run up to the failure
        if partial is not None and isinstance(getattr(partial, "summary", None), dict):
            out["partial_metrics"] = partial.summary
        if not (task.case_dir and os.path.isdir(task.case_dir)):
            out["case_dir"] = None
    else:
        if task.case_dir and not os.path.isdir(task.case_dir):
            out["case_dir"] = None
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def _serial(runner, tasks) -> Iterator[dict]:
    for t in tasks:
        yield call_runner(runner, t)


def _processes(runner, tasks, workers) -> Iterator[dict]:
    if not tasks:
        return
    n = workers or os.cpu_count() or 1
    n = max(1, min(n, len(tasks)))
    ctx = multiprocessing.get_context("spawn")  # spawn: safe with threads, numba and dask alike
    pool = ProcessPoolExecutor(max_workers=n, mp_context=ctx)
    pending = {pool.submit(call_runner, runner, t): t for t in tasks}
    clean = False
    try:
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                task = pending.pop(fut)
                try:
                    out = fut.result()
                except Exception as exc:  # a worker died (killed, out of memory): record, go on
                    out = {"index": task.index, "overrides": task.overrides, "status": "failed",
                           "metrics": None, "error": f"worker lost: {type(exc).__name__}: {exc}",
                           "traceback": None, "wall_time_s": None, "case_dir": None, "lost": True}
                yield out
        clean = True
    finally:
        # interrupted (Ctrl-C, the consumer stopped): don't wait for the running cases
        pool.shutdown(wait=clean, cancel_futures=True)


def _dask(runner, tasks, workers, scheduler) -> Iterator[dict]:
    if not tasks:
        return
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        n = workers or os.cpu_count() or 1
        n = max(1, min(n, len(tasks)))
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = {client.submit(call_runner, runner, t, pure=False, key=f"rotordrop-case-{t.index}-{os.urandom(4).hex()}"): t
                   for t in tasks}
        for fut in as_completed(list(futures)):
            task = futures[fut]
            try:
                yield fut.result()
            except Exception as exc:
                yield {"index": task.index, "overrides": task.overrides, "status": "failed",
                       "metrics": None, "error": f"dask task lost: {type(exc).__name__}: {exc}",
                       "traceback": None, "wall_time_s": None, "case_dir": None, "lost": True}
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def execute(tasks: Sequence[Task], runner: Callable, executor: str = "processes", *,
            workers: int | None = None, scheduler: str | None = None) -> Iterator[dict]:
    """Yield the outcome of every task as it finishes."""
    if executor not in EXECUTORS:
        raise InputError("executor", executor, f"one of {', '.join(EXECUTORS)}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise InputError("workers", workers, "a positive integer")
    if scheduler and executor != "dask":
        raise InputError("scheduler", scheduler, "only used with executor = 'dask'")
    tasks = list(tasks)
    if executor == "serial":
        return _serial(runner, tasks)
    if executor == "processes":
        return _processes(runner, tasks, workers)
    return _dask(runner, tasks, workers, scheduler)
