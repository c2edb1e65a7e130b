"""Integrator backends over the compiled right-hand side, with one small entry point.

`integrate(model, progress=None, sink=None)` returns the output times, states and solver
statistics. Backends: the compiled loops `rosw` (Rosenbrock-W, the shipped tier) and `dopri5`
(Dormand–Prince, the reference), both chunked so Python can report progress, stream samples
and keep what was computed if a chunk fails; and scipy's `solve_ivp` methods (LSODA, BDF,
Radau, RK45) calling the same compiled `rhs`.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import Interrupted
from . import layout as L
from .dopri import dopri_chunk
from .kernel import EMPTY, evaluate, rhs
from .model import Model
from .rosw import rosw_chunk
from .stepping import STATUS_MAX_STEPS, STATUS_NONFINITE, STATUS_OK, STATUS_STEP_COLLAPSE

STATUS_NO_PROGRESS = 4  # set here, between compiled calls (the watchdog)
STATUS_INTERRUPTED = Interrupted.STATUS  # Ctrl-C between compiled calls

MESSAGES = {
    STATUS_OK: "the integration reached the end",
    STATUS_STEP_COLLAPSE: "step size collapsed (the state may be blowing up, or the contact is far outside its law's range)",
    STATUS_NONFINITE: "the state became non-finite",
    STATUS_MAX_STEPS: "too many steps",
    STATUS_NO_PROGRESS: "cannot finish within solver.max_steps",
    STATUS_INTERRUPTED: "interrupted (Ctrl-C)",
}

# The watchdog: a compiled call takes at most WATCH_STEPS steps (well under a second). After
# each call the step rate so far is extrapolated to the end; once WATCH_MIN steps are spent, a
# run that would exceed solver.max_steps at that rate stops at once instead of after minutes.
WATCH_STEPS = 25_000
WATCH_MIN = 100_000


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


class OutputTimes:
    """The output times 0, 1/rate, 2/rate, … up to `duration`, and `duration` itself where it
    falls between two, made a slice at a time: as an array, a day at 1 kHz would hold 0.7 GB
    (docs/coastdown.md, "Memory"). Supports what the integration asks of an array: len, an
    index or slice, `searchsorted` and `np.asarray`."""

    def __init__(self, duration: float, rate: float):
        self.duration, self.rate = float(duration), float(rate)
        self.regular = int(np.floor(duration * rate + 1e-9)) + 1  # k / rate, k = 0 .. regular-1
        self.size = self.regular + ((self.regular - 1) / rate < duration * (1 - 1e-12))

    def __len__(self) -> int:
        return self.size

    def _at(self, k: np.ndarray) -> np.ndarray:
        return np.where(k < self.regular, k / self.rate, self.duration)

    def __getitem__(self, key):
        if isinstance(key, slice):
            return self._at(np.arange(*key.indices(self.size)))
        k = range(self.size)[key]  # an int, negative ones counted from the end; IndexError
        return float(self._at(np.asarray(k)))

    def __array__(self, dtype=None, copy=None):
        return self[:].astype(dtype or float, copy=False)

    def searchsorted(self, t: float, side: str = "left") -> int:
        """The index where t would go in the times, as `numpy.searchsorted`."""
        k = min(max(int(np.floor(t * self.rate)) - 1, 0), self.size)  # a little before the answer
        after = (lambda v: v > t) if side == "right" else (lambda v: v >= t)
        while k < self.size and not after(self[k]):
            k += 1
        while k > 0 and after(self[k - 1]):
            k -= 1
        return k


def output_times(duration: float, rate: float) -> np.ndarray:
    """The output times as an array (OutputTimes)."""
    return np.asarray(OutputTimes(duration, rate))


def integrate(model: Model, progress=None, duration: float | None = None, sink=None) -> Integration:
    """Integrate the model from its initial state over `duration` (default drop.duration).

    `progress(t_done)` is called after each chunk (simulated seconds). With `sink`, the compiled
    loops hand each chunk's samples to `sink(t, y)` and keep none of them (bounded memory for
    long runs); the returned Integration then holds only the last sample."""
    sol = model.scenario.solver
    duration = model.scenario.drop.duration if duration is None else duration
    t_out = OutputTimes(duration, sol.output_rate)
    if sol.method in COMPILED:
        _load_compiled(model, COMPILED[sol.method])
    start = time.perf_counter()  # after the JIT: wall_time is the integration's alone
    if sol.method in COMPILED:
        try:
            res = _integrate_compiled(model, t_out, progress, sol.method, sink)
        except Interrupted as exc:
            exc.run.wall_time = time.perf_counter() - start
            raise
    else:
        res = _integrate_scipy(model, np.asarray(t_out), sol.method)
        if sink is not None:
            sink(res.t, res.y)
    res.wall_time = time.perf_counter() - start
    return res


COMPILED = {"dopri5": dopri_chunk, "rosw": rosw_chunk}


def is_cached(method: str) -> bool | None:
    """Whether numba's cache holds the compiled loop of `method` (its index file exists): a
    run without it compiles first (~5-10 s). None where it cannot tell (a scipy method, or a
    numba whose cache layout differs)."""
    index = getattr(
        getattr(getattr(COMPILED.get(method), "_cache", None), "_cache_file", None),
        "_index_path",
        None,
    )
    return None if index is None else os.path.exists(index)


def _load_compiled(model: Model, step_chunk) -> None:
    """Load the compiled loop from numba's cache, or compile it, by a call that takes no step
    (t_end = t) with the argument types of the run's calls."""
    y = model.y0.copy()
    k1 = np.empty_like(y)
    evaluate(0.0, y, model.p, k1, EMPTY)
    no_samples = (np.empty(0), np.empty((0, y.size)), 0)
    step_chunk(
        _chunk_args(model, 0.0, y, 1e-6, 0.0, k1, *no_samples, np.zeros(3, dtype=np.int64), 0)
    )


