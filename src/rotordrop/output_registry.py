"""The result dataset's variables (docs/dev/contracts.md, "Result dataset"): name, dims, units, long name and
where the values come from. `simulate.build_dataset` takes every variable's dims and attrs
from here, the contracts table is generated from it (`markdown_table`, checked by
tests/test_docs.py), the synthetic test datasets are built on it (`rotordrop.testing.
result_dataset`), and tests/test_outputs.py checks a real run's dataset against it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .solve import layout as L

__all__ = ["Output", "OUTPUTS", "BY_NAME", "markdown_table", "data_array"]

T, TB, TBB, B = ("time",), ("time", "bearing"), ("time", "bearing", "ball"), ("bearing",)
TBN = ("time", "bearing", "node")


@dataclass(frozen=True)
class Output:
    name: str
    dims: tuple[str, ...]
    units: str
    long_name: str
    #: where the values come from: "state" / "observable" (with `index`, per bearing offset by
    #: its block), "derived" (assembled in build_dataset from states and observables) or
    #: "assessed" (added by a verdict module of rotordrop.assess, docs/assessment.md)
    source: str
    index: int | None = None
    #: only with this solver option set
    only_if: str | None = None


def _obs(name, index, units, long_name):
    return Output(name, TB, units, long_name, "observable", index)


OUTPUTS: tuple[Output, ...] = (
    Output("rotor_x", T, "m", "rotor geometric axis x at the CoM height", "state", L.X),
    Output("rotor_y", T, "m", "rotor geometric axis y at the CoM height", "state", L.Y),
    Output(
        "rotor_z", T, "m", "rotor axial displacement from the levitated position (up)", "state", L.Z
    ),
    Output("rotor_theta_x", T, "rad", "tilt of the geometric axis about x", "state", L.THX),
    Output("rotor_theta_y", T, "rad", "tilt of the geometric axis about y", "state", L.THY),
    Output("rotor_speed", T, "rad/s", "rotor spin speed", "state", L.OMEGA),
    Output(
        "orbit_x",
        TB,
        "m",
        "rotor axis x at the bearing plane, relative to the housing centre",
        "derived",
    ),
    Output(
        "orbit_y",
        TB,
        "m",
        "rotor axis y at the bearing plane, relative to the housing centre",
        "derived",
    ),
    Output(
        "orbit_rel_x",
        TB,
        "m",
        "rotor axis x at the bearing plane, relative to the inner-ring centre",
        "derived",
    ),
    Output(
        "orbit_rel_y",
        TB,
        "m",
        "rotor axis y at the bearing plane, relative to the inner-ring centre",
        "derived",
    ),
    Output("ring_x", TB, "m", "inner-ring x from its rest position", "state", L.XB),
    Output("ring_y", TB, "m", "inner-ring y from its rest position", "state", L.YB),
    Output("ring_z", TB, "m", "inner-ring z from its rest position", "state", L.ZB),
    Output("ring_speed", TB, "rad/s", "inner-ring spin speed", "state", L.WB),
    Output("friction_energy", TB, "J", "cumulative friction dissipation", "derived"),
    Output(
        "friction_energy_axial",
        TB,
        "J",
        "cumulative friction dissipation at the pad face",
        "derived",
    ),
    Output(
        "friction_energy_radial",
        TB,
        "J",
        "cumulative friction dissipation at the bore",
        "derived",
    ),
    _obs("axial_force", L.O_FAX, "N", "axial contact force (sum of the pad normal forces)"),
    _obs(
        "radial_force",
        L.O_FRAD,
        "N",
        "radial contact force (magnitude of the summed bore normal forces)",
    ),
    _obs("friction_force", L.O_FFRIC, "N", "magnitude of the summed friction force"),
    _obs(
        "friction_force_axial",
        L.O_FFZ,
        "N",
        "axial (z) component of the summed friction force on the rotor, positive up",
    ),
    _obs("friction_power", L.O_PFRIC, "W", "friction dissipation rate"),
    _obs(
        "slip_speed",
        L.O_SLIP,
        "m/s",
        "normal-force-weighted mean slip speed of the touching points",
    ),
    _obs("contact_axial", L.O_CAX, "1", "1 while any pad segment touches"),
    _obs("contact_radial", L.O_CRAD, "1", "1 while any bore slice touches"),
    _obs("penetration_axial", L.O_PENAX, "m", "largest pad-face penetration (negative: gap)"),
    _obs("penetration_radial", L.O_PENRAD, "m", "largest bore penetration (negative: gap)"),
    _obs("max_ball_load", L.O_QMAX, "N", "largest ball load"),
    _obs("max_hertz_pressure", L.O_PMAX, "Pa", "largest Hertz pressure of the ball contacts"),
    _obs(
        "housing_force_axial",
        L.O_HAX,
        "N",
        "axial force into the housing support, positive downward",
    ),
    _obs("housing_force_radial", L.O_HRAD, "N", "radial force into the housing support"),
    _obs(
        "support_load_radial",
        L.O_SUPR,
        "N",
        "radial load the inner ring puts on its ball set (or lumped support); NaN when rigid",
    ),
    _obs(
        "support_load_axial",
        L.O_SUPA,
        "N",
        "axial load the inner ring puts on its ball set (or lumped support), positive downward",
    ),
    Output(
        "ball_load",
        TBB,
        "N",
        "ball load",
        "observable",
        L.O_BALLS,
        only_if="solver.store_ball_loads",
    ),
    Output(
        "energy_kinetic",
        T,
        "J",
        "kinetic energy of rotor, rings and housings",
        "observable",
        L.O_KE,
    ),
    Output(
        "energy_potential",
        T,
        "J",
        "gravity, contact, ball and spring potential energy",
        "observable",
        L.O_PE,
    ),
    Output(
        "energy_dissipated",
        T,
        "J",
        "energy dissipated (contact damping, friction, bearing torque, drag)",
        "derived",
    ),
    Output(
        "work_external",
        T,
        "J",
        "external work (unbalance forcing, AMB, ball-train kinematics, drive)",
        "derived",
    ),
    Output(
        "energy_residual",
        T,
        "J",
        "energy audit residual: (kinetic + potential + dissipated − external)(t) − (…)(0)",
        "derived",
    ),
    Output("radial_clearance", B, "m", "radial protection clearance", "derived"),
    Output(
        "fatigue_damage",
        TB,
        "1",
        "cumulative rolling-contact fatigue damage of the bearing (Miner sum; 1 = its L10 life)",
        "assessed",
    ),
    Output(
        "wear_depth_axial", TB, "m", "cumulative Archard wear depth of the pad face", "assessed"
    ),
    Output("wear_depth_radial", TB, "m", "cumulative Archard wear depth of the bore", "assessed"),
    Output(
        "whirl_regime",
        TB,
        "1",
        "whirl regime (flag_values / flag_meanings)",
        "assessed",
    ),
    Output(
        "whirl_runaway",
        TB,
        "1",
        "1 from the onset of a runaway (orbit or penetration beyond its limit, forces growing)",
        "assessed",
    ),
    Output(
        "hertz_pressure_inner",
        TB,
        "Pa",
        "largest Hertz pressure at the inner raceway (most loaded ball); NaN without balls",
        "assessed",
    ),
    Output(
        "hertz_pressure_outer",
        TB,
        "Pa",
        "largest Hertz pressure at the outer raceway (most loaded ball); NaN without balls",
        "assessed",
    ),
    Output(
        "ball_hertz_pressure_inner",
        TBB,
        "Pa",
        "Hertz pressure of each ball at the inner raceway",
        "assessed",
        only_if="solver.store_ball_loads",
    ),
    Output(
        "ball_hertz_pressure_outer",
        TBB,
        "Pa",
        "Hertz pressure of each ball at the outer raceway",
        "assessed",
        only_if="solver.store_ball_loads",
    ),
    Output(
        "equivalent_static_load",
        TB,
        "N",
        "ISO 76 equivalent static load P0 = max(X0 Fr + Y0 Fa, Fr) of the support load",
        "assessed",
    ),
    Output(
        "static_rating",
        B,
        "N",
        "ISO 76 basic static load rating C0 (2 C0r for a pair); NaN without balls",
        "assessed",
    ),
    Output(
        "hertz_time_above_limit",
        B,
        "s",
        "time the larger raceway pressure spent above limits.hertz_pressure",
        "assessed",
    ),
    # heat (docs/assessment.md §4): the exact dissipation integrals, and the thermal network
    Output(
        "heat_face",
        TB,
        "J",
        "cumulative heat of the pad-face contact (its damping and friction)",
        "derived",
    ),
    Output(
        "heat_bore",
        TB,
        "J",
        "cumulative heat of the bore contact (its damping and friction)",
        "derived",
    ),
    Output(
        "heat_support",
        TB,
        "J",
        "cumulative heat of the support (ball-set drag torque, ball or lumped damping, housing damping)",
        "derived",
    ),
    Output("temperature", TBN, "K", "node temperature of the bearing's thermal network", "derived"),
    Output(
        "heat_stored",
        TB,
        "J",
        "heat stored in the bearing's thermal network above ambient",
        "derived",
    ),
    Output(
        "heat_lost", TB, "J", "cumulative heat the bearing's network gave to the ambient", "derived"
    ),
    Output(
        "heat_residual",
        TB,
        "J",
        "heat audit residual: stored + lost − heat input since the start",
        "derived",
    ),
    Output(
        "thermal_clearance_loss",
        TB,
        "m",
        "diametral internal clearance taken up by the rings' and balls' thermal growth (not fed back)",
        "derived",
    ),
)

BY_NAME: dict[str, Output] = {o.name: o for o in OUTPUTS}


def _coordinates(coords: dict):
    """`coords` as xarray Coordinates: one taken from a dataset (a DataArray) keeps its index,
    or its lack of one (the lazily read time of a streamed run has none, so that no copy of the
    whole series is made: docs/coastdown.md, "Memory"); plain values get xarray's default."""
    import xarray as xr

    merged = xr.Dataset()
    for key, value in coords.items():
        merged = merged.assign_coords(
            value.coords if isinstance(value, xr.DataArray) and value.name == key else {key: value}
        )
    return merged.coords


def data_array(name: str, data, coords: dict, **attrs):
    """Result variable `name` holding `data` (laid out in the registry's dims), with its units,
    long name and any further `attrs` (the verdict modules' `derive`, rotordrop.assess)."""
    import xarray as xr

    o = BY_NAME[name]
    return xr.DataArray(
        data,
        dims=o.dims,
        coords=_coordinates(coords),
        name=name,
        attrs={"units": o.units, "long_name": o.long_name, **attrs},
    )


def markdown_table() -> str:
    """The contracts table of the result variables (docs/dev/contracts.md, "Result dataset")."""
    rows = ["| variable | dims | unit | meaning | source |", "|---|---|---|---|---|"]
    for o in OUTPUTS:
        src = o.source if o.index is None else f"{o.source} {o.index}"
        note = f" (only with {o.only_if})" if o.only_if else ""
        rows.append(f"| {o.name} | {', '.join(o.dims)} | {o.units} | {o.long_name}{note} | {src} |")
    return "\n".join(rows) + "\n"
