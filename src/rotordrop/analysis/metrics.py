"""Summary metrics of a drop run (docs/metrics.md §2).

:func:`summarize` turns a result :class:`xarray.Dataset` (the contract in
``docs/dev/contracts.md``) into a flat, JSON-serialisable dict; every key carries its unit as
a suffix (``_N``, ``_m``, ``_s``, ``_J``, ``_Pa``, ``_rad_s``; none for dimensionless numbers,
flags and strings). Every metric is one :class:`Metric` of the registry :data:`METRICS` (key,
unit, definition, function); :func:`metric_definitions` gives the definitions (for the docs,
``summary.json`` and the report), and the paper study reports registry metrics
(:data:`PAPER_METRICS`) under its own names. The full rules are in ``docs/metrics.md``.

Missing inputs (a variable, a bearing, an attr, a run too short for a window) give ``None``
rather than an error, so a partial result (``SolverError.partial``) can still be summarised.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ..assess.thermal import NODES as THERMAL_NODES
from ..assess.thermal import SOURCES as HEAT_SOURCES
from ..solve.stepping import ENERGY_POWER_FLOOR
from . import chunked
from .orbit import MIN_SPIN, WHIRL_REGIMES, WhirlSums, fit_ellipse_blocks

__all__ = [
    "Metric",
    "METRICS",
    "PAPER_METRICS",
    "PAPER_ONLY_METRICS",
    "REGISTRY",
    "compute",
    "metric",
    "summarize",
    "metric_definitions",
    "BEARINGS",
    "MEAN_AXIAL_FROM_S",
    "SETTLED_FRACTION",
    "DEPTH_WINDOW_S",
    "SPINUP_FRACTION",
    "PENETRATION_SUSPECT_FRACTION",
    "ENERGY_TARGET",
]

BEARINGS = ("upper", "lower")

#: start of the window of ``mean_axial_force_after_0p1s_N`` [s]
MEAN_AXIAL_FROM_S = 0.1
#: share of the run (at its end) averaged for ``settled_axial_force_N``
SETTLED_FRACTION = 0.10
#: window of ``axial_depth_amplitude_0p2_0p5s_m`` [s]
DEPTH_WINDOW_S = (0.2, 0.5)
#: ring spin-up: ring_speed reaches this fraction of rotor_speed, and at least MIN_SPIN (a rotor
#: that does not spin, dropped at drop.speed = 0, spins no ring up)
SPINUP_FRACTION = 0.9
#: a penetration beyond this fraction of its clearance flags the run as suspect
PENETRATION_SUSPECT_FRACTION = 0.10
#: the fast solver tier's energy target: energy_residual_relative at most this (docs/solver.md
#: §5); a run beyond it is flagged, and `rotordrop verify` fails on it
ENERGY_TARGET = 1e-3
#: the headline metrics, shown first: the ensemble's spread beside its checks, the study report's
#: plots over the swept axes (each a key of METRICS below)
KEY_METRICS = (
    "peak_axial_force_N",
    "peak_radial_force_upper_N",
    "peak_radial_force_lower_N",
    "max_hertz_pressure_upper_Pa",
    "max_hertz_pressure_lower_Pa",
    "orbit_max_radius_upper_m",
)
#: share of the run (at its end) averaged for ``late_housing_force_axial_*_N`` (paper study)
LATE_HOUSING_FRACTION = 0.20

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz


# --------------------------------------------------------------------------------------
# definitions
# --------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------


def _jsonable(v: Any) -> Any:
    """Python scalar for JSON: floats (NaN/inf -> None), ints, bools, strings, None."""
    if v is None:
        return None
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        f = float(v)
        return f if math.isfinite(f) else None
    if isinstance(v, (str, np.str_)):
        return str(v)
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.ndim == 0:
        return _jsonable(v.item())
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f if math.isfinite(f) else None


def _labels(da):
    out = []
    for s in np.asarray(da["bearing"].values).tolist():
        out.append(s.decode("utf-8", "replace") if isinstance(s, bytes) else str(s))
    return out


def _where(ds, name, bearing=None):
    """(True, bearing index or None) if `name` is a series over time of `ds` (at `bearing`),
    else (False, None): a missing variable or bearing gives None metrics."""
    if name not in ds.variables:
        return False, None
    da = ds[name]
    if bearing is None:
        return "bearing" not in da.dims, None
    if "bearing" not in da.dims or bearing not in _labels(da):
        return False, None
    return True, _labels(da).index(bearing)


def _series(ds, name, bearing=None):
    """`name` at `bearing` as a chunked.Of, or None if the variable or the bearing is missing."""
    found, b = _where(ds, name, bearing)
    return chunked.series(name, b) if found else None


def _reduce(reduction, ds, name, bearing=None, **kw):
    """`reduction` (of rotordrop.analysis.chunked) of `name` at `bearing`, chunk by chunk; None
    if the variable or the bearing is missing."""
    f = _series(ds, name, bearing)
    return None if f is None else reduction(ds, f, **kw)


def _scalar_var(ds, name, bearing):
    if name not in ds.variables:
        return None
    da = ds[name]
    if "bearing" in da.dims:
        labels = _labels(da)
        if bearing not in labels:
            return None
        da = da.isel(bearing=labels.index(bearing))
    v = np.asarray(da.values, dtype=float)
    return float(v.ravel()[0]) if v.size else None


def _flag(a):
    return np.nan_to_num(np.asarray(a, dtype=float), nan=0.0) > 0.5


def _is_set(f):
    return chunked.Of(f.names, lambda block: _flag(f(block)))


def _sample_time(ds, i):
    return float(ds["time"].isel(time=i).values)


def _crossing_time(ds, g, i):
    """Time where g (a chunked.Of) crosses 0 upward between samples i-1 and i
    (g[i-1] < 0 <= g[i]), linear interpolation; t[i] if not bracketed."""
    if i <= 0:
        return _sample_time(ds, i)
    g0, g1 = chunked.at(ds, g, i - 1), chunked.at(ds, g, i)
    t0, t1 = _sample_time(ds, i - 1), _sample_time(ds, i)
    if np.isfinite(g0) and np.isfinite(g1) and g0 < 0 <= g1 and g1 > g0:
        return float(t0 + (0.0 - g0) / (g1 - g0) * (t1 - t0))
    return float(t1)


def _first_contact(ds, kind, bearing):
    """(time, index) of the bearing's first `kind` contact, or None: the zero crossing of
    penetration_<kind> before the first sample with contact_<kind> set (linear interpolation;
    the sample time without a penetration)."""
    flag = _series(ds, f"contact_{kind}", bearing)
    i = None if flag is None else chunked.first_index(ds, _is_set(flag))
    if i is None:
        return None
    pen = _series(ds, f"penetration_{kind}", bearing)
    return (_sample_time(ds, i) if pen is None else _crossing_time(ds, pen, i)), i


# --------------------------------------------------------------------------------------
# summary
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Metric:
    """One summary metric: its key (unit suffix included), its unit ("" for dimensionless
    numbers, flags and strings), its one-line definition and the function that computes it
    from a :class:`_Run` (the dataset plus the intermediates several metrics share)."""

    key: str
    unit: str
    definition: str
    compute: Callable[[_Run], Any]


class _Bearing:
    """One bearing's reductions and the intermediates of its metrics (computed once). Every
    series is reduced chunk by chunk (rotordrop.analysis.chunked): none is held whole."""

    def __init__(self, run: _Run, b: str):
        self.run, self.b = run, b
        ds = run.ds
        self.ox, self.oy = _series(ds, "orbit_x", b), _series(ds, "orbit_y", b)
        self.clearance = _scalar_var(ds, "radial_clearance", b)

    def series(self, name):
        return _series(self.run.ds, name, self.b)

    def series_max(self, name):
        return _reduce(chunked.nanmax, self.run.ds, name, self.b)

    def series_last(self, name):
        return _reduce(chunked.last, self.run.ds, name, self.b)

    @cached_property
    def pen_axial(self):
        return self.series_max("penetration_axial")

    @cached_property
    def pen_radial(self):
        return self.series_max("penetration_radial")

    def node_max(self, node):
        """Maximum over time of temperature(bearing, node) (None without temperatures)."""
        ds = self.run.ds
        if "temperature" not in ds.variables or "node" not in ds.coords:
            return None
        da = ds["temperature"]
        nodes = [str(x) for x in da["node"].values]
        if node not in nodes or self.b not in _labels(da):
            return None
        t = ds.assign(temperature=da.transpose("time", "bearing", "node"))
        b, k = _labels(da).index(self.b), nodes.index(node)
        return chunked.nanmax(
            t, chunked.Of(["temperature"], lambda blk: blk["temperature"][:, b, k])
        )

    def _orbit_of(self, fn):
        ox, oy = self.ox, self.oy
        return chunked.Of(ox.names + oy.names, lambda blk: fn(ox(blk), oy(blk)))

    @cached_property
    def ellipse(self):
        """Ellipse fitted to the orbit from the first contact of any kind (None without orbit)."""
        if self.ox is None or self.oy is None:
            return None
        ox, oy = self.ox, self.oy
        part = self.run.ds.isel(time=slice(self.run.i_fit, None))

        def blocks():
            for _, _, blk in chunked.read_chunks(part, ox.names + oy.names):
                yield ox(blk), oy(blk)

        return fit_ellipse_blocks(blocks)

    def orbit_max_radius(self):
        if self.ox is None or self.oy is None:
            return None
        return chunked.nanmax(self.run.ds, self._orbit_of(np.hypot))

    @cached_property
    def whirl(self):
        """Whirl of the orbit relative to the inner ring (fallback: the housing), or None:
        :func:`rotordrop.analysis.orbit.whirl`, summed chunk by chunk."""
        run = self.run
        wx, wy = self.series("orbit_rel_x"), self.series("orbit_rel_y")
        if wx is None or wy is None:
            wx, wy = self.ox, self.oy
        c_rad = self.series("contact_radial")
        if (
            wx is None
            or wy is None
            or run.rotor_speed is None
            or (c_rad is None and self.clearance is None)
        ):
            return None
        clearance = self.clearance
        if c_rad is not None:
            contact = _is_set(c_rad)
        else:
            contact = chunked.Of(
                wx.names + wy.names,
                lambda blk: np.nan_to_num(np.hypot(wx(blk), wy(blk)), nan=-np.inf) >= clearance,
            )
        sums = WhirlSums(clearance)
        i0 = chunked.first_index(run.ds, contact)
        if i0 is None:
            return sums.result()
        spin = run.rotor_speed
        names = set(wx.names + wy.names + contact.names + spin.names)

        def step(_, blk):
            sums.add(blk["time"], wx(blk), wy(blk), contact(blk), spin(blk))

        chunked.fold(run.ds, names, step, start=i0)
        return sums.result()

    def whirl_value(self, key):
        return None if self.whirl is None else self.whirl[key]

    def spinup_time(self):
        """From the bearing's first contact (interpolated, earliest of axial and radial) to the
        first time ring_speed reaches SPINUP_FRACTION of rotor_speed and MIN_SPIN (interpolated)."""
        ds, rotor_speed, ring_speed = self.run.ds, self.run.rotor_speed, self.series("ring_speed")
        starts = [s for kind in ("axial", "radial") if (s := _first_contact(ds, kind, self.b))]
        if not (starts and ring_speed is not None and rotor_speed is not None):
            return None
        t_b, i_b = min(starts)

        def gap(blk):
            w = rotor_speed(blk)
            sgn = np.sign(w)
            sgn[sgn == 0] = 1.0
            return ring_speed(blk) * sgn - np.maximum(SPINUP_FRACTION * np.abs(w), MIN_SPIN)

        g = chunked.Of(ring_speed.names + rotor_speed.names, gap)
        hit = chunked.Of(g.names, lambda blk: np.nan_to_num(g(blk), nan=-np.inf) >= 0)
        j = chunked.first_index(ds, hit, start=i_b)
        if j is None:
            return None
        tj = t_b if j == i_b else _crossing_time(ds, g, j)
        return max(0.0, tj - t_b)

    def penetration_suspect(self):
        pa, pr, ax_clear = self.pen_axial, self.pen_radial, self.run.axial_clearance
        checks = []
        if pr is not None and self.clearance is not None and self.clearance > 0:
            checks.append(pr > PENETRATION_SUSPECT_FRACTION * self.clearance)
        if pa is not None and ax_clear is not None and ax_clear > 0:
            checks.append(pa > PENETRATION_SUSPECT_FRACTION * ax_clear)
        return bool(any(checks)) if checks else None

    def first_impact_axial_force(self):
        """Maximum of this bearing's axial force over its first contact episode (force > 0)."""
        ds, fa = self.run.ds, self.series("axial_force")
        if fa is None or not self.run.n:
            return None
        i0 = chunked.first_index(ds, chunked.Of(fa.names, lambda blk: fa(blk) > 0))
        if i0 is None:
            return 0.0
        i1 = chunked.first_index(ds, chunked.Of(fa.names, lambda blk: fa(blk) <= 0), start=i0)
        return chunked.nanmax(ds, fa, start=i0, stop=i1)

    def late_mean(self, name):
        """Time average of a series over the last LATE_HOUSING_FRACTION of the run."""
        run, f = self.run, self.series(name)
        if f is None or not run.n or chunked.nanmax(run.ds, f) is None:
            return None
        return chunked.time_mean(
            run.ds, f, run.t_end - LATE_HOUSING_FRACTION * (run.t_end - run.t_start)
        )


