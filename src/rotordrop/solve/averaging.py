"""Whirl-cycle averaging of a steady rub: projective integration of a long run (spin-downs).

A spin-down rubs for minutes in a whirl that repeats every few milliseconds; what changes slowly
is the spin, the losses and the heat they make. `integrate_averaged` resolves the drop and its
transient (up to `solver.averaging.start`), then alternates:

1. **settle**: `settle_revolutions` resolved, so the fast states follow the last jump;
2. **burst**: `revolutions` resolved (halved burst by burst, down to a quarter, while a whirl
   locked to the spin stays four times steadier than asked) and measured in two halves: the
   rate of every integrated flow (each bearing's contact, friction and support losses, the drag,
   the work of the drive, unbalance and ball trains) from the flows' states, exact integrals;
3. **steady?** each bearing's losses (its heat) and the drag agree in the two halves within
   `steady_tol` of the burst's dissipated power. If not (a transient: a whirl setting in or
   changing), nothing is projected and the run stays resolved burst after burst until it is
   steady again;
4. **jump**, after two steady bursts in a row, by Δ ≤ `max_jump` with the spin changing by at
   most `speed_step` (half of it in a whirl locked to the spin, whose forces go as Ω²). The
   flows advance at their rates at the jump's mid speed (linear in the speed through the two
   bursts: a second-order projection). The spins — rotor and inner rings together, in the ratio
   the burst measured, and in a whirl locked to the spin also the lateral velocities — are
   scaled by the factor that keeps the energy audit where the burst left it (kinetic +
   potential + dissipated − work unchanged). The run goes on from the burst's last state so
   scaled.

The output samples inside a jump replay a burst's samples period after period (its first half
the burst before it, its second half the burst after it), with the spins following the
projected speed and the flows rising linearly: forces, orbits, whirl regime, ball loads and
stress cycles are the burst's, temperatures come from the projected heat (docs/coastdown.md,
"Whirl-cycle averaging"). The jumps are listed in the result (`averaged_intervals`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import layout as L
from .kernel import energy_audit

FLOWS = np.arange(L.Q0, L.N_STATES)  # the integrated flows: dissipated energies, external work
DISSIPATED = np.array([*range(L.Q0, L.Q0 + L.N_BEARINGS * L.NQB), L.D_DRAG]) - L.Q0  # within FLOWS
SPINS = np.array([L.OMEGA, *(L.S0 + b * L.NSB + L.WB for b in range(L.N_BEARINGS))])
#: the lateral velocities (rotor, inner rings, housings): scaled with the spins in a whirl locked
#: to the spin, whose rate is the spin's
LATERAL = np.array(
    [L.VX, L.VY, L.WX, L.WY]
    + [L.S0 + b * L.NSB + k for b in range(L.N_BEARINGS) for k in (L.VXB, L.VYB, L.VXH, L.VYH)]
)
#: a whirl within this (relative) of the spin's rate is synchronous, locked to the spin (not the
#: whirl classifier's forward_whirl_locked, a whirl locked to its ring by stiction)
SYNCHRONOUS = 0.05
#: the groups of flows held to steadiness (rows, over FLOWS): each bearing's losses, the drag
HEAT = np.zeros((L.N_BEARINGS + 1, FLOWS.size))
for _b in range(L.N_BEARINGS):
    HEAT[_b, _b * L.NQB : (_b + 1) * L.NQB] = 1.0
HEAT[-1, L.D_DRAG - L.Q0] = 1.0


@dataclass
class Burst:
    """A resolved, measured stretch: its start, middle and end states and its output samples."""

    t: tuple[float, float, float]
    y: tuple[np.ndarray, np.ndarray, np.ndarray]
    ts: np.ndarray
    ys: np.ndarray

    def rates(self, a: int = 0, b: int = 2) -> np.ndarray:
        """The flows' mean rates (W) between its points a and b (0 start, 1 middle, 2 end)."""
        return (self.y[b][FLOWS] - self.y[a][FLOWS]) / (self.t[b] - self.t[a])

    @property
    def speed(self) -> float:
        return 0.5 * (self.y[0][L.OMEGA] + self.y[2][L.OMEGA])

    @property
    def deceleration(self) -> float:
        return (self.y[2][L.OMEGA] - self.y[0][L.OMEGA]) / (self.t[2] - self.t[0])

    @property
    def synchronous(self) -> bool:
        """Whether the rotor whirls at its spin's rate (within SYNCHRONOUS): the mean angular rate of
        its centre's orbit, or of its tilt where the centre barely moves."""
        x, y, vx, vy = (self.ys[:, k] for k in (L.X, L.Y, L.VX, L.VY))
        if np.mean(np.hypot(x, y)) < 1e-7:
            x, y, vx, vy = (self.ys[:, k] for k in (L.THX, L.THY, L.WX, L.WY))
        r2 = x * x + y * y
        if not self.ts.size or not np.all(r2 > 0):
            return False
        rate = np.mean((x * vy - y * vx) / r2)
        return abs(rate / self.speed - 1.0) < SYNCHRONOUS

    def unsteadiness(self) -> float:
        """The largest difference between its two halves of a bearing's losses (its heat) or the
        drag, as a share of the burst's dissipated power. Not the external work: the drive's is
        prescribed."""
        first, second = self.rates(0, 1), self.rates(1, 2)
        power = abs(self.rates()[DISSIPATED].sum())
        return float(np.max(abs(HEAT @ (first - second)))) / power if power > 0 else math.inf

    def steady(self, tol: float) -> bool:
        """Whether its unsteadiness is within `tol`."""
        return self.unsteadiness() <= tol


