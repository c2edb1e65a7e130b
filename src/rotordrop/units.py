"""Units at the edge: parse "45 kg", "20000 rpm", "0.2 mm" into SI floats with pint."""

from __future__ import annotations

import math

import pint

from .errors import InputError

ureg = pint.UnitRegistry()
ureg.define("rpm = revolution / minute = r_per_min")

# dimension name -> SI unit the code works in
SI_UNITS = {
    "length": "m",
    "mass": "kg",
    "time": "s",
    "angle": "rad",
    "angular_speed": "rad/s",
    "force": "N",
    "torque": "N*m",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "inertia": "kg*m**2",
    "pressure": "Pa",
    "speed": "m/s",
    "acceleration": "m/s**2",
    "rotational_damping": "N*m*s",
    "dimensionless": "",
}


def to_si(value, unit: str, field: str) -> float:
    """Return `value` (a number or a string such as "0.2 mm") in the SI unit `unit`.

    A bare number is taken as already in SI. Raises InputError naming `field` on an
    unparseable string, a wrong dimension, NaN or infinity.
    """
    if isinstance(value, bool):
        raise InputError(field, value, f"expected a number or a quantity in {unit or 'no unit'}")
    if isinstance(value, (int, float)):
        x = float(value)
    elif isinstance(value, str):
        try:
            q = ureg.Quantity(value.strip())
        except Exception:
            raise InputError(field, value, f"cannot parse as a quantity; give e.g. '1.0 {unit or ''}'".rstrip()) from None
        try:
            if unit:
                x = float(q.to(unit).magnitude)
            else:
                x = float(q.to("dimensionless").magnitude)
        except pint.DimensionalityError:
            raise InputError(field, value, f"wrong dimension: expected a quantity convertible to {unit or 'a plain number'}") from None
    else:
        raise InputError(field, value, f"expected a number or a quantity in {unit or 'no unit'}")
    if not math.isfinite(x):
        raise InputError(field, value, "must be a finite number (no NaN or inf)")
    return x
