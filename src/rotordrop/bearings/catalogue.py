"""The bearing catalogue: `data/catalogue.toml` loaded into frozen `BearingData` records.

All attributes are SI (m, rad, N, kg, kg m²). Every value in the TOML carries its source;
estimated values are flagged there and listed in `BearingData.estimates`. A scenario adds
bearings of its own in the same format (`[catalogue."NAME"]`, `scenario_catalogue`;
docs/bearings.md §3.1).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from functools import cached_property, lru_cache
from importlib import resources
from types import MappingProxyType

from ..errors import InputError, did_you_mean
from .hertz import MATERIALS, STEEL, BallHertz, Material, ball_hertz, get_material

_UNITS = {None: 1.0, "": 1.0, "m": 1.0, "mm": 1e-3, "um": 1e-6, "deg": math.pi / 180.0,
          "rad": 1.0, "N": 1.0, "kN": 1e3}

_NUMERIC = ("d", "D", "B", "d_m", "D_w", "alpha0", "f_i", "f_o", "d1", "C_r", "C_0r", "P_d",
            "mu", "preload")
_TEXT = ("description", "type", "ball_material")
_INT = ("Z",)
_FIELDS = _TEXT + _NUMERIC + _INT
TYPES = ("angular_contact", "deep_groove")

# Hertz limit of ISO 76 for ball bearings: C_0r is the load that gives this pressure.
ISO76_PRESSURE_LIMIT = 4.2e9


@dataclass(frozen=True)
class BearingData:
    """One catalogue bearing (SI).

    d, D, B: bore, outside diameter, width [m]; d_m: pitch diameter [m]; D_w: ball diameter [m];
    Z: balls per row; alpha0: nominal contact angle [rad]; f_i, f_o: groove conformities [-];
    d1: inner-ring rib/shoulder diameter [m]; C_r, C_0r: basic dynamic/static radial ratings [N];
    P_d: radial internal clearance [m] (deep groove); ball_material: "steel" | "si3n4";
    mu: bearing friction coefficient [-]; preload: axial compression per row of a face-to-face
    pair [m]; type: "angular_contact" | "deep_groove".
    sources: field -> source; estimates: field -> note, for the estimated fields.
    """

    name: str
    description: str
    type: str
    d: float
    D: float
    B: float
    d_m: float
    D_w: float
    Z: int
    alpha0: float
    f_i: float
    f_o: float
    d1: float
    C_r: float
    C_0r: float
    P_d: float
    ball_material: str
    mu: float
    preload: float
    sources: Mapping[str, str] = field(default_factory=dict, compare=False, hash=False, repr=False)
    estimates: Mapping[str, str] = field(default_factory=dict, compare=False, hash=False, repr=False)

    @property
    def angular(self) -> bool:
        """True for the angular-contact model (axial force, variable contact angle)."""
        return self.type == "angular_contact"

    @property
    def A(self) -> float:
        """Distance between the groove curvature centres at zero load, (f_i + f_o − 1) D_w [m]."""
        return (self.f_i + self.f_o - 1.0) * self.D_w

    @property
    def gamma(self) -> float:
        """γ = D_w cos α0 / d_m [-]."""
        return self.D_w * math.cos(self.alpha0) / self.d_m

    @property
    def cage_speed_ratio(self) -> float:
        """Ball-train speed / inner-ring speed for a fixed outer ring, (1 − γ)/2 [-]."""
        return 0.5 * (1.0 - self.gamma)

    @property
    def ball(self) -> Material:
        """Ball material."""
        return get_material(self.ball_material)

    @cached_property
    def hertz(self) -> BallHertz:
        """Hertz constants of one ball at the nominal contact angle (steel rings)."""
        return ball_hertz(self.D_w, self.d_m, self.alpha0, self.f_i, self.f_o, self.ball, STEEL)

    @property
    def K_n(self) -> float:
        """Combined inner + outer load–deflection constant, Q = K_n δ^1.5 [N/m^1.5]."""
        return self.hertz.K_n

    @property
    def C_p(self) -> float:
        """p_max = C_p Q^(1/3) [Pa/N^(1/3)], the larger of the inner and outer contact."""
        return self.hertz.C_p

    @property
    def ring_mass(self) -> float:
        """Inner ring as a steel tube of bore d, outside diameter d1, width B [kg]."""
        return STEEL.rho * math.pi / 4.0 * (self.d1**2 - self.d**2) * self.B

    @property
    def ring_inertia(self) -> float:
        """Polar inertia of that tube, m (d² + d1²)/8 [kg m²]."""
        return self.ring_mass * (self.d**2 + self.d1**2) / 8.0

    @property
    def ball_mass(self) -> float:
        """Mass of one ball [kg]."""
        return self.ball.rho * math.pi * self.D_w**3 / 6.0

    @property
    def ball_train_inertia_factor(self) -> float:
        """Factor on Z m_ball (d_m/2)² that gives the ball train's inertia referred to the
        inner-ring speed (fixed outer ring, same kinetic energy): orbit at (1 − γ)/2 of the ring
        speed plus ball spin at (d_m/2D_w)(1 − γ²) with a ball's J = m D_w²/10, i.e.
        ((1 − γ)/2)² + (1 − γ²)²/10 [-] (≈ 0.31). The cage is not counted."""
        g = self.gamma
        return (0.5 * (1.0 - g)) ** 2 + (1.0 - g * g) ** 2 / 10.0

    @property
    def ball_train_inertia(self) -> float:
        """Ball train's share of the rotating inertia, referred to the inner ring [kg m²]
        (per row)."""
        return self.ball_train_inertia_factor * self.Z * self.ball_mass * (0.5 * self.d_m) ** 2

    def is_estimate(self, name: str) -> bool:
        """True if field `name` is an estimate in the catalogue."""
        return name in self.estimates

    def __reduce__(self):
        """Pickled (and deep-copied) with plain dicts: a scenario holds its bearings' records
        (`TouchdownBearing.data`) and goes to worker processes; a mappingproxy cannot be pickled."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        return _bearing_data, (values | {"sources": dict(self.sources), "estimates": dict(self.estimates)},)


