"""Whirl regime over time, runaway and a severity index (docs/assessment.md §7).

Each sample of each bearing is classified from a window of WINDOW_TURNS spin turns (at the drop
speed) centred on it, with the rules of the whole-run classifier
(`rotordrop.analysis.orbit.whirl`, docs/metrics.md) applied to the window: the contact share,
the orbit's net rotation relative to the inner ring, its rate against the spin and its
coherence. A forward whirl whose contact barely slips (normal-force-weighted slip speed below
the bore friction law's stiction speed) is locked to the ring: the rotor rolls with the inner
ring about the ring's axis.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..analysis import chunked
from ..analysis.orbit import (
    CONTACT_FRACTION_MOSTLY,
    WHIRL_REGIMES,
    steady_rotation,
    whirl_windows,
)
from ..output_registry import data_array
from .criteria import Check

__all__ = [
    "derive",
    "checks",
    "classify",
    "runaway",
    "REGIMES",
    "WINDOW_TURNS",
]

#: the regimes, in the order of their integer codes (flag_values 0..5)
REGIMES = WHIRL_REGIMES
FREE, BOUNCING, RUB, BACKWARD, FORWARD, LOCKED = range(len(REGIMES))
#: window length in spin turns at the drop speed (WINDOW_FALLBACK_S without spin)
WINDOW_TURNS = 8.0
WINDOW_FALLBACK_S = 0.01
#: a whirl turns the orbit by at least this many revolutions within a window
MIN_WINDOW_REVOLUTIONS = 0.5
#: a runaway: this many consecutive windows beyond a limit with growing peak forces ...
RUNAWAY_WINDOWS = 3
#: ... that grow by at least this share from the first window to the last
RUNAWAY_GROWTH = 0.1


def classify(t, x, y, spin, contact, slip, clearance, window, locked_slip):
    """Regime code per sample (REGIMES) of an orbit (x, y) relative to the inner ring [m], with
    the rotor spin [rad/s], contact flags, contact slip speed [m/s] and the radial clearance [m];
    `window` [s] the centred window, `locked_slip` [m/s] the slip below which a forward whirl is
    locked to the ring. Rules: docs/assessment.md §7."""
    if np.size(t) == 0:
        return np.zeros(0, dtype=np.int8)
    st = whirl_windows(t, x, y, spin, contact, slip, clearance, window)
    mostly = st["contact_share"] >= CONTACT_FRACTION_MOSTLY
    steady = steady_rotation(
        st["revolutions"], st["ratio"], st["coherence"], MIN_WINDOW_REVOLUTIONS
    )
    forward = np.where(st["mean_slip"] <= locked_slip, LOCKED, FORWARD)
    code = np.where(mostly, RUB, BOUNCING)
    code = np.where(mostly & steady, np.where(st["ratio"] < 0, BACKWARD, forward), code)
    return np.where(st["n_contact"] == 0, FREE, code).astype(np.int8)


def runaway(t, orbit_radius, penetration, force, orbit_limit, penetration_limit, window):
    """Runaway flag per sample. The record is cut into consecutive windows of `window` [s];
    the bearing runs away at the first run of RUNAWAY_WINDOWS consecutive windows that each
    hold a sample beyond a limit (orbit radius > `orbit_limit` or penetration >
    `penetration_limit`) and whose peak contact forces grow window to window, by at least
    RUNAWAY_GROWTH from the first to the last. The flag is 1 from the start of that run on: a
    single deep impact, or a whirl that stays beyond the limits with steady forces, is no
    runaway."""
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return np.zeros(0, dtype=np.int8)
    windows = _Windows(t[0], t[-1], window)
    windows.add(t, orbit_radius, penetration, force, orbit_limit, penetration_limit)
    return windows.flag(t)


class _Windows:
    """Per window of the runaway test (consecutive, `window` [s] long from t0): whether a
    sample is beyond a limit and the peak contact force, added block by block."""

    def __init__(self, t0, t_end, window):
        self.t0, self.window = float(t0), float(window)
        n_win = int(np.floor((t_end - t0) / window)) + 1
        self.exceeded, self.peak = np.zeros(n_win, dtype=bool), np.zeros(n_win)
        self._first = None  # start(), once known: the flag of every block needs it

    def index(self, t):
        return np.floor((np.asarray(t, dtype=float) - self.t0) / self.window).astype(int)

    def add(self, t, orbit_radius, penetration, force, orbit_limit, penetration_limit):
        beyond = (np.nan_to_num(orbit_radius) > orbit_limit) | (
            np.nan_to_num(penetration, nan=-1.0) > penetration_limit
        )
        k = self.index(t)
        self._first = None
        self.exceeded[k[beyond]] = True
        np.maximum.at(self.peak, k, np.nan_to_num(np.asarray(force, dtype=float)))

    def start(self):
        """The first window of the first runaway run, None if none."""
        m = RUNAWAY_WINDOWS
        for j in range(self.peak.size - m + 1):
            p = self.peak[j : j + m]
            if (
                self.exceeded[j : j + m].all()
                and np.all(np.diff(p) > 0)
                and p[-1] >= (1 + RUNAWAY_GROWTH) * p[0]
            ):
                return j
        return None

    def flag(self, t):
        if self._first is None:  # a Python loop over the windows: once, not once per block
            self._first = (self.start(),)
        (j,) = self._first
        return (self.index(t) >= (self.peak.size if j is None else j)).astype(np.int8)


def _window(scenario) -> float:
    w = scenario.drop.speed
    return WINDOW_TURNS * 2 * math.pi / w if w > 0 else WINDOW_FALLBACK_S


def _locked_slip(tb) -> float:
    """The bore friction law's speed below which its contact sticks (docs/laws.md)."""
    f = tb.friction.radial
    return f.stiction_speed if f.law == "adams" else f.regularisation_speed