class _Run:
    """A result dataset and the intermediates several metrics share (computed once)."""

    def __init__(self, ds):
        self.ds = ds
        self.n = int(ds.sizes.get("time", 0))
        self.t_end = _sample_time(ds, -1) if self.n else float("nan")
        self.t_start = _sample_time(ds, 0) if self.n else float("nan")
        self.rotor_speed = _series(ds, "rotor_speed")
        ax_clear = ds.attrs.get("axial_clearance_m")
        self.axial_clearance = float(ax_clear) if ax_clear is not None else None
        self._bearings: dict[str, _Bearing] = {}

    def bearing(self, b: str) -> _Bearing:
        if b not in self._bearings:
            self._bearings[b] = _Bearing(self, b)
        return self._bearings[b]

    @cached_property
    def axial_force(self):
        """Axial contact force summed over the bearings, a chunked.Of (None without it)."""
        if "axial_force" not in self.ds.variables:
            return None
        if "bearing" not in self.ds["axial_force"].dims:
            return chunked.series("axial_force")
        return chunked.Of(["axial_force"], lambda blk: np.nansum(blk["axial_force"], axis=1))

    @cached_property
    def i_fit(self) -> int:
        """First sample with a contact of any kind at any bearing (0 without contact)."""
        flags = [
            f
            for name in ("contact_axial", "contact_radial")
            for b in BEARINGS
            if (f := _series(self.ds, name, b)) is not None
        ]
        if not flags:
            return 0
        names = sorted({n for f in flags for n in f.names})
        any_contact = chunked.Of(names, lambda blk: np.any([_flag(f(blk)) for f in flags], axis=0))
        i_any = chunked.first_index(self.ds, any_contact)
        return 0 if i_any is None else i_any

    def first_axial_contact_time(self):
        first = _first_contact(self.ds, "axial", "upper")
        return None if first is None else first[0]

    def mean_axial_force_after(self, t_from):
        fax = self.axial_force
        return (
            chunked.time_mean(self.ds, fax, t_from)
            if (fax is not None and self.n and self.t_end >= t_from)
            else None
        )

    def settled_axial_force(self):
        fax = self.axial_force
        if fax is None or not self.n:
            return None
        t_from = self.t_end - SETTLED_FRACTION * (self.t_end - self.t_start)
        return chunked.time_mean(self.ds, fax, t_from)

    def max_axial_displacement(self):
        zmin = _reduce(chunked.nanmin, self.ds, "rotor_z")
        return None if zmin is None else max(0.0, -zmin)

    def depth_amplitude(self):
        z = _series(self.ds, "rotor_z")
        lo, hi = DEPTH_WINDOW_S
        if z is None or not self.n:
            return None
        tol = 1e-9
        if self.t_start <= lo + tol and self.t_end >= hi - tol:
            inside = chunked.Of(
                z.names,
                lambda blk: np.where(
                    (blk["time"] >= lo - tol) & (blk["time"] <= hi + tol), z(blk), np.nan
                ),
            )
            top = chunked.nanmax(self.ds, inside)
            if top is not None:
                return float(top - chunked.nanmin(self.ds, inside))
        return None

    def heat_residual_relative(self):
        ds = self.ds
        if not self.n or any(k not in ds.variables for k in ("heat_residual", *HEAT_SOURCES)):
            return None
        heat_in = sum(
            float(np.nansum(ds[k].isel(time=-1).values - ds[k].isel(time=0).values))
            for k in HEAT_SOURCES
        )
        res = chunked.nanmax(
            ds, chunked.Of(["heat_residual"], lambda blk: np.abs(blk["heat_residual"]))
        )
        return res / heat_in if (res is not None and heat_in > 0) else None

    def energy_residual_relative(self):
        diss = _reduce(chunked.last, self.ds, "energy_dissipated")
        res = _series(self.ds, "energy_residual")
        res_max = (
            chunked.nanmax(self.ds, chunked.Of(res.names, lambda blk: np.abs(res(blk))))
            if res is not None
            else None
        )
        if res_max is None or diss is None or not self.n:
            return None
        # at least the dissipation of the audit's floor power over the run: a drop that has not
        # touched yet dissipates ~1e-27 J, and its rounding-level residual over that is no ratio
        scale = max(diss, ENERGY_POWER_FLOOR * (self.t_end - self.t_start))
        return res_max / scale if scale > 0 else None


