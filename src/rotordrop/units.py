"""Units at the edge: parse "45 kg", "20000 rpm", "0.2 mm" into SI floats with pint.

A value given as text is exactly one number (optionally signed, with an exponent) followed by
one unit expression ("45 kg", "-0.2 mm", "1e5 N/mm**1.5", "70 N*s/mm", "3 1/s"). Numbers inside
the unit expression are allowed only as exponents. pint alone would multiply juxtaposed numbers
("20 000 rpm" is 0 r/min to it, "45 55 kg" is 2475 kg); here they are an error. Radians count
as a dimension: a spin speed in Hz or an angle without its unit is rejected, not read as rad.
"""

from __future__ import annotations

import hashlib
import math
import re
import sys
from functools import cache, lru_cache
from pathlib import Path

from ._jitcache import cache_base
from .errors import InputError


def _import_pint():
    """pint, imported with dask hidden from it: pint's compat module imports dask.base (~0.1-0.4 s
    of start-up, with psutil and dask's config) whenever dask is installed, only to let a
    Quantity wrap a dask array, which rotordrop never does. Hidden for that import alone (an
    entry None in sys.modules is what `importlib.util.find_spec` reads as "not installed");
    dask itself stays importable. Where dask is already imported there is nothing to save."""
    if "pint" in sys.modules or "dask" in sys.modules:
        import pint

        return pint
    sys.modules["dask"] = None
    try:
        import pint
    finally:
        del sys.modules["dask"]
    return pint


pint = _import_pint()


def _cache_folder() -> Path:
    """pint's cache folder for this installation of pint. pint keys a cached file on its text
    alone, but the cached result names the path it was read from: a cache shared by two
    installations (two virtual environments) fails as soon as the one that wrote it is gone,
    and every run then parses the definitions again. One folder per pint installation."""
    where = str(Path(pint.__file__).resolve().parent)
    key = hashlib.sha256(f"{where} {pint.__version__}".encode()).hexdigest()[:16]
    return cache_base() / "pint" / key


@cache
def registry() -> pint.UnitRegistry:
    """pint's registry with rotordrop's definitions, built on first use (not at import). Its
    parsed definitions are cached on disk (pint's own cache): building it from the text costs
    ~0.15-0.5 s, loading it ~0.02 s. Without a usable cache folder it is built from the text."""
    try:
        ureg = pint.UnitRegistry(cache_folder=_cache_folder())
    except Exception:  # noqa: BLE001 - an unusable cache must not stop a run
        ureg = pint.UnitRegistry()
    ureg.define("rpm = revolution / minute = r_per_min")
    ureg.define("@alias revolution = rev = r")  # "20000 r/min", as the output writes speeds
    return ureg


def __getattr__(name):
    if name == "ureg":  # `from rotordrop.units import ureg`: the registry, built on first use
        return registry()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
    "temperature": "K",
    "dimensionless": "",
}

_NUMBER = r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf(?:inity)?)"
_VALUE = re.compile(rf"\s*({_NUMBER})\s*(.*?)\s*", re.IGNORECASE | re.DOTALL)
_EXPONENT = re.compile(r"(?:\*\*|\^)\s*(?:\(\s*[+-]?[\d.]+(?:[eE][+-]?\d+)?(?:\s*/\s*[\d.]+)?\s*\)"
                       r"|[+-]?[\d.]+(?:[eE][+-]?\d+)?)")
_RECIPROCAL = re.compile(r"^\(?\s*1\s*/")
_STRAY_NUMBER = re.compile(r"(?<![A-Za-z_])[+-]?(?:\d|\.\d)[\d.eE+-]*")


_ANGLE_HINTS = {"rad": "; an angle needs its unit (deg or rad)",
                "rad/s": "; a spin speed needs an angle per time (rpm, rad/s, rev/s), not Hz"}


_EXAMPLES = {"rad/s": "20000 rpm", "rad": "0.05 deg", "1/s": "20000 Hz", "m": "0.2 mm", "kg": "45 kg",
             "s": "0.5 s", "N*s/m": "70 N*s/mm", "K": "150 degC", "": "0.3"}