def _chunk_args(model: Model, t, y, h, t_end, k1, t_chunk, y_chunk, n_new, stats, budget) -> tuple:
    """The argument tuple of a compiled chunk call (stepping.step_loop)."""
    sol = model.scenario.solver
    return (
        t,
        y,
        h,
        t_end,
        model.p,
        model.rtol,
        model.atol,
        sol.max_step,
        k1,
        t_chunk,
        y_chunk,
        n_new,
        stats,
        budget,
        _energy_rtol(sol),
        L.N_CONTROLLED,
        sol.jacobian_reuse,
    )


def _energy_rtol(sol) -> float:
    """The energy audit's tolerance (stepping.energy_tolerance), 0: off. rosw only: dopri5, the
    reference, closes the audit to ~1e-8 anyway (docs/solver.md §5.1)."""
    return float(sol.energy_rtol or 0.0) if sol.method == "rosw" else 0.0


def _chunk_end(t: float, chunk: float, t_end_all: float) -> float:
    """The end of the next chunk. Within rounding of the run's end it is the run's end: summed
    chunks fall short (10 x 0.005 = 0.049999999999999996), and the loop would stop below
    t_end_all and drop the last output sample."""
    t_end = min(t + chunk, t_end_all)
    return t_end_all if t_end_all - t_end <= 1e-9 * chunk else t_end


class _Run:
    """A compiled integration in progress: its state, step, statistics and the samples it has
    emitted. `resolve` integrates on to a time; `averaging.py` also moves it by projection."""

    def __init__(self, model: Model, t_out: OutputTimes, method: str, sink=None):
        self.model, self.t_out, self.sink = model, t_out, sink
        self.step_chunk = COMPILED[method]
        self.y = model.y0.copy()
        self.k1 = np.empty_like(self.y)
        self.t, self.h = 0.0, 1e-6
        self.refresh()
        self.stats = np.zeros(3, dtype=np.int64)
        self.status, self.why, self.stopped = STATUS_OK, "", False
        self.kept_t, self.kept_y = [], []
        self.window = None  # [t list, y list] while `resolve(..., keep=True)` collects samples
        self.hold = None  # a list while emitted samples wait (averaging.py)
        self.extra = {}
        self.emit(t_out[:1], self.y[None, :].copy())
        self.done = 1  # samples of t_out already emitted

    def refresh(self) -> None:
        """k1 = f(t, y) after the state was set from outside the compiled loop."""
        evaluate(self.t, self.y, self.model.p, self.k1, EMPTY)

    def emit(self, t_s, y_s) -> None:
        if self.window is not None:
            self.window[0].append(t_s)
            self.window[1].append(y_s)
        if self.hold is not None:  # held back until an averaging jump's samples are out
            self.hold.append((t_s, y_s))
        elif self.sink is not None:
            self.sink(t_s, y_s)
        else:
            self.kept_t.append(t_s)
            self.kept_y.append(y_s)

    @property
    def t_end(self) -> float:
        return float(self.t_out[-1])

    @property
    def finished(self) -> bool:
        return (
            self.stopped
            or self.status != STATUS_OK
            or self.t_end - self.t <= 1e-13 * max(1.0, self.t)
        )

    def resolve(self, t_stop: float, progress=None, keep: bool = False) -> None:
        """Integrate from t to min(t_stop, the run's end) in chunks, emitting the samples; stops
        early at a failure or at drop.stop_speed. keep: also collect the samples in `window` (calls
        with keep in a row add to it; one without clears it)."""
        sol = self.model.scenario.solver
        stop_speed = self.model.scenario.drop.stop_speed
        t_stop = self.t_end if self.t_end - t_stop <= 1e-9 * sol.chunk else min(t_stop, self.t_end)
        if not keep:
            self.window = None
        elif self.window is None:
            self.window = [[], []]
        while not self.finished and t_stop - self.t > 1e-13 * max(1.0, self.t):
            t_end = _chunk_end(self.t, sol.chunk, t_stop)
            # this chunk's samples only: memory is bounded by the chunk, not the run
            upto = self.t_out.searchsorted(t_end, side="right")
            t_chunk = self.t_out[self.done : upto]
            y_chunk = np.full((t_chunk.size, self.y.size), np.nan)
            self.t, self.h, n_new, self.status, self.why = _advance(
                self.step_chunk,
                self.model,
                self.t,
                self.y,
                self.h,
                t_end,
                self.k1,
                t_chunk,
                y_chunk,
                self.stats,
                None if sol.averaging.enabled else self.t_end,
            )
            if n_new:
                self.emit(t_chunk[:n_new], y_chunk[:n_new])
            self.done += n_new
            if self.status == STATUS_OK and not np.all(np.isfinite(self.y)):
                self.status = STATUS_NONFINITE
            if self.status != STATUS_OK:
                break
            if progress is not None:
                progress(self.t)
            if stop_speed > 0 and abs(self.y[L.OMEGA]) < stop_speed:
                self.stopped = True

    def result(self, method: str) -> Integration:
        if self.sink is None:
            t_all, y_all = np.concatenate(self.kept_t), np.concatenate(self.kept_y)
        else:
            t_all, y_all = np.array([self.t]), self.y[None, :].copy()
        message = MESSAGES[self.status] + (self.why or f" (t = {self.t:.6g} s)")
        return Integration(
            t_all,
            y_all,
            method,
            self.status,
            message,
            int(self.stats[0]) + 1,
            int(self.stats[1]),
            int(self.stats[2]),
            extra={"samples": self.done, **self.extra},
        )