def _per_bearing(b: str) -> list[Metric]:
    def on(fn):
        return lambda run: fn(run.bearing(b))

    return [
        Metric(
            f"peak_radial_force_{b}_N",
            "N",
            f"maximum of radial_force({b}) over time",
            on(lambda x: x.series_max("radial_force")),
        ),
        Metric(
            f"orbit_max_radius_{b}_m",
            "m",
            f"maximum over time of hypot(orbit_x, orbit_y) at the {b} bearing plane "
            "(relative to the housing centre line)",
            on(lambda x: x.orbit_max_radius()),
        ),
        Metric(
            f"orbit_major_{b}_m",
            "m",
            f"full major axis of the least-squares ellipse fitted to orbit_x/y({b}) "
            "from the first contact of any kind at any bearing to the end (whole run if "
            "there is no contact)",
            on(lambda x: x.ellipse and x.ellipse["major"]),
        ),
        Metric(
            f"orbit_minor_{b}_m",
            "m",
            f"full minor axis of the same ellipse fit ({b})",
            on(lambda x: x.ellipse and x.ellipse["minor"]),
        ),
        Metric(
            f"ring_spinup_time_{b}_s",
            "s",
            f"time from the {b} bearing's first contact (earliest of its axial and "
            "radial contacts, each at its interpolated penetration zero crossing) until "
            f"ring_speed({b}) first reaches 90 % of rotor_speed, and at least 1 rad/s "
            "(interpolated crossing; None if never or no contact)",
            on(lambda x: x.spinup_time()),
        ),
        Metric(
            f"whirl_{b}",
            "",
            f"whirl type of orbit_rel({b}) after its first radial contact: none / "
            "bouncing / forward / backward / rub (rules in docs/metrics.md)",
            on(lambda x: x.whirl_value("type")),
        ),
        Metric(
            f"whirl_frequency_ratio_{b}",
            "",
            f"mean rate of the unwrapped polar angle of orbit_rel({b}) after its first "
            "radial contact divided by the mean spin speed there (signed; + = with the "
            "spin; None without contact)",
            on(lambda x: x.whirl_value("frequency_ratio")),
        ),
        Metric(
            f"contact_fraction_{b}",
            "",
            f"time share of contact_radial({b}) = 1 from its first radial contact to the "
            "end of the run (0 if never)",
            on(lambda x: x.whirl_value("contact_fraction")),
        ),
        Metric(
            f"max_ball_load_{b}_N",
            "N",
            f"maximum of max_ball_load({b}) over time",
            on(lambda x: x.series_max("max_ball_load")),
        ),
        Metric(
            f"max_hertz_pressure_{b}_Pa",
            "Pa",
            f"maximum of max_hertz_pressure({b}) over time",
            on(lambda x: x.series_max("max_hertz_pressure")),
        ),
        Metric(
            f"friction_energy_{b}_J",
            "J",
            f"friction_energy({b}) at the end of the run",
            on(lambda x: x.series_last("friction_energy")),
        ),
        Metric(
            f"peak_housing_force_axial_{b}_N",
            "N",
            f"maximum of housing_force_axial({b}) over time (positive downward)",
            on(lambda x: x.series_max("housing_force_axial")),
        ),
        Metric(
            f"peak_housing_force_radial_{b}_N",
            "N",
            f"maximum of housing_force_radial({b}) over time",
            on(lambda x: x.series_max("housing_force_radial")),
        ),
        Metric(
            f"max_penetration_axial_{b}_m",
            "m",
            f"maximum of penetration_axial({b}) over time (negative = never touched)",
            on(lambda x: x.pen_axial),
        ),
        Metric(
            f"max_penetration_radial_{b}_m",
            "m",
            f"maximum of penetration_radial({b}) over time (negative = never touched)",
            on(lambda x: x.pen_radial),
        ),
        Metric(
            f"penetration_suspect_{b}",
            "",
            f"true if max penetration exceeds 10 % of its clearance at the {b} bearing: "
            "radial vs radial_clearance, axial vs attr axial_clearance_m",
            on(lambda x: x.penetration_suspect()),
        ),
        Metric(
            f"ring_speed_end_{b}_rad_s",
            "rad/s",
            f"ring_speed({b}) at the end of the run",
            on(lambda x: x.series_last("ring_speed")),
        ),
        *(
            Metric(
                f"max_temperature_{node}_{b}_K",
                "K",
                f"maximum over time of temperature({b}, {node}), the lumped node of the thermal "
                "network (docs/assessment.md §4; not the flash temperature of the contact)",
                (lambda n_: on(lambda x: x.node_max(n_)))(node),
            )
            for node in THERMAL_NODES
        ),
        Metric(
            f"max_thermal_clearance_loss_{b}_m",
            "m",
            f"maximum over time of thermal_clearance_loss({b}): the diametral internal "
            "clearance the thermal growth of rings and balls takes up (docs/assessment.md §4.5)",
            on(lambda x: x.series_max("thermal_clearance_loss")),
        ),
    ]