_NEEDED = (
    "rotor_speed",
    "orbit_rel_x",
    "orbit_rel_y",
    "contact_radial",
    "slip_speed",
    "orbit_x",
    "orbit_y",
    "penetration_radial",
    "radial_force",
)


def _margin(ds, half: float) -> int:
    """Samples that cover `half` [s] of time anywhere in the run (its shortest step)."""
    step = chunked.fold(
        ds,
        [],
        lambda s, blk: min(s, np.min(np.diff(blk["time"]), initial=np.inf)),
        np.inf,
        margin=1,
    )
    return (
        ds.sizes["time"] if not step > 0 or not np.isfinite(step) else int(np.ceil(half / step)) + 1
    )


class _Runs:
    """A code per sample kept as runs (the first sample of each run and its code): the
    regimes change far less often than every sample, so memory follows the changes, not the
    run's length."""

    def __init__(self):
        self.starts, self.codes = [np.zeros(0, np.int64)], [np.zeros(0, np.int8)]

    def add(self, start: int, codes: np.ndarray) -> None:
        """The codes of samples start, start + 1, …, after those added before."""
        first = np.flatnonzero(np.diff(codes, prepend=np.int16(-1) if start == 0 else self._last))
        self.starts.append(start + first)
        self.codes.append(codes[first])
        self._last = codes[-1:].astype(np.int16)

    def done(self) -> None:
        self.starts, self.codes = np.concatenate(self.starts), np.concatenate(self.codes)

    def at(self, start: int, stop: int) -> np.ndarray:
        """The codes of samples [start, stop)."""
        return self.codes[np.searchsorted(self.starts, np.arange(start, stop), side="right") - 1]


def derive(ds, scenario) -> dict[str, xr.DataArray]:
    """`whirl_regime` (codes of REGIMES, CF flag attributes) and `whirl_runaway` (0/1), from the
    run read chunk by chunk (rotordrop.analysis.chunked): each block is classified with half a
    window of samples on either side, so the regimes equal those of the whole record. Both are
    built block by block (`chunked.blockwise`: lazy on a lazily read dataset) from the regimes'
    runs and the runaway windows, so no whole series is held."""
    n, nb = ds.sizes["time"], ds.sizes["bearing"]
    lim, window = scenario.limits, _window(scenario)
    bearings = (scenario.upper, scenario.lower)
    runs = [_Runs() for _ in bearings]
    t0, t_end = (float(ds["time"].isel(time=i).values) for i in (0, -1)) if n else (0.0, 0.0)
    windows = [_Windows(t0, t_end, window) for _ in bearings]
    margin = _margin(ds, window / 2) if n else 0
    for start, stop, blk in chunked.read_chunks(ds, _NEEDED, margin=margin):
        inner = slice(blk["offset"], blk["offset"] + stop - start)
        for b, tb in enumerate(bearings):
            c_r = tb.clearance.radial
            code = classify(
                blk["time"],
                blk["orbit_rel_x"][:, b],
                blk["orbit_rel_y"][:, b],
                blk["rotor_speed"],
                blk["contact_radial"][:, b],
                blk["slip_speed"][:, b],
                c_r,
                window,
                _locked_slip(tb),
            )
            runs[b].add(start, code[inner].astype(np.int8))
            radius = np.hypot(blk["orbit_x"][inner, b], blk["orbit_y"][inner, b])
            windows[b].add(
                blk["time"][inner],
                radius,
                blk["penetration_radial"][inner, b],
                blk["radial_force"][inner, b],
                lim.orbit_ratio * c_r,
                lim.penetration,
            )
    for r in runs:
        r.done()

    def regime(k, start, stop):
        return np.column_stack([r.at(start, stop) for r in runs]).reshape(stop - start, nb)

    def runaway(k, start, stop):
        t = np.asarray(ds["time"][start:stop].values, dtype=float)
        return np.column_stack([w.flag(t) for w in windows]).reshape(stop - start, nb)

    return _named(
        ds,
        chunked.blockwise(ds, regime, (nb,), np.int8),
        chunked.blockwise(ds, runaway, (nb,), np.int8),
        window,
    )


def _named(ds, regime, run, window):
    coords = {"time": ds["time"], "bearing": ds["bearing"]}
    return {
        "whirl_regime": data_array(
            "whirl_regime",
            regime,
            coords,
            flag_values=np.arange(len(REGIMES), dtype=np.int8),
            flag_meanings=" ".join(REGIMES),
            window_s=window,
        ),
        "whirl_runaway": data_array(
            "whirl_runaway",
            run,
            coords,
            flag_values=np.array([0, 1], dtype=np.int8),
            flag_meanings="no_runaway runaway",
        ),
    }


def checks(ds, scenario) -> list[Check]:
    """Per bearing: no runaway (value 1 once it runs away, limit 0). The severity index has no
    limit from the literature: it is reported (metrics), not checked."""
    if "whirl_runaway" not in ds.variables:
        ds = ds.assign(whirl_runaway=derive(ds, scenario)["whirl_runaway"])
    return [
        Check(
            "whirl_runaway",
            name,
            chunked.nanmax(ds, chunked.series("whirl_runaway", b)),
            0.0,
            "1",
            "max",
        )
        for b, name in enumerate(map(str, ds["bearing"].values))
    ]
