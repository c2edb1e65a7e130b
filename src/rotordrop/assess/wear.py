"""Archard wear of the touchdown contacts per drop (docs/assessment.md §6).

The worn volume of a sliding contact is V = K W / H (Archard 1953): K the dimensionless wear
coefficient, H the hardness of the softer surface (`[wear]` in the scenario: assumptions), W
the sliding work, i.e. the normal force integrated over the sliding distance. The kernel
integrates the friction dissipation ∫ μ F_n |v_t| dt of each contact; in full sliding μ is
the friction law's dynamic coefficient μ_d, so W = E_friction / μ_d. The depth is the volume
over the worn area: the pad face's contact annulus π (r_o² − r_i²) for the axial contact, and
for the bore its whole surface π d l (circumference × contact length), over which the whirl
and the spin spread the contact. The radial clearance grows by the bore's wear depth; the
drops until it has grown by limits.clearance_growth are judged against limits.required_drops.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..output_registry import data_array
from .criteria import Check

__all__ = ["derive", "checks", "archard_depth", "worn_areas", "sliding_work"]


def sliding_work(friction_energy, mu_dynamic: float):
    """W = E_friction / μ_d [J = N m]: exact in full sliding (μ = μ_d); where the law's μ
    exceeds μ_d (stiction peaks) it over-estimates W, where it is lower (slips below the
    stiction speed) it under-estimates it. μ_d = 0: no friction is dissipated, W = 0."""
    e = np.asarray(friction_energy, dtype=float)
    return np.zeros_like(e) if mu_dynamic == 0 else e / mu_dynamic


def archard_depth(work, coefficient: float, hardness: float, area: float):
    """Wear depth [m] = K W / (H A): Archard's volume K W / H spread over the worn area A."""
    return coefficient * np.asarray(work, dtype=float) / (hardness * area)


def worn_areas(tb) -> tuple[float, float]:
    """(pad annulus, bore surface) [m²] of a touchdown bearing: π (r_o² − r_i²) between the
    bore d/2 and the rib d1/2 (or `rib_diameter`), and π d l with l the contact length (default:
    the ring width, rows × B; docs/model.md §5.1)."""
    data = tb.data
    rows = 2 if tb.arrangement == "pair" else 1
    r_i = data.d / 2
    r_o = (tb.rib_diameter or data.d1) / 2
    length = tb.contact_length or rows * data.B
    return math.pi * (r_o**2 - r_i**2), math.pi * data.d * length


def _per_bearing(ds, values) -> xr.DataArray:
    return xr.DataArray(np.asarray(values, dtype=float), dims="bearing")


def derive(ds, scenario) -> dict[str, xr.DataArray]:
    """`wear_depth_axial`, `wear_depth_radial` (time, bearing): cumulative Archard depths (attr
    `worn_area_m2`: the areas, volume = depth × area; a bearing without axial contact has no
    pad wear). The friction energy of each contact comes from `friction_energy_axial` /
    `_radial`; a dataset without them charges each surface the bearing's whole friction energy
    (an upper bound). Element-wise xarray operations: on a lazily read (dask) dataset the
    depths are lazy too, computed block by block where they are written."""
    k, h = scenario.wear.coefficient, scenario.wear.hardness
    split = "friction_energy_axial" in ds.variables and "friction_energy_radial" in ds.variables
    bearings = (scenario.upper, scenario.lower)
    area = {"axial": np.zeros(len(bearings)), "radial": np.zeros(len(bearings))}
    for b, tb in enumerate(bearings):
        area["axial"][b], area["radial"][b] = worn_areas(tb)
    source = "per contact" if split else "whole bearing per surface (upper bound)"
    out = {}
    for kind in ("axial", "radial"):
        mu = [getattr(tb.friction, kind).mu_dynamic for tb in bearings]
        worn = (
            _per_bearing(
                ds,
                [  # a surface that wears: it touches and has friction
                    (kind == "radial" or tb.axial_contact) and m != 0 for tb, m in zip(bearings, mu)
                ],
            )
            > 0
        )
        e = ds[f"friction_energy_{kind}" if split else "friction_energy"].transpose(
            "time", "bearing"
        )
        # sliding_work (dropping the first sample's time: no coordinate to compare)
        work = (e - e.isel(time=0, drop=True)) / _per_bearing(ds, [m or 1.0 for m in mu])
        depth = xr.where(worn, k * work / (h * _per_bearing(ds, area[kind])), 0.0)  # archard_depth
        name = f"wear_depth_{kind}"
        out[name] = data_array(
            name,
            depth.transpose("time", "bearing").data,
            {"time": ds["time"], "bearing": ds["bearing"]},
            friction_energy=source,
            worn_area_m2=area[kind],  # volume = depth × area
            clearance_growth_m=scenario.limits.clearance_growth,
        )
    return out


def checks(ds, scenario) -> list[Check]:
    """Per bearing: drops until the radial clearance has grown by limits.clearance_growth
    ≥ limits.required_drops."""
    depth = (
        ds["wear_depth_radial"]
        if "wear_depth_radial" in ds.variables
        else derive(ds, scenario)["wear_depth_radial"]
    )
    growth = scenario.limits.clearance_growth
    out = []
    for b, name in enumerate(map(str, ds["bearing"].values)):
        d = float(depth.isel(time=-1, bearing=b))
        drops = math.inf if d <= 0 else growth / d
        out.append(
            Check(
                "drops_to_clearance_growth",
                name,
                drops,
                float(scenario.limits.required_drops),
                "1",
                "min",
            )
        )
    return out