def _regime_fractions(x: _Bearing):
    """Time share of each whirl_regime code over the run (None without the variable): each
    sample holds until the next (the last for no time); by count if no time passes."""
    codes = x.series("whirl_regime")
    if codes is None or not x.run.n:
        return None
    k = len(WHIRL_REGIMES)

    def step(s, blk):
        t, c = blk["time"], codes(blk)
        if s is not None:  # the last sample of the blocks before holds until this block's first
            t, c = np.concatenate(([s[2]], t)), np.concatenate(([s[3]], c))
            s[0] += np.bincount(c[:1].astype(int), weights=np.diff(t[:2]), minlength=k)
            t, c = t[1:], c[1:]
        else:
            s = [np.zeros(k), np.zeros(k), 0.0, 0.0]
        s[0] += np.bincount(c[:-1].astype(int), weights=np.diff(t), minlength=k)
        s[1] += np.bincount(c.astype(int), minlength=k)
        s[2], s[3] = t[-1], c[-1]
        return s

    time_in, count, _, _ = chunked.fold(x.run.ds, codes.names, step)
    total = float(np.sum(time_in))
    return [float(v) for v in (time_in / total if total else count / np.sum(count))]


def _whirl_severity(x: _Bearing):
    """Peak radial contact force over the rotor weight m g while the bearing whirls (backward,
    forward or locked regime); 0 if it never whirls."""
    ds = x.run.ds
    codes, force = x.series("whirl_regime"), x.series("radial_force")
    m, g = ds.attrs.get("rotor_mass_kg"), ds.attrs.get("gravity_m_s2")
    if codes is None or force is None or not m or not g:
        return None
    whirling = chunked.Of(
        codes.names, lambda blk: codes(blk) >= WHIRL_REGIMES.index("backward_whirl")
    )
    if chunked.first_index(ds, whirling) is None:
        return 0.0
    peak = chunked.nanmax(
        ds, chunked.Of(codes.names + force.names, lambda blk: force(blk)[whirling(blk)])
    )
    return float("nan") if peak is None else peak / (m * g)


