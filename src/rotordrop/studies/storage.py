"""A study's directory: the durable record of every finished case and the study dataset.

Layout::

    OUT/study.toml      copy of the study file as given (or as generated for the paper)
    OUT/manifest.json   the expanded cases (index, overrides, grid position), base, dims
    OUT/base_scenario.toml  the fully resolved base scenario (when the scenario layer is there)
    OUT/cases.jsonl     one JSON line per finished case, appended + fsynced: the source of truth
    OUT/study.nc        xarray Dataset of the metrics, rebuilt from cases.jsonl (atomic replace)
    OUT/cases/NNNNN/    results.nc + summary.json of the cases the study keeps (one set each)
    OUT/.study.lock     flock held by the one process writing the study (a second is refused)

``cases.jsonl`` is appended with one ``write`` per line followed by flush and fsync, so a
kill -9 loses at most the case that was running. A torn last line (a kill inside the write) is
ignored on reading and cut off before the next append; any other unreadable line is skipped with
a warning naming the file and line.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import InputError, OutputError
from ..fsutil import atomic_write_bytes, exclusive_lock, netcdf_bytes
from ..rundir import RESULTS, SUMMARY
from .runner import atomic_write_text, to_jsonable
from .spec import Study

__all__ = ["StudyStore", "build_dataset", "flatten_metrics", "open_study", "read_records", "study_dir_lock"]

CASES_FILE = "cases.jsonl"
DATASET_FILE = "study.nc"
MANIFEST_FILE = "manifest.json"
LOCK_FILE = ".study.lock"

# unit suffixes of summary keys (docs/metrics.md §1: the unit is in the key)
_SUFFIX_UNITS = [
    ("_N_m", "N m"), ("_rad_s", "rad/s"), ("_m_s", "m/s"), ("_N", "N"), ("_m", "m"), ("_s", "s"),
    ("_J", "J"), ("_W", "W"), ("_Pa", "Pa"), ("_rad", "rad"), ("_deg", "deg"), ("_Hz", "Hz"),
    ("_rpm", "rpm"), ("_kg", "kg"), ("_mm", "mm"), ("_K", "K"),
]


#: the `comment` of a study.nc variable that holds a list per case as JSON text
JSON_LIST = "a JSON list per case"


def flatten_metrics(metrics: dict, prefix: str = "", lists: set | None = None) -> dict:
    """Nested dicts become dotted keys: {"peak_radial_force_N": {"upper": 1}} ->
    {"peak_radial_force_N.upper": 1}. Lists become JSON text (their keys added to `lists`)."""
    out = {}
    for k, v in (metrics or {}).items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten_metrics(v, key + ".", lists))
        elif isinstance(v, (list, tuple)):
            out[key] = json.dumps(to_jsonable(v))
            if lists is not None:
                lists.add(key)
        else:
            out[key] = v
    return out


def _metric_of(key: str):
    from ..analysis.metrics import metric

    return metric(key)


def _unit_of(key: str) -> str:
    """Unit of a flattened metric key: the registry's (analysis/metrics.py), else its suffix
    (a custom runner's metrics)."""
    m = _metric_of(key)
    if m is not None:
        return m.unit
    stem = key.split(".")[0]
    for suffix, unit in _SUFFIX_UNITS:
        if stem.endswith(suffix):
            return unit
    return ""


def read_records(path: Path) -> dict[int, dict]:
    """The last record of every case index in a cases.jsonl.

    A torn last line (a kill inside the write) is ignored quietly: it is the case that was
    running, and the next append cuts it off. Any other unreadable line is skipped with a
    RuntimeWarning naming the file and the line: its case counts as not run."""
    records: dict[int, dict] = {}
    path = Path(path)
    if not path.exists():
        return records
    with open(path, encoding="utf-8", errors="replace") as fh:
        for lineno, line in enumerate(fh, start=1):
            if not line.endswith("\n"):
                break  # torn last line
            try:
                rec = json.loads(line)
                records[int(rec["index"])] = rec
            except (ValueError, KeyError, TypeError) as exc:
                warnings.warn(f"{path}:{lineno}: unreadable case record skipped ({type(exc).__name__}: "
                              f"{exc}); that case counts as not run", RuntimeWarning, stacklevel=2)
    return records


def _is_number(v) -> bool:
    return v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) or isinstance(v, bool)


