"""The summary of a run: whether it can be trusted, then its metrics over what is valid.

:func:`summarize_run` is what summary.json, `Result.summary`, the CLI table, a study's case
record and `rotordrop report` show. It puts in front of :func:`summarize`'s metrics:

- ``ok``: true only when the integration reached its end (``solver_status`` 0) and the file
  is complete (attr ``complete`` is not 0: a streamed run that was killed stays 0);
- ``solver_status``, ``solver_message`` (from the attrs; None and an explanation if absent);
- ``complete``: false for a streamed results.nc whose run never closed it;
- ``metrics_scope``, ``metrics_valid_until_s``, ``metrics_omitted``: for a run that is not ok,
  the metrics cover only the valid part — the samples before the state first turns non-finite
  or the energy audit first misses by more than ``BLOWUP_FRACTION`` of the run's energy scale
  (a failing integrator's last states can be nonsense, e.g. a rotor speed of 6.5e66) — and the
  metrics that describe the end of the run (settled, end values, whirl and orbit fits to the
  end) are None and listed in ``metrics_omitted``: that end was never reached.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import chunked
from .metrics import BEARINGS, summarize

__all__ = ["BLOWUP_FRACTION", "END_OF_RUN_METRICS", "run_status", "summarize_run", "valid_samples"]

#: the valid part of a failed run ends where |energy_residual| first exceeds this share of the
#: run's energy scale (initial kinetic energy, or m g times the axial clearance if larger)
BLOWUP_FRACTION = 0.01

#: averages and classifications over a window that reaches the end of the run: None for a run
#: that did not reach it (the end values, e.g. rotor_speed_end_rad_s, are then the values at
#: metrics_valid_until_s, the last trustworthy sample)
END_OF_RUN_METRICS = (
    "mean_axial_force_after_0p1s_N", "settled_axial_force_N",
    *[f"{m}_{b}{u}" for b in BEARINGS for m, u in (
        ("orbit_major", "_m"), ("orbit_minor", "_m"), ("whirl", ""), ("whirl_frequency_ratio", ""),
        ("contact_fraction", ""))],
)

_STATE_VARS = ("rotor_x", "rotor_y", "rotor_z", "rotor_theta_x", "rotor_theta_y", "rotor_speed",
               "ring_x", "ring_y", "ring_z", "ring_speed")


def run_status(ds) -> dict[str, Any]:
    """ok, solver_status, solver_message and complete of a result dataset (from its attrs)."""
    attrs = ds.attrs
    complete = attrs.get("complete")
    complete = True if complete is None else bool(int(complete))
    status = attrs.get("solver_status")
    status = None if status is None else int(status)
    message = attrs.get("solver_message")
    if not complete:
        n = ds.sizes.get("time", 0)
        upto = f"t <= {float(ds['time'].isel(time=-1).values):.6g} s" if n else "no samples"
        message = (f"incomplete: the run stopped before it closed results.nc (killed or "
                   f"interrupted); the file holds {upto}")
    elif status is None:
        message = "no solver status in the results (not written by a finished run)"
    return {"ok": bool(complete and status == 0), "solver_status": status,
            "solver_message": None if message is None else str(message), "complete": complete}


def _bad_rows(ds, scale):
    """A chunked.Of: the samples with a non-finite time or state, or an energy-audit miss beyond
    BLOWUP_FRACTION of `scale`."""
    states = [name for name in _STATE_VARS if name in ds.variables]
    audit = "energy_residual" in ds.variables
    names = states + (["energy_residual"] if audit else [])

    def bad(block):
        t = block["time"]
        ok = np.isfinite(t)
        for name in states:
            ok &= np.isfinite(block[name].reshape(t.size, -1)).all(axis=1)
        if audit:
            res = np.abs(block["energy_residual"])
            ok &= np.nan_to_num(res, nan=np.inf) <= BLOWUP_FRACTION * scale
        return ~ok

    return chunked.Of(names, bad)


def _energy_scale(ds) -> float:
    n = ds.sizes.get("time", 0)
    kin = ds["energy_kinetic"].isel(time=0).values if ("energy_kinetic" in ds.variables and n) else np.zeros(0)
    e0 = abs(float(kin)) if kin.size and np.isfinite(kin) else 0.0
    mga = (float(ds.attrs.get("rotor_mass_kg", 0.0)) * float(ds.attrs.get("gravity_m_s2", 0.0))
           * float(ds.attrs.get("axial_clearance_m", 0.0)))
    return max(e0, mga, 1e-9)


def valid_samples(ds) -> int:
    """How many leading samples of `ds` are trustworthy: up to the first non-finite state or
    the first energy-audit miss beyond BLOWUP_FRACTION of the energy scale (read chunk by
    chunk, rotordrop.analysis.chunked)."""
    n = int(ds.sizes.get("time", 0))
    if n == 0:
        return 0
    bad = chunked.first_index(ds, _bad_rows(ds, _energy_scale(ds)))
    return n if bad is None else bad


def summarize_run(ds) -> dict[str, Any]:
    """The run's status in front of its metrics (see the module docstring)."""
    status = run_status(ds)
    if status["ok"]:
        scope = {"metrics_scope": "whole run", "metrics_valid_until_s": None, "metrics_omitted": []}
        return status | scope | summarize(ds)
    n = valid_samples(ds)
    part = ds.isel(time=slice(0, n))
    metrics = summarize(part)
    omitted = [k for k in END_OF_RUN_METRICS if k in metrics]
    for k in omitted:
        metrics[k] = None
    until = float(part["time"][n - 1]) if n else None
    scope = {"metrics_scope": ("valid part only: the run did not finish; peaks, maxima and first "
                               "times over t <= metrics_valid_until_s, end values at that time, "
                               "the metrics_omitted (windows reaching the run's end) None"),
             "metrics_valid_until_s": until, "metrics_omitted": omitted}
    return status | scope | metrics