def _drops(per_drop, allowance=1.0):
    return None if per_drop is None or not per_drop > 0 else allowance / per_drop


def _assessed(b: str) -> list[Metric]:
    """Per-bearing metrics of the verdict's variables (docs/assessment.md): None until the
    verdict's derive has added them to the dataset."""

    def on(fn):
        return lambda run: fn(run.bearing(b))

    def growth(x):
        ds = x.run.ds
        da = ds["wear_depth_radial"] if "wear_depth_radial" in ds.variables else None
        return None if da is None else da.attrs.get("clearance_growth_m")

    fractions = [
        Metric(
            f"whirl_fraction_{name}_{b}",
            "",
            f"time share of the run with whirl_regime({b}) = {name} (docs/assessment.md)",
            on(lambda x, k=k: (f := _regime_fractions(x)) and f[k]),
        )
        for k, name in enumerate(WHIRL_REGIMES)
    ]
    return [
        Metric(
            f"fatigue_damage_per_drop_{b}",
            "",
            f"fatigue_damage({b}) at the end of the run: the drop's share of the bearing's L10 life",
            on(lambda x: x.series_last("fatigue_damage")),
        ),
        Metric(
            f"drops_to_l10_{b}",
            "",
            f"1 / fatigue_damage_per_drop_{b}: drops of this kind until the L10 life is used "
            "(None without damage)",
            on(lambda x: _drops(x.series_last("fatigue_damage"))),
        ),
        Metric(
            f"wear_depth_axial_{b}_m",
            "m",
            f"wear_depth_axial({b}) at the end of the run",
            on(lambda x: x.series_last("wear_depth_axial")),
        ),
        Metric(
            f"wear_depth_radial_{b}_m",
            "m",
            f"wear_depth_radial({b}) at the end of the run",
            on(lambda x: x.series_last("wear_depth_radial")),
        ),
        Metric(
            f"drops_to_clearance_growth_{b}",
            "",
            f"limits.clearance_growth / wear_depth_radial_{b}_m: drops until the radial "
            "clearance has grown by the limit (None without wear)",
            on(lambda x: _drops(x.series_last("wear_depth_radial"), growth(x) or math.nan)),
        ),
        *fractions,
        Metric(
            f"whirl_dominant_{b}",
            "",
            f"the whirl_regime({b}) with the largest time share",
            on(lambda x: (f := _regime_fractions(x)) and WHIRL_REGIMES[int(np.argmax(f))]),
        ),
        Metric(
            f"whirl_runaway_{b}",
            "",
            f"true if whirl_runaway({b}) is set: orbit or penetration beyond its limit with "
            "growing contact force",
            on(lambda x: None if (f := x.series_max("whirl_runaway")) is None else bool(f > 0.5)),
        ),
        Metric(
            f"whirl_severity_{b}",
            "",
            f"peak radial_force({b}) while whirling (backward, forward or locked) over the "
            "rotor weight m g; 0 if it never whirls",
            on(_whirl_severity),
        ),
    ]