def integrate_averaged(run, progress=None) -> None:
    """Integrate `run` (integrate._Run) to its end with averaging (the module's docstring)."""
    avg = run.model.scenario.solver.averaging
    run.extra.update(jumps=0, averaged_s=0.0, averaged_intervals=[])
    history: list[Burst] = []  # the last steady bursts in a row (at most two)
    pending = None  # the second half of the last jump, replayed from the burst after it
    revolutions = avg.revolutions  # of the next burst: shorter in a locked, far steadier whirl
    run.resolve(avg.start, progress)
    while not run.finished:
        period = 2 * math.pi / max(abs(run.y[L.OMEGA]), 1e-3)
        run.resolve(run.t + avg.settle_revolutions * period, progress)
        burst = _measure(run, revolutions * period, progress)
        if pending is not None:
            pending.finish(run, burst)
            pending = None
        if burst is None:
            break
        revolutions = _next_burst(revolutions, burst, avg)
        if not burst.steady(avg.steady_tol):
            history.clear()
            continue
        history = [*history[-1:], burst]
        dt = _jump_length(run, burst, avg) if len(history) == 2 else 0.0
        if dt > 0:
            pending = _jump(run, history, dt)
            if progress is not None:
                progress(run.t)
    if pending is not None:
        pending.finish(run, None)


def _next_burst(revolutions: float, burst: Burst, avg) -> float:
    """The next burst's length in revolutions: halved (down to a quarter of
    `averaging.revolutions`) after a burst of a whirl locked to the spin four times steadier than
    `steady_tol` asks; back to `averaging.revolutions` otherwise."""
    if burst.synchronous and burst.unsteadiness() <= 0.25 * avg.steady_tol:
        return max(0.5 * revolutions, 0.25 * avg.revolutions)
    return avg.revolutions


def _measure(run, length: float, progress) -> Burst | None:
    """Resolve `length` in two halves, keeping the samples; None if the run ended meanwhile."""
    t0, y0 = run.t, run.y.copy()
    run.resolve(t0 + 0.5 * length, progress, keep=True)
    tm, ym = run.t, run.y.copy()
    run.resolve(t0 + length, progress, keep=True)
    (ts, ys), run.window = run.window, None
    if run.finished:
        return None
    empty = (np.empty(0), np.empty((0, run.y.size)))
    ts, ys = (np.concatenate(ts), np.concatenate(ys)) if ts else empty
    return Burst((t0, tm, run.t), (y0, ym, run.y.copy()), ts, ys)


def _jump_length(run, burst: Burst, avg) -> float:
    """Δ: at most max_jump and the run's end, the spin changing by at most speed_step — half of
    it in a whirl locked to the spin, whose forces (m r Ω²) change twice as fast; 0 (no jump)
    where the run would reach drop.stop_speed within it and a burst: resolve to the end."""
    dt = min(avg.max_jump, run.t_end - run.t)
    omega, rate = abs(run.y[L.OMEGA]), burst.deceleration * math.copysign(1.0, run.y[L.OMEGA])
    if rate < 0:
        step = avg.speed_step / (2.0 if burst.synchronous else 1.0)
        dt = min(dt, step * omega / -rate)
        stop = run.model.scenario.drop.stop_speed
        if stop > 0 and (omega - stop) / -rate <= dt + (burst.t[2] - burst.t[0]):
            return 0.0
    return dt if dt > burst.t[2] - burst.t[0] else 0.0