def _is_flag(key: str, metrics) -> bool:
    values = [m[key] for m in metrics if m.get(key) is not None]
    return bool(values) and all(isinstance(v, bool) for v in values)


def build_dataset(study: Study, records: dict[int, dict]) -> xr.Dataset:
    """The study dataset: one dimension per axis (grid) or `case` (zip / random)."""
    dims, shape = study.dims, study.shape
    n = len(study.cases)
    lists: set[str] = set()
    flat = {i: flatten_metrics(r.get("metrics") or {}, lists=lists) for i, r in records.items()
            if r.get("status") == "ok"}
    keys: list[str] = []
    for m in flat.values():
        for k in m:
            if k not in keys:
                keys.append(k)
    numeric = {k: all(_is_number(m.get(k)) for m in flat.values()) for k in keys}

    def _grid(fill, dtype):
        return np.full(shape, fill, dtype=dtype)

    data_vars = {}
    status = _grid("pending", object)
    error = _grid("", object)
    wall = _grid(np.nan, float)
    index = _grid(-1, np.int64)
    for c in study.cases:
        index[c.position] = c.index
        r = records.get(c.index)
        if r is None:
            continue
        status[c.position] = r.get("status", "pending")
        error[c.position] = r.get("error") or ""
        w = r.get("wall_time_s")
        wall[c.position] = np.nan if w is None else float(w)
    data_vars["status"] = (dims, status.astype(str), {"long_name": "case status: ok / failed / pending"})
    data_vars["error"] = (dims, error.astype(str), {"long_name": "error message of a failed case"})
    data_vars["case_index"] = (dims, index, {"long_name": "case index (line key in cases.jsonl)"})
    data_vars["wall_time_s"] = (dims, wall, {"units": "s", "long_name": "wall time of the case"})
    for k in keys:
        if numeric[k]:
            arr = _grid(np.nan, float)
            for c in study.cases:
                v = flat.get(c.index, {}).get(k)
                if v is not None:
                    arr[c.position] = float(v)
        else:
            arr = _grid("", object)
            for c in study.cases:
                v = flat.get(c.index, {}).get(k)
                if v is not None:
                    arr[c.position] = str(v)
            arr = arr.astype(str)
        m = _metric_of(k)
        attrs = {"long_name": k} if m is None else {"long_name": k, "definition": m.definition}
        unit = _unit_of(k)
        if unit and numeric[k]:
            attrs["units"] = unit
        if _is_flag(k, flat.values()):  # CF flags: a yes/no metric stored as 0/1 (NaN: none)
            attrs.update(flag_values=np.array([0.0, 1.0]), flag_meanings="no yes")
        if k in lists:
            attrs["comment"] = JSON_LIST
        data_vars[k] = (dims, arr, attrs)

    coords = {}
    for a in study.axes:
        vals = np.asarray(a.coords, dtype=float if not any(isinstance(c, str) for c in a.coords) else str)
        attrs = {"path": a.path, "long_name": a.path, "override_values": json.dumps(list(a.values))}
        if a.unit:
            attrs["units"] = a.unit
        if study.mode == "grid":
            coords[a.name] = (a.name, vals, attrs)
        else:
            coords[a.name] = ("case", vals, attrs)
    if study.mode != "grid":
        coords["case"] = ("case", np.arange(n))
    from .. import __version__

    attrs = {
        "study_name": study.name,
        "study_mode": study.mode,
        "study_base": study.base,
        "study_set": json.dumps(study.fixed),
        "study_fingerprint": study.fingerprint(),
        "study_toml": study.source_text,
        "rotordrop_version": __version__,
        "cases_total": n,
        "cases_ok": int(sum(1 for r in records.values() if r.get("status") == "ok")),
        "cases_failed": int(sum(1 for r in records.values() if r.get("status") == "failed")),
    }
    attrs.update({k: v for k, v in study.extra_attrs.items() if isinstance(v, (str, int, float))})
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def study_dir_lock(directory: Path):
    """An exclusive lock on a study directory (created if needed) for a with-block; another
    process holding it gets an InputError at once, naming its pid."""
    directory = Path(directory)
    held = [n for n in (RESULTS, SUMMARY) if (directory / n).is_file()]
    if held:  # a study's files beside a run's would make neither a set (docs/outputs.md)
        raise InputError("out_dir", str(directory), f"holds a run's results ({', '.join(held)}); a study "
                                                    "needs a directory of its own: choose another")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("out_dir", str(directory), f"cannot be created ({exc.strerror or exc})") from None

    def refuse(holder):
        return InputError("out_dir", str(directory), f"is in use by another study run (pid {holder}); "
                                                     "wait for it to finish or choose another directory")

    return exclusive_lock(directory / LOCK_FILE, refuse)