def _attr(name):
    return lambda run: run.ds.attrs.get(name)


#: every metric :func:`summarize` returns, in its order (the one registry: docs, summary.json,
#: the report, the studies' dataset units and the paper study all read it)
METRICS: tuple[Metric, ...] = (
    Metric(
        "first_axial_contact_time_s",
        "s",
        "first time the upper bearing's axial contact closes: the zero crossing of "
        "penetration_axial(upper), linearly interpolated between the last sample with "
        "contact_axial = 0 and the first with contact_axial = 1 (None if never)",
        lambda run: run.first_axial_contact_time(),
    ),
    Metric(
        "peak_axial_force_N",
        "N",
        "maximum over time of the axial contact force (axial_force summed over bearings)",
        lambda run: None if run.axial_force is None else chunked.nanmax(run.ds, run.axial_force),
    ),
    Metric(
        "mean_axial_force_after_0p1s_N",
        "N",
        "time average (trapezoidal) of the axial contact force over t >= 0.1 s; by impulse "
        "balance ~ m g less the bores' mean axial friction on the rotor (friction_force_axial) "
        "when the rotor's axial velocity is ~0 at both ends (None if the run ends before 0.1 s)",
        lambda run: run.mean_axial_force_after(MEAN_AXIAL_FROM_S),
    ),
    Metric(
        "settled_axial_force_N",
        "N",
        "time average (trapezoidal) of the axial contact force over the last 10 % of the run",
        lambda run: run.settled_axial_force(),
    ),
    *(m for b in BEARINGS for m in _per_bearing(b)),
    *(m for b in BEARINGS for m in _assessed(b)),
    Metric(
        "max_rotor_axial_displacement_m",
        "m",
        "largest downward displacement of the rotor from the levitated position, "
        "max(0, -min rotor_z), positive",
        lambda run: run.max_axial_displacement(),
    ),
    Metric(
        "axial_depth_amplitude_0p2_0p5s_m",
        "m",
        "peak-to-peak of rotor_z over 0.2 s <= t <= 0.5 s (None if the run does not "
        "cover the window)",
        lambda run: run.depth_amplitude(),
    ),
    Metric(
        "rotor_speed_end_rad_s",
        "rad/s",
        "rotor_speed at the end of the run",
        lambda run: _reduce(chunked.last, run.ds, "rotor_speed"),
    ),
    Metric(
        "energy_residual_relative",
        "",
        "max |energy_residual| over the run divided by energy_dissipated at the end, or by "
        "the energy the energy audit's floor power (1 W) dissipates over the run where that is "
        "more (None for a run of one sample)",
        lambda run: run.energy_residual_relative(),
    ),
    Metric(
        "energy_dissipated_J",
        "J",
        "energy_dissipated at the end of the run",
        lambda run: _reduce(chunked.last, run.ds, "energy_dissipated"),
    ),
    Metric(
        "heat_residual_relative",
        "",
        "heat audit of the thermal networks: max |heat_residual| over time and bearings divided "
        "by the heat input (heat_face + heat_bore + heat_support, both bearings) at the end "
        "(None if no heat entered)",
        lambda run: run.heat_residual_relative(),
    ),
    Metric("solver_method", "", "integration method (attr solver_method)", _attr("solver_method")),
    Metric("solver_steps", "", "accepted solver steps (attr solver_steps)", _attr("solver_steps")),
    Metric(
        "solver_nfev", "", "right-hand-side evaluations (attr solver_nfev)", _attr("solver_nfev")
    ),
    Metric(
        "solver_rejected",
        "",
        "rejected solver steps (attr solver_rejected)",
        _attr("solver_rejected"),
    ),
    Metric(
        "wall_time_s",
        "s",
        "wall-clock time of the integration (attr wall_time_s)",
        _attr("wall_time_s"),
    ),
)

