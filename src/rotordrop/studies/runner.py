"""Running one case of a study.

The runner contract: ``runner(base, overrides, case_dir=None) -> dict`` returns the case's
metrics (a flat or nested JSON-serialisable dict) and, when ``case_dir`` is given, writes the
case's ``results.nc`` and ``summary.json`` there. A runner must be picklable (a module-level
function, a ``functools.partial`` of one, or an instance of a module-level class) so that the
``processes`` and ``dask`` executors can ship it to their workers.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

__all__ = ["run_case", "write_case_files", "atomic_write_text", "to_jsonable"]


def atomic_write_text(path: Path, text: str) -> None:
    """Write `text` to `path` so that a reader (or a kill) never sees half a file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def to_jsonable(obj):
    """Numpy scalars/arrays and NaN-bearing floats into plain JSON types (NaN -> None)."""
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)


def write_case_files(result, case_dir, summary: dict) -> None:
    """results.nc and summary.json of one case, each written atomically."""
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    nc = case_dir / "results.nc"
    tmp = case_dir / f".results.nc.{os.getpid()}.tmp"
    result.dataset.to_netcdf(tmp, engine="h5netcdf")
    os.replace(tmp, nc)
    atomic_write_text(case_dir / "summary.json", json.dumps(to_jsonable(summary), indent=2) + "\n")


def simulate_case(base, overrides):
    """Load the scenario of a case and simulate it; returns the Result."""
    from ..scenario import load_scenario
    from ..simulate import simulate

    scenario = load_scenario(base, dict(overrides or {}))
    return simulate(scenario)


def run_case(base, overrides, case_dir=None) -> dict:
    """The default study runner: ``load_scenario(base, overrides)`` → ``simulate`` → summary."""
    result = simulate_case(base, overrides)
    summary = dict(result.summary)
    if case_dir is not None:
        write_case_files(result, case_dir, summary)
    return summary


run_case.uses_scenario = True  # run_study validates the study's paths before launching