def _bearing_data(values: dict) -> BearingData:
    return BearingData(**values | {"sources": MappingProxyType(values["sources"]),
                                   "estimates": MappingProxyType(values["estimates"])})


class _EntryError(ValueError):
    """A catalogue entry's field `key` (None: the entry) is missing or wrong."""

    def __init__(self, key: str | None, message: str):
        super().__init__(message)
        self.key = key


def _read_toml() -> dict:
    text = resources.files("rotordrop.bearings").joinpath("data/catalogue.toml").read_text("utf-8")
    return tomllib.loads(text)["bearings"]


def _resolve(raw: dict, name: str, seen: tuple = ()) -> dict:
    """Entry `name` with its `base` chain applied (fields of the entry win)."""
    if name in seen:
        raise _EntryError("base", f"a circular base chain ({' -> '.join((*seen, name))})")
    if not isinstance(raw.get(name), dict):
        raise _EntryError("base" if seen else None, f"no entry {name!r}: known bearings: {', '.join(raw)}")
    entry = dict(raw[name])
    base = entry.pop("base", None)
    if base is None:
        return entry
    merged = _resolve(raw, base, seen + (name,))
    merged.update(entry)
    return merged


def _value(key: str, item):
    """The SI value of one field's table { value, unit?, source, estimate?, note? }."""
    if not isinstance(item, dict) or "value" not in item:
        raise _EntryError(key, "a table { value = …, unit = …, source = \"…\" }")
    if "source" not in item:
        raise _EntryError(key, "needs its source (source = \"…\": where the value comes from)")
    v = item["value"]
    if key in _TEXT:
        if not isinstance(v, str):
            raise _EntryError(key, "a text value")
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _EntryError(key, "a number")
    if key in _INT:
        if v != int(v):
            raise _EntryError(key, "a whole number")
        return int(v)
    if item.get("unit") not in _UNITS:
        raise _EntryError(key, f"unit one of {', '.join(repr(u) for u in _UNITS if u is not None)}")
    return float(v) * _UNITS[item.get("unit")]