#: metrics only the seed paper's study reports (not in :func:`summarize`)
PAPER_ONLY_METRICS: tuple[Metric, ...] = (
    Metric(
        "first_impact_axial_force_N",
        "N",
        "maximum of axial_force(upper) over its first contact episode (from the first sample "
        "with force > 0 to the next with force <= 0; 0 if never)",
        lambda run: run.bearing("upper").first_impact_axial_force(),
    ),
    *(
        Metric(
            f"late_housing_force_axial_{b}_N",
            "N",
            f"time average (trapezoidal) of housing_force_axial({b}) over the last 20 % of the run",
            (lambda b_: lambda run: run.bearing(b_).late_mean("housing_force_axial"))(b),
        )
        for b in BEARINGS
    ),
)

#: the paper study's quantities (keys under ``paper.`` in its datasets): its name -> the
#: registry metric it reports, the same definition as in :func:`summarize`
PAPER_METRICS: dict[str, str] = {
    "peak_axial_force_N": "peak_axial_force_N",
    "first_impact_axial_force_N": "first_impact_axial_force_N",
    "first_axial_contact_time_s": "first_axial_contact_time_s",
    "mean_axial_force_late_N": "mean_axial_force_after_0p1s_N",
    "settled_axial_force_N": "settled_axial_force_N",
    **{f"peak_radial_force_{b}_N": f"peak_radial_force_{b}_N" for b in BEARINGS},
    **{f"peak_housing_force_axial_{b}_N": f"peak_housing_force_axial_{b}_N" for b in BEARINGS},
    **{f"late_housing_force_axial_{b}_N": f"late_housing_force_axial_{b}_N" for b in BEARINGS},
    "max_axial_displacement_m": "max_rotor_axial_displacement_m",
    "axial_depth_amplitude_m": "axial_depth_amplitude_0p2_0p5s_m",
    "orbit_max_radius_m": "orbit_max_radius_upper_m",
    "orbit_major_m": "orbit_major_upper_m",
    "orbit_minor_m": "orbit_minor_upper_m",
}

REGISTRY: dict[str, Metric] = {m.key: m for m in METRICS + PAPER_ONLY_METRICS}


def metric_definitions() -> dict[str, str]:
    """Key -> one-line definition of every metric :func:`summarize` returns (same keys,
    same order)."""
    return {m.key: m.definition for m in METRICS}


def metric(key: str) -> Metric | None:
    """The registry entry of a summary or paper key (``paper.`` prefix and ``.bearing``
    suffixes of flattened study keys allowed), or None."""
    stem = key.split(".", 1)[1] if key.startswith("paper.") else key
    stem = stem.split(".")[0]
    if key.startswith("paper.") and stem in PAPER_METRICS:
        return REGISTRY[PAPER_METRICS[stem]]
    return REGISTRY.get(stem)


def compute(ds, metrics) -> dict:
    """The given metrics of a result dataset: key -> JSON-serialisable value."""
    run = _Run(ds)
    return {m.key: _jsonable(m.compute(run)) for m in metrics}


def summarize(ds) -> dict:
    """Summary metrics of a result dataset (keys and definitions: :data:`METRICS`).

    Returns a flat dict of JSON-serialisable values (float, int, bool, str, None; NaN -> None).
    """
    return compute(ds, METRICS)