def _integrate_compiled(
    model: Model, t_out: OutputTimes, progress, method: str, sink=None
) -> Integration:
    run = _Run(model, t_out, method, sink)
    try:
        if model.scenario.solver.averaging.enabled:
            from .averaging import integrate_averaged

            integrate_averaged(run, progress)
        else:
            run.resolve(run.t_end, progress)
    except KeyboardInterrupt:  # the emitted samples stand; a chunk under way is dropped
        run.status, run.why = STATUS_INTERRUPTED, ""
        raise Interrupted(run.result(method)) from None
    return run.result(method)


def _advance(step_chunk, model, t, y, h, t_end, k1, t_chunk, y_chunk, stats, duration):
    """One chunk, in compiled calls of at most WATCH_STEPS steps, watched between calls.

    Returns (t, h, samples filled, status, why): `why` explains a watchdog stop, else ""."""
    sol = model.scenario.solver
    n_new = 0
    while True:
        used = int(stats[1] + stats[2])
        budget = sol.max_steps - used
        args = _chunk_args(
            model, t, y, h, t_end, k1, t_chunk, y_chunk, n_new, stats, min(budget, WATCH_STEPS)
        )
        t, h, n_new, status = step_chunk(args)
        used = int(stats[1] + stats[2])
        if status not in (STATUS_OK, STATUS_MAX_STEPS) or used >= sol.max_steps:
            return t, h, n_new, status, ""
        why = _hopeless(t, used, duration, sol.max_steps)
        if why:
            return t, h, n_new, STATUS_NO_PROGRESS, why
        if status == STATUS_OK:
            return t, h, n_new, status, ""


def _hopeless(t: float, used: int, duration: float | None, max_steps: int) -> str:
    """Why the run cannot finish within max_steps at its rate so far, or "" (keep going). No
    projection without a duration (an averaged run: its steps do not scale with its time)."""
    if used < WATCH_MIN or duration is None:
        return ""
    projected = used * duration / t if t > 0 else float("inf")
    if projected <= max_steps:
        return ""
    return (
        f": {used} steps reached only t = {t:.3g} s (mean step {t / used:.2g} s); at that rate the "
        f"{duration:g} s run needs about {projected:.3g} steps, more than solver.max_steps = {max_steps} "
        "(raise it if the rate will drop) — is the input far outside the model's range (a tiny mass "
        "or inertia, a huge stiffness, tolerances too tight)?"
    )


def _integrate_scipy(model: Model, t_out: np.ndarray, method: str) -> Integration:
    from scipy.integrate import solve_ivp  # here: scipy.integrate costs ~0.15 s of every start-up

    sol = model.scenario.solver
    p = model.p

    def fun(t, y):
        return rhs(t, y, p)

    # scipy has one atol vector for all states: keep the quadratures loose
    r = solve_ivp(
        fun,
        (0.0, t_out[-1]),
        model.y0,
        method=method,
        t_eval=t_out,
        rtol=sol.rtol,
        atol=model.atol,
        max_step=sol.max_step,
    )
    status = STATUS_OK if r.status == 0 else STATUS_STEP_COLLAPSE
    return Integration(
        r.t,
        r.y.T.copy(),
        method,
        status,
        r.message,
        int(r.nfev),
        -1,
        -1,
        extra={"njev": int(getattr(r, "njev", 0)), "nlu": int(getattr(r, "nlu", 0))},
    )
