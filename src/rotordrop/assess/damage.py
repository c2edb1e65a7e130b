"""Rolling-contact fatigue damage of the touchdown bearings per drop (docs/assessment.md
§5).

Two kinds of stress cycles load a raceway during a drop:

- **over-rolling**: while the inner ring turns, the balls roll over both raceways. Per
  revolution of the inner ring, the damage of each raceway follows from the instantaneous
  ball loads by Lundberg–Palmgren in the form of ISO/TS 16281: the equivalent ball loads
  Q_ei = (mean Q³)^(1/3) (rotating inner ring) and Q_ee = (mean Q^(10/3))^(3/10) (stationary
  outer ring) against the raceways' dynamic capacities Q_ci, Q_ce, which ISO/TS 16281 derives
  from the bearing's catalogue rating C_r; Miner's rule sums over the revolutions;
- **load cycles on a standing contact**: an impact that loads and unloads a ball before the
  ring has rolled it on by a ball pitch (the first impacts hit a ring at rest) stresses one
  spot of each raceway. These cycles are counted by rainflow (ASTM E1049, the `rainflow`
  package) on each ball's load history and charged to that spot by the same capacity.

The raceways' damages combine as a Weibull series system (ISO/TS 16281: exponent e = 10/9)
into the bearing's damage per drop D; D = 1 is its L10 life, drops to L10 = 1/D. With a constant
load the damage is N/L10 exactly, N the inner-ring revolutions (tests/test_damage.py).
"""

from __future__ import annotations

import math
from array import array
from functools import cache

import numpy as np
import rainflow
import xarray as xr

from ..analysis import chunked
from ..bearings.catalogue import BearingData
from ..output_registry import data_array
from .criteria import Check

__all__ = [
    "derive",
    "checks",
    "raceway_capacities",
    "iso16281_capacities",
    "reference_ball_loads",
    "equivalent_loads",
    "rainflow_cycles",
    "bearing_damage",
    "WEIBULL_E",
    "REVOLUTIONS_PER_RATING",
]

#: Weibull slope exponent that combines the raceways' lives, point contact (ISO/TS 16281)
WEIBULL_E = 10.0 / 9.0
#: the basic rating life is counted in millions of revolutions (ISO 281)
REVOLUTIONS_PER_RATING = 1.0e6
#: life exponent of ball bearings, L = (C/P)^3 (ISO 281)
LIFE_EXPONENT = 3.0


def iso16281_capacities(bearing: BearingData) -> tuple[float, float]:
    """(Q_ci, Q_ce): the ball loads [N] for which the inner and the outer raceway of one row
    survive 1e6 inner-ring revolutions with 90 % reliability, from the catalogue C_r by the
    ISO/TS 16281 relations for radial ball bearings (i = 1 row):

        Q_ci = C_r / (0.407 Z cos^0.7 α) · [1 + (1.044 ρ^1.72 κ^0.41)^(10/3)]^0.3
        Q_ce = C_r / (0.389 Z cos^0.7 α) · [1 + (1.044 ρ^1.72 κ^0.41)^(−10/3)]^0.3

    with ρ = (1 − γ)/(1 + γ), γ = D_w cos α / d_m and κ = f_i (2 f_o − 1) / (f_o (2 f_i − 1))."""
    a, z = bearing.alpha0, bearing.Z
    g = bearing.gamma
    fi, fo = bearing.f_i, bearing.f_o
    ratio = (
        1.044 * ((1.0 - g) / (1.0 + g)) ** 1.72 * (fi * (2 * fo - 1) / (fo * (2 * fi - 1))) ** 0.41
    )
    base = bearing.C_r / (z * math.cos(a) ** 0.7)
    q_ci = base / 0.407 * (1.0 + ratio ** (10.0 / 3.0)) ** 0.3
    q_ce = base / 0.389 * (1.0 + ratio ** (-10.0 / 3.0)) ** 0.3
    return q_ci, q_ce


