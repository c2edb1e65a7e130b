"""SI numbers shown in engineering units: "4150 MPa", "12.3 kN", "0.21 mm", "20 000 r/min",
"85 °C" (the one place that chooses display units; the report and the CLI both use it).

Results and summary.json stay in SI (docs/outputs.md); only what a person reads is converted.
Each SI unit maps to a display rule: a fixed unit (lengths in mm, speeds in r/min,
temperatures in °C, angles in °) or an SI prefix chosen by magnitude (N, kN, MN; MPa;
ms, s; J, kJ, MJ). Numbers keep three significant digits, with no exponent and with digits
grouped in threes by a space; dimensionless numbers outside 1e-3 … 1e5, and numbers below
1e-3 of the unit they are shown in (a column's small values beside its large ones), are
written "1.4e-3".
"""

from __future__ import annotations

import math
import re

__all__ = [
    "canonical_key",
    "display_unit",
    "format_number",
    "split_quantity",
    "format_quantity",
    "pretty_unit",
    "format_metric",
    "metric_unit",
    "metric_label",
]

MISSING = "—"

# SI unit -> [(display unit, SI per display unit, smallest |SI value| shown in it)], largest first
_PREFIXED = {
    "N": [("MN", 1e6, 1e6), ("kN", 1e3, 1e3), ("N", 1.0, 0.0)],
    "Pa": [("MPa", 1e6, 1e5), ("kPa", 1e3, 1e3), ("Pa", 1.0, 0.0)],  # MPa, as ISO 76 states limits
    "J": [("MJ", 1e6, 1e6), ("kJ", 1e3, 1e3), ("J", 1.0, 0.0)],
    "W": [("MW", 1e6, 1e6), ("kW", 1e3, 1e3), ("W", 1.0, 0.0)],
    "s": [("s", 1.0, 0.1), ("ms", 1e-3, 0.0)],
    "m": [("mm", 1e-3, 1e-5), ("µm", 1e-6, 0.0)],
}
# the display unit of a zero (or of a column of zeros), where the smallest prefix would read
# oddly beside its neighbours ("0 Pa" beside "1642 MPa", "0 µm" beside "0.2 mm")
_ZERO = {"Pa": "MPa", "m": "mm", "s": "s"}
# SI unit -> (display unit, SI per display unit, offset): shown = SI / factor - offset
_FIXED = {
    "rad/s": ("r/min", math.pi / 30.0, 0.0),
    "rad": ("°", math.pi / 180.0, 0.0),
    "K": ("°C", 1.0, 273.15),
    "m/s": ("m/s", 1.0, 0.0),
    "kg": ("kg", 1.0, 0.0),
    "m/s2": ("m/s²", 1.0, 0.0),
    "m/s**2": ("m/s²", 1.0, 0.0),
}
# unit suffixes of summary keys (docs/metrics.md: every key carries its SI unit), longest first
_KEY_SUFFIXES = (
    ("_rad_s", "rad/s"),
    ("_m_s2", "m/s**2"),
    ("_m_s", "m/s"),
    ("_Pa", "Pa"),
    ("_kg", "kg"),
    ("_N", "N"),
    ("_m", "m"),
    ("_s", "s"),
    ("_J", "J"),
    ("_W", "W"),
    ("_K", "K"),
)
_BEARING_SUFFIX = re.compile(r"_(upper|lower)$")
_WINDOW_IN_KEY = re.compile(r"(\d+)p(\d+)_(\d+)p(\d+)s\b")
_DECIMAL_IN_KEY = re.compile(r"(\d+)p(\d+)s\b")


def _group(text: str) -> str:
    """'20000.5' -> '20 000.5' (the integer part in groups of three)."""
    sign, text = ("-", text[1:]) if text.startswith("-") else ("", text)
    whole, _, frac = text.partition(".")
    if len(whole) > 4:  # 4-digit numbers stay whole ("1234 N"), as SI style allows
        whole = f"{int(whole):,}".replace(",", " ")
    return sign + whole + (f".{frac}" if frac else "")


def _number(x: float, digits: int = 3) -> str:
    """x to `digits` significant digits, fixed-point (no exponent), trailing zeros dropped."""
    if x == 0:
        return "0"
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(x))))
    text = f"{round(x, decimals):.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return _group("0" if text in ("-0", "") else text)


