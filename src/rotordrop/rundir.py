"""A run directory holds one run's files as a set: results.nc, summary.json, the figures (and
report.html once `rotordrop report` wrote it). Never a new results.nc beside an older run's
summary or figures, never a torn file.

How a set is written (`RunDir.staged`):

1. under the directory's lock (``.rotordrop.lock``: one writer at a time, a second one is
   refused with one line), every new file is written into the fresh staging directory
   ``.rotordrop-staging/`` inside the run directory (same filesystem) and fsynced;
2. the commit journal ``.rotordrop-commit.json`` (new files, stale files of the older set) is
   written atomically: the commit point;
3. summary.json goes first: the old one is removed, the stale files are removed, the new files
   are renamed in, summary.json last; then the journal and the staging directory are removed.

A kill before 2 leaves the older set untouched (the staging directory is discarded by the next
writer or report); a kill after 2 is rolled forward by `RunDir.recover`, which every writer and
`rotordrop report` call first. Only rotordrop's own file names (`set_files`) are ever removed:
anything else in the directory is left alone.

A streamed run writes its results.nc in place as it goes (readable up to its last block, attr
``complete = 0`` until it closes): it retires the older set when it starts (`begin_stream`), and
its summary and figures join it through `staged` at the end.
"""

from __future__ import annotations

import json
import os
from contextlib import contextmanager
from pathlib import Path

from .errors import OutputError
from .fsutil import (
    atomic_write_text,
    check_free_space,
    check_not_open,
    check_writable,
    exclusive_lock,
    fsync_dir,
    remove_tree,
)

__all__ = ["REPORT", "RESULTS", "SUMMARY", "RunDir", "set_files"]

RESULTS = "results.nc"
SUMMARY = "summary.json"
REPORT = "report.html"
LOCK_FILE = ".rotordrop.lock"
STAGING = ".rotordrop-staging"
JOURNAL = ".rotordrop-commit.json"


def set_files(directory: Path) -> list[str]:
    """The names of rotordrop's run files present in `directory` (the set a new run replaces)."""
    names = [RESULTS, SUMMARY, REPORT]
    if any(directory.glob("*.png")):
        from .plots.figures import FIGURE_FILES, LONG_RUN_FIGURES

        names += [*FIGURE_FILES, *LONG_RUN_FIGURES]
    return [n for n in names if (directory / n).is_file()]


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class RunDir:
    """The output directory of one run."""

    def __init__(self, path):
        self.path = Path(path)
        self.staging = self.path / STAGING
        self.journal = self.path / JOURNAL

    def locked(self):
        """This process is the directory's only writer for the with-block (re-entrant)."""
        check_writable(self.path)

        def refuse(holder):
            return OutputError(self.path, f"is being written by another rotordrop process (pid "
                                          f"{holder}); wait for it to finish or choose another --out")

        return exclusive_lock(self.path / LOCK_FILE, refuse)

    def probe(self, needed_bytes: int) -> None:
        """Before an integration: writable, not a study's directory, not taken by another writer
        or program, room for about `needed_bytes`. Raises OutputError."""
        self.refuse_a_study()
        with self.locked():
            self.recover()
            check_free_space(self.path, needed_bytes)
            check_not_open(self.path / RESULTS)

    def refuse_a_study(self) -> None:
        """OutputError if the directory holds a study (its cases.jsonl, manifest or study.nc):
        a run's files beside a study's would make neither a set."""
        from .studies.storage import CASES_FILE, DATASET_FILE, MANIFEST_FILE

        held = [n for n in (CASES_FILE, MANIFEST_FILE, DATASET_FILE) if (self.path / n).is_file()]
        if held:
            raise OutputError(self.path, f"holds a study ({', '.join(held)}); a run needs a directory "
                                         "of its own: choose another --out")

    def recover(self) -> None:
        """Finish a commit that a kill interrupted, or discard a set that was never committed."""
        if self.journal.is_file():
            try:
                plan = json.loads(self.journal.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                plan = None
            if plan is not None:
                self._apply(plan)
                return
            self.journal.unlink(missing_ok=True)  # torn journal: written before the commit point
        if self.staging.exists():
            remove_tree(self.staging)

    def recover_now(self) -> None:
        """`recover` under the directory's lock (OutputError if another process holds it)."""
        with self.locked():
            self.recover()

    @contextmanager
    def staged(self, keep=()):
        """Yield a fresh staging directory; when the block ends normally its files become the
        run's set (replacing the older set except the names in `keep`). On an error nothing of
        the new set is committed and the older set stays; an OSError becomes an OutputError."""
        self.refuse_a_study()
        with self.locked():
            self.recover()
            try:
                self.staging.mkdir()
                yield self.staging
                self._commit(keep)
            except OSError as exc:
                raise OutputError(self.path, self._discard(f"writing the run's files failed "
                                                           f"({exc.strerror or exc})")) from exc
            except BaseException:
                self._discard("")
                raise

    def _discard(self, problem: str) -> str:
        """After a failure: drop an uncommitted staging directory; past the commit point leave
        it for `recover` (the next writer or report finishes the commit)."""
        if self.journal.is_file():
            return (f"{problem}; the new files are complete: the next rotordrop run or report "
                    "there finishes moving them in")
        remove_tree(self.staging)
        return f"{problem}; the directory keeps its previous files"

    def begin_stream(self) -> None:
        """A streamed run starts: retire the older set (its results.nc is unlinked, not
        truncated, so a program that has it open keeps reading the old data)."""
        with self.staged():
            pass

    def _commit(self, keep) -> None:
        new = sorted(p.name for p in self.staging.iterdir())
        for name in new:
            _fsync_file(self.staging / name)
        stale = [n for n in set_files(self.path) if n not in new and n not in keep]
        atomic_write_text(self.journal, json.dumps({"new": new, "stale": stale}))
        self._apply({"new": new, "stale": stale})

    def _apply(self, plan: dict) -> None:
        """Carry out a journal (idempotent: a repeat after a kill gives the same end state)."""
        new, stale = list(plan.get("new", [])), list(plan.get("stale", []))
        if (self.staging / SUMMARY).exists() or SUMMARY in stale:
            (self.path / SUMMARY).unlink(missing_ok=True)  # no old summary beside new files
        for name in stale:
            (self.path / name).unlink(missing_ok=True)
        for name in sorted(new, key=lambda n: n == SUMMARY):  # summary.json last
            src = self.staging / name
            if src.exists():
                os.replace(src, self.path / name)
        fsync_dir(self.path)
        self.journal.unlink(missing_ok=True)
        remove_tree(self.staging)
        fsync_dir(self.path)