def reference_ball_loads(bearing: BearingData, radial_load: float, cage_angles) -> np.ndarray:
    """Ball loads (len(cage_angles), Z) of one row under ISO 281's reference load: a radial load
    on a bearing with zero clearance, Q_j = Q_max cos^1.5 ψ_j over the loaded half (ε = 0.5),
    Q_max such that the balls carry the load at each cage angle."""
    psi = (
        np.asarray(cage_angles, dtype=float)[:, None]
        + 2 * math.pi * np.arange(bearing.Z) / bearing.Z
    )
    c = np.cos(psi)
    shape = np.clip(c, 0.0, None) ** 1.5
    carried = np.sum(shape * c, axis=1) * math.cos(bearing.alpha0)
    return shape * (radial_load / carried)[:, None]


@cache
def raceway_capacities(bearing: BearingData) -> tuple[float, float]:
    """(Q_ci, Q_ce) [N] of ISO/TS 16281 (`iso16281_capacities`) scaled by one factor so that
    the reference load of ISO 281 (`reference_ball_loads`, averaged over a ball pitch of cage
    angles) gives this model exactly the catalogue life L10 = (C_r/P)³ · 1e6 revolutions.
    Unscaled, ISO/TS 16281 gives that life to within its own rounding (1–4 % for the catalogue
    bearings)."""
    q_ci, q_ce = iso16281_capacities(bearing)
    q = reference_ball_loads(
        bearing, bearing.C_r, np.linspace(0, 2 * math.pi / bearing.Z, 256, endpoint=False)
    )
    q_ei, q_ee = equivalent_loads(q)
    r_i, r_e = np.mean((q_ei / q_ci) ** LIFE_EXPONENT), np.mean((q_ee / q_ce) ** LIFE_EXPONENT)
    damage_per_rating = (r_i**WEIBULL_E + r_e**WEIBULL_E) ** (1 / WEIBULL_E)  # at P = C_r: 1
    scale = damage_per_rating ** (1 / LIFE_EXPONENT)
    return q_ci * scale, q_ce * scale


def equivalent_loads(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q_ei, Q_ee) of ball loads q (..., Z) [N]: the cubic mean for the rotating inner ring and
    the 10/3 mean for the stationary outer ring (ISO/TS 16281), NaN balls left out."""
    q = np.nan_to_num(np.clip(q, 0.0, None), nan=0.0)
    return np.mean(q**3, axis=-1) ** (1 / 3), np.mean(q ** (10 / 3), axis=-1) ** 0.3


def _turning_points(x: np.ndarray) -> np.ndarray:
    """Indices of the first, last and every local extremum of x (plateaus kept once): all
    rainflow needs, found with numpy before the package's Python loop."""
    if x.size < 3:
        return np.arange(x.size)
    d = np.diff(x)
    nz = np.flatnonzero(d != 0)
    if nz.size == 0:
        return np.array([0, x.size - 1])
    s = np.sign(d[nz])
    turn = nz[1:][s[1:] != s[:-1]]  # the first step of each new direction starts at a turn
    return np.unique(np.concatenate(([0], turn, [x.size - 1])))


def rainflow_cycles(x, keep=None) -> np.ndarray:
    """Rainflow cycles of the series x (ASTM E1049, `rainflow.extract_cycles`): rows of
    (range, mean, count, start index, end index), count 1 for a full cycle and 0.5 for a half
    cycle, indices into x; with `keep(start, end)`, only the cycles it accepts (filtered as
    the package yields them: a long record's cycles are never all held)."""
    x = np.asarray(x, dtype=float)
    idx = _turning_points(x)
    rows = [
        (r, m, c, idx[i0], idx[i1])
        for r, m, c, i0, i1 in rainflow.extract_cycles(x[idx])
        if keep is None or keep(idx[i0], idx[i1])
    ]
    return np.array(rows, dtype=float).reshape(-1, 5)