class StudyStore:
    """The output directory of one study."""

    def __init__(self, out_dir, study: Study):
        self.dir = Path(out_dir).absolute()  # absolute: workers elsewhere write case files here
        self.study = study
        self.cases_path = self.dir / CASES_FILE
        self.dataset_path = self.dir / DATASET_FILE

    def locked(self):
        """This process is the study directory's only writer for the with-block: a second
        sweep into the same directory is refused at once (it would run every case twice or
        mix two studies' files)."""
        return study_dir_lock(self.dir)

    def case_dir(self, index: int) -> Path:
        return self.dir / "cases" / f"{index:05d}"

    def prepare(self, resume: bool) -> dict[int, dict]:
        """Create or reopen the directory; returns the finished records (on resume)."""
        manifest_path = self.dir / MANIFEST_FILE
        existing = read_records(self.cases_path)
        if manifest_path.exists() or existing:
            if not resume:
                if existing:
                    raise InputError("out_dir", str(self.dir),
                                     "already holds a study with finished cases; pass --resume to continue it or choose a new directory")
            else:
                try:
                    old = json.loads(manifest_path.read_text(encoding="utf-8"))
                except (OSError, ValueError):
                    old = None
                if old is not None and old.get("fingerprint") != self.study.fingerprint():
                    raise InputError("out_dir", str(self.dir),
                                     "holds a different study (its cases differ from this study file's); resume with the same study file or choose a new directory")
                for i, r in existing.items():
                    if i >= len(self.study.cases) or r.get("overrides") != to_jsonable(self.study.cases[i].overrides):
                        raise InputError("out_dir", str(self.dir),
                                         f"case {i} in cases.jsonl does not match this study; resume with the same study file")
        self.dir.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.dir / "study.toml", self.study.source_text)
        atomic_write_text(manifest_path, json.dumps(to_jsonable(self.study.manifest()), indent=1) + "\n")
        self._repair_tail()
        return existing if resume else {}

    def _repair_tail(self) -> None:
        """Cut a torn last line so the next append starts on a fresh line."""
        if not self.cases_path.exists():
            return
        with open(self.cases_path, "rb+") as fh:
            data = fh.read()
            if data and not data.endswith(b"\n"):
                cut = data.rfind(b"\n") + 1
                fh.truncate(cut)
                fh.flush()
                os.fsync(fh.fileno())

    def append(self, record: dict) -> None:
        """One line, fsynced. A write that fails (a full disk) is cut back off, so the file
        never holds half a line in its middle; the error is an OutputError."""
        line = json.dumps(to_jsonable(record), sort_keys=True, allow_nan=False) + "\n"
        fd = os.open(self.cases_path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        size = os.fstat(fd).st_size
        try:
            view = memoryview(line.encode("utf-8"))
            while view:
                n = os.write(fd, view)
                view = view[n:]
            os.fsync(fd)
        except OSError as exc:
            os.ftruncate(fd, size)
            raise OutputError(self.dir, f"cannot record case {record.get('index')} in {CASES_FILE} "
                                        f"({exc.strerror or exc}); the cases recorded so far are kept: "
                                        "free the disk and --resume") from None
        finally:
            os.close(fd)

    def write_dataset(self, records: dict[int, dict]) -> Path:
        """study.nc, built in memory and written by Python (a full disk is an OSError, never
        an HDF5 crash) through a temporary file and a rename."""
        data = netcdf_bytes(build_dataset(self.study, records))
        try:
            atomic_write_bytes(self.dataset_path, data)
        except OSError as exc:
            raise OutputError(self.dir, f"cannot write {DATASET_FILE} ({exc.strerror or exc}); "
                                        f"{CASES_FILE} keeps every finished case") from None
        return self.dataset_path


def open_study(out_dir) -> xr.Dataset:
    """Open a study's dataset (loaded into memory, file closed)."""
    with xr.open_dataset(Path(out_dir) / DATASET_FILE, engine="h5netcdf") as ds:
        return ds.load()