def _check_geometry(v: dict) -> None:
    """The values a ball set needs to be a ball set: positive sizes in their order, a ball that
    fits, conformities above one half, a contact angle below 90°."""
    rules = (
        ("type", v["type"] in TYPES, f"one of {', '.join(TYPES)}"),
        ("ball_material", v["ball_material"].lower() in MATERIALS, f"one of {', '.join(MATERIALS)}"),
        ("d", 0 < v["d"] < v["D"], "a bore > 0 and below D"),
        ("B", v["B"] > 0, "> 0"),
        ("d_m", v["d"] < v["d_m"] < v["D"], "a pitch diameter between d and D"),
        ("D_w", 0 < v["D_w"] < (v["D"] - v["d"]) / 2, "a ball diameter > 0 that fits between the rings"),
        ("d1", v["d"] < v["d1"] < v["D"], "a rib diameter between d and D"),
        ("Z", v["Z"] >= 3, "at least 3 balls"),
        ("alpha0", 0 <= v["alpha0"] < math.pi / 2, "a contact angle from 0 to below 90 deg"),
        ("f_i", v["f_i"] > 0.5, "a groove conformity above 0.5"),
        ("f_o", v["f_o"] > 0.5, "a groove conformity above 0.5"),
        ("C_r", v["C_r"] > 0, "> 0"),
        ("C_0r", v["C_0r"] > 0, "> 0"),
        ("P_d", v["P_d"] >= 0, ">= 0"),
        ("mu", v["mu"] >= 0, ">= 0"),
        ("preload", v["preload"] >= 0, ">= 0"),
    )
    for key, ok, allowed in rules:
        if not ok:
            raise _EntryError(key, allowed)


def _build(name: str, entry: dict) -> BearingData:
    unknown = set(entry) - set(_FIELDS)
    if unknown:
        raise _EntryError(sorted(unknown)[0], f"not a catalogue field; the fields: {', '.join(_FIELDS)}")
    values, sources, estimates = {}, {}, {}
    for key in _FIELDS:
        if key not in entry:
            raise _EntryError(key, "missing (give it, or start the entry from one that has it: base = …)")
        values[key] = _value(key, entry[key])
        sources[key] = entry[key]["source"]
        if entry[key].get("estimate", False):
            estimates[key] = entry[key].get("note", "estimate")
    _check_geometry(values)
    return BearingData(name=name, sources=MappingProxyType(sources),
                       estimates=MappingProxyType(estimates), **values)


@lru_cache(maxsize=1)
def _catalogue() -> dict[str, BearingData]:
    raw = _read_toml()
    return {name: _build(name, _resolve(raw, name)) for name in raw}


def scenario_catalogue(entries: Mapping[str, dict]) -> dict[str, BearingData]:
    """A scenario's own bearings: its `[catalogue."NAME"]` tables, each in the built-in
    catalogue's format, `base` naming a built-in entry or another of these. InputError naming
    `catalogue.NAME.FIELD` for a missing, unsourced or impossible value."""
    raw = {**_read_toml(), **entries}
    out = {}
    for name, entry in entries.items():
        where = f"catalogue.{name}"
        if name in _catalogue():
            raise InputError(where, name, "the name of a built-in bearing; give yours its own (base = "
                             f"\"{name}\" starts from the built-in one)")
        if not isinstance(entry, dict):
            raise InputError(where, entry, "a table of the catalogue's fields (docs/bearings.md §3.1)")
        resolved = {}
        try:
            resolved = _resolve(raw, name)
            out[name] = _build(name, resolved)
        except _EntryError as exc:
            item = resolved.get(exc.key, entry.get(exc.key, "missing")) if exc.key else name
            shown = item.get("value", item) if isinstance(item, dict) else item  # base's, if inherited
            raise InputError(f"{where}.{exc.key}" if exc.key else where, shown, str(exc)) from None
    return out


def list_bearings() -> list[str]:
    """Names of the catalogue bearings."""
    return list(_catalogue())


def get_bearing(name: str, own: Mapping[str, BearingData] | None = None) -> BearingData:
    """The bearing `name`: one of `own` (a scenario's, `scenario_catalogue`) or of the built-in
    catalogue; raises InputError("bearing", name, ...) if neither has it."""
    cat = {**_catalogue(), **(own or {})}
    try:
        return cat[name]
    except (KeyError, TypeError):
        raise InputError("bearing", name, "known bearings: " + ", ".join(cat)
                         + ("" if own else "; a scenario adds its own in [catalogue] (docs/bearings.md §3.1)")
                         + did_you_mean(name, cat)) from None