class _Carry:
    """The state after a block's last sample, carried to the next: its time, ring speed and
    angle, each raceway's rate and cumulative over-rolling damage."""

    def __init__(self, t, w, angle, rates, rolling):
        self.t, self.w, self.angle, self.rates, self.rolling = t, w, angle, rates, rolling


def _continued(first, values, prev):
    """`values` (the block's samples) behind the previous block's last sample `prev` (None for
    the first block: `first` is the block's own first value)."""
    return np.concatenate(([first if prev is None else prev], values))


def _running(start, steps):
    """A cumulative sum over the block's samples that continues `start` (the value at the
    previous sample; 0 before the first): one sequential chain over the whole record."""
    return np.cumsum(np.concatenate(([start], steps)))


class _Bearing:
    """The damage of one bearing (docs/assessment.md §5), computed from its record block by
    block: the over-rolling terms are running sums carried from block to block (`_Carry`), the
    standing-contact cycles come from each ball's rainflow over its turning points, fed to the
    package block by block, of which only the standing ones (and the package's residue) are
    kept. `blocks()` returns a fresh iterator of (t, ring_speed, ball_loads) blocks in order."""

    def __init__(self, bearing: BearingData, rows: int, columns: int):
        self.z, g = bearing.Z, bearing.gamma
        self.rows, self.every = rows, columns == 1
        q_ci, q_ce = raceway_capacities(bearing)
        #: (row, Q_c, roll factor, over-rollings per revolution) of each raceway, in row order
        self.raceways = [
            (r, q_c, roll, u)
            for r in range(rows)
            for q_c, roll, u in zip(
                (q_ci, q_ce),
                (0.5 * (1 + g), 0.5 * (1 - g)),
                (0.5 * self.z * (1 + g), 0.5 * self.z * (1 - g)),
            )
        ]
        # a standing cycle turns the ring by less than a ball pitch over the smaller roll factor
        self.max_turn = 2 * math.pi / self.z / (0.5 * (1 - g))

    def _row(self, q, r):
        return q if self.every else q[:, r * self.z : (r + 1) * self.z]

    def _advance(self, carry, t, w, q):
        """(ring angle (n,), rolling damage per raceway, the carry after the block)."""
        w = np.nan_to_num(np.asarray(w, dtype=float), nan=0.0)
        tt = _continued(t[0], t, None if carry is None else carry.t)
        ww = _continued(w[0], w, None if carry is None else carry.w)
        dtheta = np.diff(tt) * 0.5 * (ww[1:] + ww[:-1])
        if carry is None:  # the first sample has no step before it
            dtheta = dtheta[1:]
        angle = _running(0.0 if carry is None else carry.angle, dtheta)
        revs = np.abs(dtheta) / (2 * math.pi)
        rates, rolling = [], []
        for k, (r, q_c, _, _) in enumerate(self.raceways):
            q_e = equivalent_loads(self._row(q, r))[0 if k % 2 == 0 else 1]
            rate = (q_e / q_c) ** LIFE_EXPONENT / REVOLUTIONS_PER_RATING  # per revolution
            rr = rate if carry is None else np.concatenate(([carry.rates[k]], rate))
            rolling.append(
                _running(
                    0.0 if carry is None else carry.rolling[k], revs * 0.5 * (rr[1:] + rr[:-1])
                )
            )
            rates.append(rate)
        if carry is not None:  # drop the previous block's last sample
            angle, rolling = angle[1:], [x[1:] for x in rolling]
        after = _Carry(t[-1], w[-1], angle[-1], [x[-1] for x in rates], [x[-1] for x in rolling])
        return angle, rolling, after

    def scan(self, blocks):
        """Pass 1: the carry at the start of each block, and each load column's standing cycles
        as rows (end sample, range, count, ring turn from start to end)."""
        carries, carry = [], None
        for t, w, q in blocks():
            carries.append(carry)
            carry = self._advance(carry, t, w, q)[2]
        columns = 1 if self.every else self.rows * self.z
        return carries, [self._standing_cycles(blocks, j) for j in range(columns)]

    def _standing_cycles(self, blocks, j):
        meta = {}  # turning point -> (sample, ring angle), while the rainflow may still use it

        def turning_values():
            carry, prev, sign, n_tp, start = None, None, 0.0, 0, 0
            for t, w, q in blocks():
                angle, _, after = self._advance(carry, t, w, q)
                x = np.nan_to_num(q[:, j], nan=0.0)
                if prev is None:  # the record's first sample is a turning point
                    meta[0], n_tp = (0, angle[0]), 1
                    yield x[0]
                    xs, angles, base = x, angle, start
                else:
                    xs = np.concatenate(([prev[0]], x))
                    angles, base = np.concatenate(([prev[1]], angle)), start - 1
                steps = np.diff(xs)
                nz = np.flatnonzero(steps != 0)
                s = np.sign(steps[nz])
                turn = nz[s != np.concatenate(([sign or s[0]], s[:-1]))] if nz.size else nz
                for m in turn:
                    meta[n_tp] = (base + int(m), angles[m])
                    n_tp += 1
                    yield xs[m]
                if nz.size:
                    sign = s[-1]
                prev, carry, start = (x[-1], angle[-1]), after, start + t.size
            if start > 1:  # and its last
                meta[n_tp] = (start - 1, prev[1])
                yield prev[0]

        # a flat array, 32 B per cycle (a list of tuples took ~150 B): a ring locked to its whirl
        # has ~0.1 standing cycles per sample (docs/coastdown.md, "Memory")
        rows = array("d")
        for rng, _, count, i0, i1 in rainflow.extract_cycles(turning_values()):
            (_, a0), (s1, a1) = meta[i0], meta[i1]
            if abs(a1 - a0) < self.max_turn:
                rows.extend((s1, rng, count, abs(a1 - a0)))
            meta.pop(i0, None)  # a counted cycle leaves the package's stack: its start always,
            if count == 1.0:  # its end too when it is a full cycle
                meta.pop(i1, None)
        return np.frombuffer(rows, dtype=float).reshape(-1, 4)

    def block(self, carry, cycles, start, t, w, q):
        """Pass 2: the cumulative damage (n,) of the block of samples from `start` on."""
        _, rolling, _ = self._advance(carry, t, w, q)
        index = start + np.arange(t.size)
        total = np.zeros(t.size)
        pitch = 2 * math.pi / self.z
        for k, (r, q_c, roll, u) in enumerate(self.raceways):
            balls = [cycles[0]] if self.every else cycles[r * self.z : (r + 1) * self.z]
            worst = np.zeros(t.size)
            for cyc in balls:
                keep = cyc[:, 3] * roll < pitch
                d = cyc[keep, 2] * (cyc[keep, 1] / q_c) ** LIFE_EXPONENT
                d /= u * REVOLUTIONS_PER_RATING
                ends, inverse = np.unique(cyc[keep, 0].astype(int), return_inverse=True)
                cum = np.concatenate(([0.0], np.cumsum(np.bincount(inverse, weights=d))))
                worst = np.maximum(worst, cum[np.searchsorted(ends, index, side="right")])
            total += (rolling[k] + worst) ** WEIBULL_E
        return total ** (1.0 / WEIBULL_E)


