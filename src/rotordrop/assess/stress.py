"""Contact stresses and contact validity of a drop (docs/assessment.md §2).

Per bearing on balls: the Hertz pressure of the most heavily loaded ball at the inner and at
the outer raceway, p = C_p,race Q^(1/3) (bearings/hertz.py, at the nominal contact angle; the
kernel's `max_hertz_pressure` is the larger of the two, `BearingData.C_p`), per ball when
`solver.store_ball_loads` is on, and the ISO 76 equivalent static load P0 of the load the
ring puts on its ball set, with the static safety factor s0 = C0 / max P0. A bearing on a
"lumped" or "rigid" support has no balls: it gets no stress checks (`notes` says so), only
the penetration, orbit and housing-force checks, which every bearing gets.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..analysis import chunked
from ..bearings.calculator import iso76_equivalent_load, iso76_factors
from ..output_registry import BY_NAME
from .criteria import Check

__all__ = ["derive", "checks", "notes", "RACES"]

RACES = ("inner", "outer")


def _ball_bearings(ds, scenario) -> list[tuple[int, str, object, str]]:
    """(index, name, BearingData, arrangement) of the bearings of `ds` that stand on balls."""
    out = []
    for i, name in enumerate(ds["bearing"].values):
        tb = getattr(scenario, str(name))
        if tb.support == "balls":
            out.append((i, str(name), tb.data, tb.arrangement))
    return out


def _per_bearing(ds, values: dict[int, float]) -> xr.DataArray:
    """A (bearing,) array: values[b] at the bearings given, NaN at the others."""
    a = np.full(ds.sizes["bearing"], np.nan)
    for b, v in values.items():
        a[b] = v
    return xr.DataArray(a, dims="bearing", coords={"bearing": ds["bearing"].values})


def _named(name: str, da: xr.DataArray) -> xr.DataArray:
    """`da` as result variable `name` of the output registry (its dims order, units, long name)."""
    o = BY_NAME[name]
    return da.transpose(*o.dims).rename(name).assign_attrs(units=o.units, long_name=o.long_name)


def derive(ds, scenario) -> dict[str, xr.DataArray]:
    """hertz_pressure_inner/outer, equivalent_static_load (time, bearing), static_rating and
    hertz_time_above_limit (bearing), and ball_hertz_pressure_inner/outer (time, bearing,
    ball) where ds holds ball_load; NaN for bearings without balls. Element-wise xarray
    operations: on a lazily read (dask) dataset, the results are lazy too."""
    ball = _ball_bearings(ds, scenario)
    limit = scenario.limits.hertz_pressure
    out = {}
    for race in RACES:  # C_p of each raceway (bearings/hertz.py ball_hertz), p = C_p Q^(1/3)
        cp = _per_bearing(ds, {b: getattr(data.hertz, race).C_p for b, _, data, _ in ball})
        name = f"hertz_pressure_{race}"
        out[name] = _named(name, cp * np.cbrt(ds["max_ball_load"])).assign_attrs(limit=limit)
        if "ball_load" in ds.variables:
            out[f"ball_{name}"] = _named(f"ball_{name}", cp * np.cbrt(ds["ball_load"]))
    factors = {b: iso76_factors(data, arrangement) for b, _, data, arrangement in ball}
    x0, y0, c0 = (_per_bearing(ds, {b: f[k] for b, f in factors.items()}) for k in range(3))
    p0 = iso76_equivalent_load(x0, y0, ds["support_load_radial"], np.abs(ds["support_load_axial"]))
    out["equivalent_static_load"] = _named("equivalent_static_load", p0)
    out["static_rating"] = _named("static_rating", c0)
    above = _time_above(
        ds["time"], np.fmax(out["hertz_pressure_inner"], out["hertz_pressure_outer"]), limit
    )
    out["hertz_time_above_limit"] = _named("hertz_time_above_limit", above.where(c0.notnull()))
    return out


def _time_above(t: xr.DataArray, p: xr.DataArray, limit: float) -> xr.DataArray:
    """Time [s] spent above `limit` per bearing: each sample stands for the step after it (the
    last one for none)."""
    dt = t.diff("time", label="lower")
    return (dt * (p.isel(time=slice(0, -1)) > limit)).sum("time")


def _max(ds, f) -> float:
    """Maximum over time of `f` (a chunked.Of), read chunk by chunk; NaN if never finite."""
    m = chunked.nanmax(ds, f)
    return float("nan") if m is None else m


def _series_max(ds, name: str, b: int, fn=None) -> float:
    f = chunked.series(name, b)
    return _max(ds, f if fn is None else chunked.Of(f.names, lambda blk: fn(f(blk), blk)))


def _stress_checks(ds, scenario) -> list[Check]:
    lim = scenario.limits
    out = []
    for b, name, _, _ in _ball_bearings(ds, scenario):
        for race in RACES:
            out.append(
                Check(
                    f"hertz_pressure_{race}",
                    name,
                    _series_max(ds, f"hertz_pressure_{race}", b),
                    lim.hertz_pressure,
                    "Pa",
                )
            )
        c0 = float(ds["static_rating"].values[b])
        p0 = _series_max(ds, "equivalent_static_load", b)
        s0 = c0 / p0 if p0 > 0.0 else (float("inf") if p0 == 0.0 else float("nan"))
        out.append(Check("static_safety", name, s0, lim.static_safety, "1", "min"))
    return out


def _every_bearing_checks(ds, scenario) -> list[Check]:
    lim = scenario.limits
    out = []
    for b, name in enumerate(str(x) for x in ds["bearing"].values):
        for kind in ("axial", "radial"):  # no axial contact at this bearing: all NaN, no check
            pen = _series_max(ds, f"penetration_{kind}", b)
            if np.isfinite(pen):
                out.append(Check(f"penetration_{kind}", name, pen, lim.penetration, "m"))
        r = _max(
            ds,
            chunked.Of(
                ("orbit_x", "orbit_y"),
                lambda blk, b=b: np.hypot(blk["orbit_x"][:, b], blk["orbit_y"][:, b]),
            ),
        )
        out.append(
            Check(
                "orbit_ratio",
                name,
                r / float(ds["radial_clearance"].values[b]),
                lim.orbit_ratio,
                "1",
            )
        )
        for kind in ("radial", "axial"):
            limit = getattr(lim, f"housing_force_{kind}")
            if limit is not None:
                f = _series_max(ds, f"housing_force_{kind}", b, lambda a, _: np.abs(a))
                out.append(Check(f"housing_force_{kind}", name, f, limit, "N"))
    return out


def checks(ds, scenario) -> list[Check]:
    """hertz_pressure_inner/outer and static_safety per bearing on balls; per bearing
    penetration_axial (where the pad touches it), penetration_radial, orbit_ratio and, where
    their limits are set, housing_force_radial/axial."""
    return _stress_checks(ds, scenario) + _every_bearing_checks(ds, scenario)


def notes(ds, scenario) -> list[str]:
    """What the stress checks leave out: the bearings without balls."""
    return [
        f"{name}: support {getattr(scenario, str(name)).support!r} has no balls, no stress checks"
        for name in (str(x) for x in ds["bearing"].values)
        if getattr(scenario, name).support != "balls"
    ]
