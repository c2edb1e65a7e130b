"""Where the cases run: in this process, in a pool of processes, or on a dask cluster.

Every executor takes the same tasks and the same picklable runner and yields one outcome per
case as it finishes (in completion order). A runner's exception never escapes: the case is
reported as failed with its message and a short traceback, and the others go on. A case
whose worker died (killed, out of memory) is reported failed with ``lost = True`` (a resumed
study runs it again); with ``processes`` the other cases go on in a new pool, and the workers
end with the study process, even when it is killed.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

from ..errors import InputError

__all__ = ["Task", "EXECUTORS", "execute", "call_runner"]

EXECUTORS = ("serial", "processes", "dask")
_TRACEBACK_LINES = 12
_PR_SET_PDEATHSIG = 1  # linux/prctl.h
_PARENT_POLL_S = 0.5
_STARTED = None  # in a worker: the queue on which it announces each case it begins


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


def _end_with_parent(parent_pid: int) -> None:
    """Worker initializer: this worker ends when the study process does, even by SIGKILL.

    Linux: the kernel sends SIGKILL when the parent dies (prctl PR_SET_PDEATHSIG). Elsewhere:
    a daemon thread polls the parent pid. Either way, a parent already gone ends it now."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            _watch_parent(parent_pid)
    else:  # pragma: no cover - not Linux
        _watch_parent(parent_pid)
    if os.getppid() != parent_pid:  # the parent died before the line above
        os._exit(1)


def _watch_parent(parent_pid: int) -> None:
    def watch():
        while os.getppid() == parent_pid:
            time.sleep(_PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="rotordrop-parent-watch", daemon=True).start()


def _worker_init(parent_pid: int, started) -> None:
    global _STARTED
    _STARTED = started
    _end_with_parent(parent_pid)


def _call_in_worker(runner: Callable, task: Task) -> dict:
    """call_runner, after telling the parent which case this worker has begun."""
    _STARTED.put(task.index)
    return call_runner(runner, task)


def _lost(task: Task, why: str) -> dict:
    return {"index": task.index, "overrides": task.overrides, "status": "failed", "metrics": None,
            "error": f"worker lost: {why}", "traceback": None, "wall_time_s": None,
            "case_dir": None, "lost": True}


@dataclass
class _Broken:
    """A pool round that ended with a dead worker: what had begun and what had not."""

    reason: str
    started: list
    unstarted: list


def _pool_round(runner, tasks, n, ctx):
    """Run `tasks` on a fresh pool of `n` workers, yielding outcomes; returns None, or _Broken
    if a worker died (the pool then fails every case it had not finished)."""
    started = ctx.SimpleQueue()
    pool = ProcessPoolExecutor(max_workers=max(1, min(n, len(tasks))), mp_context=ctx,
                               initializer=_worker_init, initargs=(os.getpid(), started))
    pending = {pool.submit(_call_in_worker, runner, t): t for t in tasks}
    interrupted, reason, clean = [], "", False
    try:
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                task = pending.pop(fut)
                try:
                    yield fut.result()
                except BrokenProcessPool as exc:
                    interrupted.append(task)
                    reason = reason or f"{type(exc).__name__}: {exc}"
                except Exception as exc:  # noqa: BLE001 - the outcome did not come back (unpicklable)
                    yield _lost(task, f"{type(exc).__name__}: {exc}")
        clean = True
    finally:
        # interrupted (Ctrl-C, the consumer stopped): don't wait for the running cases
        pool.shutdown(wait=clean, cancel_futures=True)
    if not interrupted:
        return None
    begun = set()
    while not started.empty():
        begun.add(started.get())
    return _Broken(reason, [t for t in interrupted if t.index in begun],
                   [t for t in interrupted if t.index not in begun])


def _processes(runner, tasks, workers) -> Iterator[dict]:
    """A pool of processes. A dead worker fails only its own case: the pool is recreated, the
    cases that had not begun run on, and those that were running beside the dead one (the
    pool ended them too) run again on a single worker, so that the case that kills its worker
    is found and recorded lost while the others finish."""
    if not tasks:
        return
    n = workers or os.cpu_count() or 1
    ctx = multiprocessing.get_context("spawn")  # spawn: safe with threads, numba and dask alike
    todo, alone = list(tasks), []
    while todo or alone:
        single = bool(alone)
        batch, todo, alone = (alone, todo, []) if single else (todo, [], alone)
        broken = yield from _pool_round(runner, batch, 1 if single else n, ctx)
        if broken is None:
            continue
        if not broken.started:  # the pool broke before any case began: don't loop for ever
            for t in broken.unstarted:
                yield _lost(t, f"the worker pool broke before the case began ({broken.reason})")
            continue
        if single or len(broken.started) == 1:  # the only case running killed its worker
            for t in broken.started:
                yield _lost(t, f"its worker died while running it ({broken.reason})")
        else:
            alone += broken.started
        if single:
            alone += broken.unstarted
        else:
            todo += broken.unstarted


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


def check_options(executor: str, workers: int | None, scheduler: str | None) -> None:
    """InputError naming the first of the options that cannot run a study."""
    if executor not in EXECUTORS:
        raise InputError("executor", executor, f"one of {', '.join(EXECUTORS)}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise InputError("workers", workers, "a positive integer")
    if scheduler and executor != "dask":
        raise InputError("scheduler", scheduler, "only used with executor = 'dask'")


def execute(tasks: Sequence[Task], runner: Callable, executor: str = "processes", *,
            workers: int | None = None, scheduler: str | None = None) -> Iterator[dict]:
    """Yield the outcome of every task as it finishes."""
    check_options(executor, workers, scheduler)
    tasks = list(tasks)
    if executor == "serial":
        return _serial(runner, tasks)
    if executor == "processes":
        return _processes(runner, tasks, workers)
    return _dask(runner, tasks, workers, scheduler)