def bearing_damage(t, ring_speed, ball_loads, bearing: BearingData, rows: int) -> np.ndarray:
    """Cumulative fatigue damage (n,) of one bearing over the record, 1 = its L10 life.

    t [s], ring_speed [rad/s] (n,), ball_loads [N] (n, rows · Z) with ball j of row r at
    column r · Z + j, or (n, 1): every ball of every row carries that load. The outer ring
    stands still. Each row has an inner and an outer raceway; each raceway's damage is its
    over-rolling damage plus the standing-contact damage of its worst spot; the raceways
    combine as (Σ D_k^e)^(1/e), e = 10/9. (The record as one block of `_Bearing`, which
    `derive` feeds block by block.)"""
    t = np.asarray(t, dtype=float)
    ball_loads = np.asarray(ball_loads, dtype=float)
    if not t.size:
        return np.zeros(0)
    model = _Bearing(bearing, rows, ball_loads.shape[1])
    carries, cycles = model.scan(lambda: iter([(t, ring_speed, ball_loads)]))
    return model.block(carries[0], cycles, 0, t, ring_speed, ball_loads)


def _load_names(ds):
    return ("ring_speed", "ball_load" if "ball_load" in ds.variables else "max_ball_load")


def _read(block, b: int, balls: int):
    """(t, ring speed, ball loads) of bearing b in a block of chunked.read_chunks: the stored
    per-ball loads (n, balls), or else (n, 1), every ball at the bearing's largest ball load
    (an upper bound: every over-rolling and every standing-contact cycle at the peak load)."""
    q = (
        block["ball_load"][:, b, :balls]
        if "ball_load" in block
        else block["max_ball_load"][:, b, None]
    )
    return block["time"], block["ring_speed"][:, b], q


