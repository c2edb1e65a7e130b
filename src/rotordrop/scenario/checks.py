"""Cross-field checks of a validated Scenario, run before anything is compiled or integrated.

Single fields carry their own ranges (`schema.py`); these rules relate several fields: a stop
speed above the drop speed, a result that would not fit in memory, a step limit that the
maximum step makes unreachable. Each rule declares the fields it reads (`RULES`), so the tests
know which fields a rule may reject. Every failure is an InputError naming one field.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import InputError
from .schema import Scenario

__all__ = ["RULES", "Rule", "check_scenario", "memory_limit", "result_bytes"]

GIB = 1024**3


@dataclass(frozen=True)
class Rule:
    fields: tuple[str, ...]
    check: Callable[[Scenario], None]


RULES: list[Rule] = []


def _rule(*fields: str):
    def register(fn):
        RULES.append(Rule(fields, fn))
        return fn

    return register


def check_scenario(sc: Scenario) -> Scenario:
    """Raise InputError on the first rule `sc` breaks; return `sc`."""
    for r in RULES:
        r.check(sc)
    return sc


def _rpm(w: float) -> str:
    return f"{w:.6g} rad/s ({w * 30 / math.pi:.6g} rpm)"


@_rule("drop.stop_speed", "drop.speed")
def _stop_below_speed(sc: Scenario) -> None:
    d = sc.drop
    if d.stop_speed > 0 and d.stop_speed >= d.speed:
        raise InputError("drop.stop_speed", _rpm(d.stop_speed),
                         f"must be below drop.speed = {_rpm(d.speed)}, else the run stops after its first "
                         "chunk; 0 = never stop early")


@_rule("rotor.polar_inertia", "rotor.transverse_inertia")
def _rigid_body(sc: Scenario) -> None:
    r = sc.rotor
    if r.polar_inertia >= 2 * r.transverse_inertia:
        raise InputError("rotor.polar_inertia", r.polar_inertia,
                         f"a rigid body needs Jp < 2 Jt = {2 * r.transverse_inertia:g} kg m²")


@_rule("amb.upper_position", "amb.lower_position", "drop.initial_state")
def _two_amb_planes(sc: Scenario) -> None:
    a = sc.amb
    if sc.drop.initial_state == "amb_steady_state" and a.upper_position == a.lower_position:
        raise InputError("amb.upper_position", a.upper_position,
                         "must differ from amb.lower_position: AMB in one plane cannot hold the rotor's tilt")


@_rule("thermal.support_inner", "thermal.support_balls")
def _support_shares(sc: Scenario) -> None:
    th = sc.thermal
    if th.support_inner + th.support_balls > 1.0 + 1e-12:
        raise InputError("thermal.support_balls", th.support_balls,
                         f"support_inner + support_balls must not exceed 1 (got "
                         f"{th.support_inner + th.support_balls:g}): the outer ring takes the rest")


# below this many steps a run that hits solver.max_steps fails within about a second, with its
# partial results (a deliberate short run); above it, a certain failure is rejected up front
QUICK_STEPS = 50_000


@_rule("solver.max_step", "drop.duration", "solver.max_steps", "solver.averaging.enabled")
def _reachable_end(sc: Scenario) -> None:
    s, duration = sc.solver, sc.drop.duration
    if s.averaging.enabled:  # the projected stretches take no steps: no lower bound is known
        return
    least = duration / s.max_step
    if least > s.max_steps > QUICK_STEPS:
        raise InputError("solver.max_step", s.max_step,
                         f"drop.duration / solver.max_step = {least:.3g} steps at least, more than "
                         f"solver.max_steps = {s.max_steps}: the run could never finish; allowed: "
                         f"max_step >= {duration / s.max_steps:.3g} s (or raise solver.max_steps)")


def memory_limit() -> int:
    """Bytes a run's result arrays may take: half of the RAM (or of the cgroup limit)."""
    try:
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        total = 8 * GIB
    try:
        with open("/sys/fs/cgroup/memory.max") as fh:
            text = fh.read().strip()
        if text.isdigit():
            total = min(total, int(text))
    except OSError:
        pass
    return total // 2


def result_bytes(sc: Scenario) -> tuple[int, float]:
    """(output samples, bytes of memory their arrays need) for the run `sc` describes."""
    from ..solve import layout as L

    s = sc.solver
    n = math.floor(sc.drop.duration * s.output_rate) + 2
    balls = L.N_BEARINGS * L.MAX_BALLS if s.store_ball_loads else 0
    per_sample = 8 * (1 + 2 * L.N_STATES + L.N_OBS + 88 + balls)  # states, observables, dataset (heat: +24)
    if not s.stream:
        return n, float(n) * per_sample
    in_chunk = min(s.chunk, sc.drop.duration) * s.output_rate + 10_000  # the chunk and flush buffers
    return n, 8.0 * n + in_chunk * per_sample


@_rule("solver.output_rate", "drop.duration", "solver.stream", "solver.chunk", "solver.store_ball_loads")
def _result_fits(sc: Scenario) -> None:
    n, need = result_bytes(sc)
    limit = memory_limit()
    if need > limit:
        s = sc.solver
        hint = "set solver.stream = true" if not s.stream else "shorten solver.chunk"
        raise InputError("solver.output_rate", s.output_rate,
                         f"{n:.3g} samples over drop.duration = {sc.drop.duration:g} s need about "
                         f"{need / GIB:.3g} GiB of memory; allowed here: {limit / GIB:.3g} GiB (half the RAM) — "
                         f"lower the rate, shorten the run or {hint}")
