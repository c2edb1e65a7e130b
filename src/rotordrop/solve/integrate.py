"""Integrator backends over the compiled right-hand side, with one small entry point.

`integrate(model, progress=None)` returns the output times, states and solver statistics.
Backends: `dopri5` (the compiled Dormand–Prince loop, chunked so Python can report progress
and keep what was computed if a chunk fails) and scipy's `solve_ivp` methods (LSODA, BDF,
Radau, RK45) calling the same compiled `rhs`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from . import layout as L
from .dopri import dopri_chunk
from .rosw import rosw_chunk
from .stepping import STATUS_MAX_STEPS, STATUS_NONFINITE, STATUS_OK, STATUS_STEP_COLLAPSE
from .kernel import EMPTY, evaluate, rhs
from .model import Model

MESSAGES = {
    STATUS_OK: "the integration reached the end",
    STATUS_STEP_COLLAPSE: "step size collapsed (the state may be blowing up, or the contact is far outside its law's range)",
    STATUS_NONFINITE: "the state became non-finite",
    STATUS_MAX_STEPS: "too many steps",
}


@dataclass
class Integration:
    t: np.ndarray
    y: np.ndarray
    method: str
    status: int = 0
    message: str = MESSAGES[STATUS_OK]
    nfev: int = 0
    steps: int = 0
    rejected: int = 0
    wall_time: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status == STATUS_OK


def output_times(duration: float, rate: float) -> np.ndarray:
    n = int(np.floor(duration * rate + 1e-9))
    t = np.arange(n + 1) / rate
    if t[-1] < duration * (1 - 1e-12):
        t = np.append(t, duration)
    return t


def integrate(model: Model, progress=None, duration: float | None = None) -> Integration:
    """Integrate the model from its initial state over `duration` (default drop.duration).

    `progress(t_done)` is called after each chunk (simulated seconds)."""
    sol = model.scenario.solver
    duration = model.scenario.drop.duration if duration is None else duration
    t_out = output_times(duration, sol.output_rate)
    start = time.perf_counter()
    if sol.method in COMPILED:
        res = _integrate_compiled(model, t_out, progress, sol.method)
    else:
        res = _integrate_scipy(model, t_out, sol.method)
    res.wall_time = time.perf_counter() - start
    return res


COMPILED = {"dopri5": dopri_chunk, "rosw": rosw_chunk}


def _integrate_compiled(model: Model, t_out: np.ndarray, progress, method: str) -> Integration:
    step_chunk = COMPILED[method]
    sol = model.scenario.solver
    p = model.p
    y = model.y0.copy()
    k1 = np.empty_like(y)
    evaluate(0.0, y, p, k1, EMPTY)
    y_out = np.full((t_out.size, y.size), np.nan)
    y_out[0] = y
    i_out = 1
    stats = np.zeros(3, dtype=np.int64)
    t, h = 0.0, 1e-6
    t_end_all = t_out[-1]
    stop_speed = model.scenario.drop.stop_speed
    status = STATUS_OK
    while t_end_all - t > 1e-13 * max(1.0, t):
        t_end = min(t + sol.chunk, t_end_all)
        t, h, i_out, status = step_chunk(t, y, h, t_end, p, sol.rtol, model.atol, sol.max_step, k1,
                                          t_out, y_out, i_out, stats,
                                          sol.max_steps - int(stats[1] + stats[2]), L.N_CONTROLLED,
                                          sol.jacobian_reuse)
        if status != STATUS_OK:
            break
        if not np.all(np.isfinite(y)):
            status = STATUS_NONFINITE
            break
        if progress is not None:
            progress(t)
        if stop_speed > 0 and abs(y[L.OMEGA]) < stop_speed:
            break
    n = i_out
    return Integration(t_out[:n], y_out[:n], method, status, MESSAGES[status] + f" (t = {t:.6g} s)",
                       int(stats[0]) + 1, int(stats[1]), int(stats[2]))


def _integrate_scipy(model: Model, t_out: np.ndarray, method: str) -> Integration:
    sol = model.scenario.solver
    p = model.p

    def fun(t, y):
        return rhs(t, y, p)

    # scipy has one atol vector for all states: keep the quadratures loose
    r = solve_ivp(fun, (0.0, t_out[-1]), model.y0, method=method, t_eval=t_out, rtol=sol.rtol,
                  atol=model.atol, max_step=sol.max_step)
    status = STATUS_OK if r.status == 0 else STATUS_STEP_COLLAPSE
    return Integration(r.t, r.y.T.copy(), method, status, r.message, int(r.nfev), -1, -1,
                       extra={"njev": int(getattr(r, "njev", 0)), "nlu": int(getattr(r, "nlu", 0))})