def _bearings(scenario):
    return [
        (tb, tb.data, 2 if tb.arrangement == "pair" else 1)
        for tb in (scenario.upper, scenario.lower)
    ]


def derive(ds, scenario) -> dict[str, xr.DataArray]:
    """`fatigue_damage` (time, bearing): the cumulative damage of each bearing (1 = L10). A
    bearing on a `rigid` or `lumped` support has no ball loads: NaN. The record is read block
    by block (rotordrop.analysis.chunked) twice: the carries and the standing cycles, then the
    series; on a lazily read (dask) dataset the series is lazy, one task per block of the
    dataset's own chunks, computed where it is written (dask is imported only then)."""
    nb = ds.sizes["bearing"]
    size = chunked.block_size(ds)  # the blocks of chunked.blockwise below: a carry per block
    names = _load_names(ds)
    bearings, sources = [], []
    for b, (tb, data, rows) in enumerate(_bearings(scenario)):
        if tb.support != "balls":
            sources.append("none (no ball set)")
            continue
        balls = rows * data.Z
        model = _Bearing(data, rows, balls if names[1] == "ball_load" else 1)

        def blocks(b=b, balls=balls):
            return (_read(blk, b, balls) for _, _, blk in chunked.read_chunks(ds, names, size))

        bearings.append((b, balls, model, *model.scan(blocks)))
        sources.append("ball_load" if names[1] == "ball_load" else "max_ball_load (upper bound)")

    def part(k, start, stop):
        ((_, _, blk),) = chunked.read_chunks(ds.isel(time=slice(start, stop)), names, stop - start)
        out = np.full((stop - start, nb), np.nan)
        for b, balls, model, carries, cycles in bearings:
            out[:, b] = model.block(carries[k], cycles, start, *_read(blk, b, balls))
        return out

    out = chunked.blockwise(ds, part, (nb,))
    coords = {"time": ds["time"], "bearing": ds["bearing"]}
    return {
        "fatigue_damage": data_array("fatigue_damage", out, coords, load_source="; ".join(sources))
    }


def checks(ds, scenario) -> list[Check]:
    """Per bearing on balls: drops to L10 = 1 / (damage per drop) ≥ limits.required_drops."""
    damage = (
        ds["fatigue_damage"]
        if "fatigue_damage" in ds.variables
        else derive(ds, scenario)["fatigue_damage"]
    )
    out = []
    for b, name in enumerate(map(str, ds["bearing"].values)):
        d = float(damage.isel(time=-1, bearing=b))
        if math.isnan(d):
            continue
        drops = math.inf if d == 0 else 1.0 / d
        out.append(
            Check("drops_to_l10", name, drops, float(scenario.limits.required_drops), "1", "min")
        )
    return out