def _example(unit: str) -> str:
    return f"e.g. '{_EXAMPLES.get(unit, f'1.5 {unit}')}'"


def _stray_number(units_text: str) -> str | None:
    """A number in the unit expression that is not an exponent (nor the 1 of '1/s')."""
    rest = _RECIPROCAL.sub("(", units_text) if _RECIPROCAL.match(units_text) else units_text
    rest = _EXPONENT.sub(" ", rest)
    m = _STRAY_NUMBER.search(rest)
    return m.group(0) if m else None


def _radians(units) -> float:
    """Exponent of the radian in `units` reduced to root units (rpm: 1, Hz: 0, deg: 1)."""
    root = registry().get_root_units(units)[1]
    return float(getattr(root, "_units", {}).get("radian", 0))


def parse_quantity(text: str, field: str, unit: str = "") -> pint.Quantity:
    """The quantity written in `text` (one number, one unit expression), or InputError."""
    wanted = f"one number and one unit convertible to {unit}, {_example(unit)}" if unit else \
        f"one number, optionally with a dimensionless unit, {_example(unit)}"
    m = _VALUE.fullmatch(text)
    if m is None:
        raise InputError(field, text, f"cannot parse: expected {wanted}")
    number, units_text = m.groups()  # quoted with !r below: a fragment keeps the message on one line
    if units_text.startswith("/"):  # "20/s"
        units_text = "1" + units_text
    stray = _stray_number(units_text)
    if stray is not None:
        raise InputError(field, text, f"cannot parse: {stray!r} is a second number after {number!r} (numbers are "
                         "never multiplied: no spaces or commas inside a number, numbers in the unit only as "
                         f"exponents); expected {wanted}")
    try:
        units = _parse_units(units_text)
    except pint.UndefinedUnitError as exc:
        raise InputError(field, text, f"cannot parse: unknown unit {', '.join(exc.unit_names)!r}; expected {wanted}") from None
    except Exception:  # noqa: BLE001 - pint raises many kinds on a malformed expression
        raise InputError(field, text, f"cannot parse the unit {units_text!r}; expected {wanted}") from None
    return registry().Quantity(float(number), units)


@lru_cache(maxsize=1024)
def _parse_units(units_text: str):
    ureg = registry()
    return ureg.parse_units(units_text) if units_text else ureg.dimensionless


@lru_cache(maxsize=1024)
def _factor(units, unit: str) -> float | str:
    """The factor from `units` to the SI `unit`, or why they do not convert ("radians", "dimension")."""
    target = _parse_units(unit)
    ureg = registry()
    if _radians(units) != _radians(target):
        same_otherwise = ureg.Quantity(1, units).dimensionality == ureg.Quantity(1, target).dimensionality
        return "radians" if same_otherwise else "dimension"
    try:
        return float(ureg.Quantity(1.0, units).to(target).magnitude)
    except (pint.DimensionalityError, pint.OffsetUnitCalculusError):
        return "dimension"


def _convert(q: pint.Quantity, text: str, unit: str, field: str) -> float:
    factor = _factor(q.units, unit)
    if isinstance(factor, str):
        wrong = f"wrong dimension: expected a quantity convertible to {unit or 'a plain number'}, {_example(unit)}"
        raise InputError(field, text, wrong + (_ANGLE_HINTS.get(unit, "") if factor == "radians" else ""))
    if not q._ok_for_muldiv():  # an offset unit (degC, degF): a shift as well as a factor
        return float(q.to(_parse_units(unit)).magnitude)
    return q.magnitude * factor


def to_si(value, unit: str, field: str) -> float:
    """Return `value` (a number or a string such as "0.2 mm") in the SI unit `unit`.

    A bare number is taken as already in SI. Raises InputError naming `field` on an
    unparseable string, a wrong dimension, NaN or infinity.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        wanted = f"a number (SI) or a quantity in {unit}" if unit else "a number"
        raise InputError(field, value, f"expected {wanted}, {_example(unit)}")
    if isinstance(value, str):
        x = _convert(parse_quantity(value, field, unit), value, unit, field)
    else:
        x = float(value)
    if not math.isfinite(x):
        raise InputError(field, value, "must be a finite number (no NaN or inf)")
    return x