def _exponent(x: float) -> str:
    """'1.4e-3': two significant digits and an exponent, for numbers fixed-point cannot show."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa.removesuffix('.0')}e{int(exponent)}"


def _dimensionless(x: float) -> str:
    return _exponent(x) if x != 0 and not 1e-3 <= abs(x) < 1e5 else _number(x)


def display_unit(unit: str, magnitude: float) -> tuple[str, float, float]:
    """(display unit, SI per display unit, offset) for SI values of about `magnitude` in `unit`
    (shown = SI / factor - offset); a unit without a rule is shown as it is.

    One call per table column keeps a column in one unit (``magnitude``: its largest |value|).
    """
    if unit in _PREFIXED:
        rounded = abs(float(f"{magnitude:.3g}")) if math.isfinite(magnitude) else 0.0
        if rounded == 0 and unit in _ZERO:
            return next(
                (name, factor, 0.0) for name, factor, _ in _PREFIXED[unit] if name == _ZERO[unit]
            )
        name, factor, _ = next(p for p in _PREFIXED[unit] if rounded >= p[2])
        return name, factor, 0.0
    if unit in _FIXED:
        return _FIXED[unit]
    return ("" if unit == "1" else pretty_unit(unit)), 1.0, 0.0


def pretty_unit(unit: str) -> str:
    """A pint unit string for reading: 'kg*m**2' -> 'kg·m²', 'N/m**1.5' -> 'N/m^1.5',
    'rpm' -> 'r/min'."""
    if unit in ("rpm", "r_per_min", "revolution / minute"):
        return "r/min"
    for power, sup in (("**2", "²"), ("**3", "³")):
        unit = re.sub(re.escape(power) + r"(?![\d.])", sup, unit)
    return unit.replace("**", "^").replace("*", "·")


def format_number(
    value, unit: str, factor: float = 1.0, offset: float = 0.0, digits: int = 3
) -> str:
    """The number of an SI `value` shown in a display unit of `display_unit` (no unit text);
    non-numbers as text ('—' for None, 'yes'/'no' for flags)."""
    if value is None:
        return MISSING
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int) and unit in ("", "1"):
        return _group(str(value))
    if not isinstance(value, (int, float)):
        return str(value)
    x = float(value)
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if unit in ("", "1"):
        return _dimensionless(x)
    shown = x / factor - offset
    if unit in _FIXED and abs(shown) >= 100:
        return _group(f"{shown:.0f}")  # 20 000 r/min, 150 °C: whole units
    if 0 < abs(shown) < 1e-3:  # far below its column's unit: "3.1e-7", not "0.000000312"
        return _exponent(shown)
    return _number(shown, digits)


def split_quantity(value, unit: str = "") -> tuple[str, str]:
    """(number text, display unit) of an SI `value` in `unit`; non-numbers as text, no unit.

    >>> split_quantity(4.15e9, "Pa"), split_quantity(2094.395, "rad/s")
    (('4150', 'MPa'), ('20 000', 'r/min'))
    """
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not numeric or math.isnan(float(value)):
        return format_number(value, unit), ""
    name, factor, offset = display_unit(unit, abs(float(value)))
    return format_number(value, unit, factor, offset), name


def format_quantity(value, unit: str = "") -> str:
    """'4150 MPa' for format_quantity(4.15e9, 'Pa'); '—' for None."""
    number, shown = split_quantity(value, unit)
    if not shown:
        return number
    return f"{number}{shown}" if shown == "°" else f"{number} {shown}"


def canonical_key(key: str) -> str:
    """A flattened study key with its sub-key moved before the unit, as summary keys spell
    it: 'peak_radial_force_N.upper' -> 'peak_radial_force_upper_N' ('paper.' prefix kept)."""
    prefix, stem = ("paper.", key[6:]) if key.startswith("paper.") else ("", key)
    if "." not in stem:
        return key
    base, sub = stem.split(".", 1)
    sub = sub.replace(".", "_")
    suffix = next((s for s, _ in _KEY_SUFFIXES if base.endswith(s)), "")
    return f"{prefix}{base[: len(base) - len(suffix)]}_{sub}{suffix}"


def metric_unit(key: str) -> str:
    """SI unit of a summary key: the metric registry's (docs/metrics.md), else its suffix."""
    from .analysis.metrics import metric

    key = canonical_key(key)
    entry = metric(key)
    if entry is not None:
        return entry.unit
    stem = key.removeprefix("paper.")
    return next((unit for suffix, unit in _KEY_SUFFIXES if stem.endswith(suffix)), "")


def format_metric(key: str, value) -> str:
    """A summary value in engineering units, e.g. ('peak_axial_force_N', 2795.3) -> '2.8 kN'."""
    return format_quantity(value, metric_unit(key))


def metric_label(key: str) -> str:
    """A summary key in words: 'peak_radial_force_upper_N' -> 'peak radial force, upper';
    'mean_axial_force_after_0p1s_N' -> 'mean axial force after 0.1 s'."""
    key = canonical_key(key)
    stem = key.removeprefix("paper.")
    unit = metric_unit(key)
    for suffix, suffix_unit in _KEY_SUFFIXES:
        if suffix_unit == unit and stem.endswith(suffix):
            stem = stem[: -len(suffix)]
            break
    stem = _WINDOW_IN_KEY.sub(r"\1.\2–\3.\4 s", stem)
    stem = _DECIMAL_IN_KEY.sub(r"\1.\2 s", stem)
    stem = re.sub(r"(\d)p(\d)", r"\1.\2", stem)
    stem = _BEARING_SUFFIX.sub(r", \1", stem)
    return stem.replace("_", " ").replace("hertz", "Hertz")