def _rates_at(history: list[Burst], speed: float) -> np.ndarray:
    """The flows' rates at `speed`: linear through the last two steady bursts (constant with one)."""
    last = history[-1]
    if len(history) < 2 or abs(last.speed - history[0].speed) < 1e-3 * abs(last.speed):
        return last.rates()
    slope = (last.rates() - history[0].rates()) / (last.speed - history[0].speed)
    return last.rates() + slope * (speed - last.speed)


def _jump(run, history: list[Burst], dt: float) -> Projection:
    """Project the run by dt from its current state (the last burst's end). The first half of
    the jump's samples are replayed from that burst now; the returned Projection replays the
    second half from the next burst, and the run holds its samples until then."""
    burst = history[-1]
    y1, t1 = run.y.copy(), run.t
    work = (np.empty_like(y1), np.zeros(L.N_OBS))
    target = energy_audit(t1, y1, run.model.p, *work)[0]
    mid = y1[L.OMEGA] + 0.5 * burst.deceleration * dt
    scaled = np.concatenate([SPINS, LATERAL]) if burst.synchronous else SPINS
    for _ in range(2):  # the rates at the mid speed, which depends on the scale
        flows = y1[FLOWS] + _rates_at(history, mid) * dt
        scale = _spin_scale(run.model.p, t1 + dt, y1, flows, target, work, scaled)
        mid = 0.5 * (1.0 + scale) * y1[L.OMEGA]
    plan = Projection(t1, dt, y1, scale, flows, burst, scaled)
    upto = run.t_out.searchsorted(t1 + dt, side="right")
    ts = run.t_out[run.done : upto]
    plan.second = ts[ts > t1 + 0.5 * dt]
    plan.replay(run, ts[ts <= t1 + 0.5 * dt], burst)
    run.done = upto
    run.hold = []
    run.y[scaled] *= scale
    run.y[FLOWS] = flows
    run.t = t1 + dt
    run.refresh()
    run.extra["jumps"] += 1
    run.extra["averaged_s"] += dt
    run.extra["averaged_intervals"].append((t1, t1 + dt))
    return plan


def _spin_scale(p, t, y1, flows, target, work, scaled=SPINS) -> float:
    """The factor s on the states `scaled` (the spins of rotor and rings; in a locked whirl also
    the lateral velocities) for which the energy audit of y1 with the flows advanced is `target`
    again; their kinetic energy goes as s², Newton in s²."""
    y = y1.copy()
    y[FLOWS] = flows

    def miss(u):
        y[scaled] = y1[scaled] * math.sqrt(max(u, 0.0))
        return energy_audit(t, y, p, *work)[0] - target

    u = 1.0
    for _ in range(4):
        m = miss(u)
        slope = (miss(u * (1 + 1e-6)) - m) / (u * 1e-6)
        u -= m / slope
    return math.sqrt(max(u, 0.0))


@dataclass
class Projection:
    """A jump from (t1, y1) by dt: the spins scaled by `scale`, the flows advanced to `flows`."""

    t1: float
    dt: float
    y1: np.ndarray
    scale: float
    flows: np.ndarray
    before: Burst
    scaled: np.ndarray  # the states scaled with the spin (_spin_scale)
    second: np.ndarray | None = None  # the output times of its second half, replayed by `finish`

    def replay(self, run, ts: np.ndarray, burst: Burst) -> None:
        """Emit samples at the times ts inside the jump: `burst`'s samples period after period,
        the spins on the projected speed (kinetic energy linear in time), the flows rising
        linearly from y1's to `flows`."""
        if not ts.size or not burst.ts.size:
            return
        t0, length = burst.t[0], burst.t[2] - burst.t[0]
        idx = np.clip(np.searchsorted(burst.ts, t0 + (ts - self.t1) % length), 0, burst.ts.size - 1)
        ys = burst.ys[idx].copy()
        frac = (ts - self.t1) / self.dt
        y1 = self.y1
        speed_now = y1[L.OMEGA] * np.sqrt(1.0 + (self.scale**2 - 1.0) * frac)
        trend = (burst.y[0][L.OMEGA], burst.y[2][L.OMEGA])
        speed_then = np.interp(burst.ts[idx], (t0, burst.t[2]), trend)
        ys[:, self.scaled] *= (speed_now / speed_then)[:, None]
        ys[:, FLOWS] = y1[FLOWS] + (self.flows - y1[FLOWS]) * frac[:, None]
        run.emit(ts, ys)

    def finish(self, run, after: Burst | None) -> None:
        """The second half from the burst after the jump (the one before where there is none),
        then the samples the run held meanwhile, in time order."""
        held, run.hold = run.hold, None
        self.replay(run, self.second, after or self.before)
        for t_s, y_s in held:
            run.emit(t_s, y_s)
