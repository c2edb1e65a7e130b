"""Study files: what to sweep, over which scenario fields, and how.

A study is a base scenario (a preset name or a scenario TOML) plus overrides along dotted
schema paths (``rotor.mass``, ``drop.speed``, ``upper.clearance.axial`` …). It expands into a
list of cases; each case is ``(base, overrides)`` and is independent of the others.

Modes:

- ``grid``: the cartesian product of every ``[[axis]]`` (one study dimension per axis);
- ``zip``: the axes walked side by side (all the same length, one ``case`` dimension);
- ``random``: ``samples`` draws of every ``[[random]]`` entry (one ``case`` dimension).

Values keep the user's spelling (``"25 kg"``) in the overrides, so the scenario schema does the
unit conversion; the study dataset's coordinates are the magnitudes in the axis's unit.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..errors import InputError, did_you_mean
from ..inputfiles import read_toml

__all__ = ["Study", "Case", "Axis", "load_study", "study_from_dict", "expand_cases"]

Scalar = str | float | int | bool


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class AxisSpec(_Strict):
    path: str = Field(min_length=1)
    values: list[Scalar] | None = None
    start: float | None = None
    stop: float | None = None
    num: int | None = Field(None, ge=1)
    unit: str = ""
    spacing: Literal["linear", "log"] = "linear"
    name: str | None = None

    @model_validator(mode="after")
    def _one_form(self):
        has_values = self.values is not None
        has_range = any(v is not None for v in (self.start, self.stop, self.num))
        if has_values == has_range:
            raise ValueError("give either values = [...] or start, stop and num (with unit)")
        if has_range and None in (self.start, self.stop, self.num):
            raise ValueError("start, stop and num must all be given")
        if has_values and not self.values:
            raise ValueError("values must not be empty")
        if self.spacing == "log" and has_range and (self.start <= 0 or self.stop <= 0):
            raise ValueError("log spacing needs start > 0 and stop > 0")
        return self


class RandomSpec(_Strict):
    path: str = Field(min_length=1)
    distribution: Literal["uniform", "normal", "lognormal", "choice"]
    parameters: dict[str, Any] = Field(default_factory=dict)
    unit: str = ""
    samples: int | None = Field(None, ge=1)
    seed: int | None = None

    @model_validator(mode="after")
    def _parameters(self):
        need = {
            "uniform": ({"low", "high"}, set()),
            "normal": ({"mean", "std"}, set()),
            "lognormal": ({"mean", "sigma"}, set()),
            "choice": ({"values"}, {"weights"}),
        }[self.distribution]
        keys = set(self.parameters)
        missing, extra = need[0] - keys, keys - need[0] - need[1]
        if missing or extra:
            raise ValueError(
                f"{self.distribution} takes parameters {sorted(need[0] | need[1])}"
                + (f"; missing {sorted(missing)}" if missing else "")
                + (f"; unknown {sorted(extra)}" if extra else ""))
        p = self.parameters
        if self.distribution == "choice":
            if not isinstance(p["values"], list) or not p["values"]:
                raise ValueError("choice: values must be a non-empty list")
            if "weights" in p:
                w = p["weights"]
                if (not isinstance(w, list) or len(w) != len(p["values"])
                        or any(not isinstance(x, (int, float)) or x < 0 for x in w) or sum(w) <= 0):
                    raise ValueError("choice: weights must be non-negative numbers, one per value")
        else:
            for k in need[0]:
                if isinstance(p[k], bool) or not isinstance(p[k], (int, float)):
                    raise ValueError(f"{self.distribution}: parameter {k} must be a number (in unit)")
            if self.distribution == "uniform" and not p["high"] > p["low"]:
                raise ValueError("uniform: high must exceed low")
            if self.distribution in ("normal", "lognormal"):
                spread = p["std"] if self.distribution == "normal" else p["sigma"]
                if spread < 0:
                    raise ValueError("the spread (std / sigma) must be >= 0")
        return self


class StudyHeader(_Strict):
    name: str = Field(min_length=1)
    base: str = "Pang2023"
    mode: Literal["grid", "zip", "random"] = "grid"
    description: str = ""
    samples: int | None = Field(None, ge=1)
    seed: int = 0
    keep_results: Literal["all", "none"] | dict[str, list[Scalar]] = "none"
    set: dict[str, Scalar] = Field(default_factory=dict)


class StudyFile(_Strict):
    study: StudyHeader
    axis: list[AxisSpec] = Field(default_factory=list)
    random: list[RandomSpec] = Field(default_factory=list)


# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Axis:
    """One swept field: the overrides passed to the scenario and the numeric coordinate."""

    path: str
    name: str
    values: tuple  # what goes into the overrides (user spelling, e.g. "25 kg")
    coords: tuple  # magnitudes in `unit` (floats), or strings for non-numeric values
    unit: str


@dataclass(frozen=True)
class Case:
    index: int
    overrides: dict
    position: tuple  # grid: index along each axis; zip/random: (index,)
    coords: dict  # axis name -> coordinate value of this case


@dataclass
class Study:
    name: str
    base: str
    mode: str
    axes: list[Axis]
    fixed: dict
    cases: list[Case]
    keep_results: Any = "none"
    description: str = ""
    source_text: str = ""
    source_path: Path | None = None
    extra_attrs: dict = field(default_factory=dict)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes) if self.mode == "grid" else ("case",)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes) if self.mode == "grid" else (len(self.cases),)

    def fingerprint(self) -> str:
        """Hash of what defines the cases: a resumed study must have the same one."""
        blob = json.dumps([self.base, self.mode, [c.overrides for c in self.cases]],
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def keeps(self, case: Case) -> bool:
        """Whether this case's full results (results.nc) are stored."""
        k = self.keep_results
        if k == "all":
            return True
        if k == "none" or not k:
            return False
        by_path = {a.path: a for a in self.axes}
        for path, wanted in k.items():
            axis = by_path.get(path)
            if axis is None:
                return False
            have = case.coords[axis.name]
            if not any(_same_value(have, _magnitude(w, axis.unit, path)[0]) for w in wanted):
                return False
        return True

    def manifest(self) -> dict:
        return {
            "name": self.name,
            "base": self.base,
            "mode": self.mode,
            "dims": list(self.dims),
            "shape": list(self.shape),
            "axes": [{"path": a.path, "name": a.name, "unit": a.unit, "values": list(a.values),
                      "coords": list(a.coords)} for a in self.axes],
            "set": self.fixed,
            "fingerprint": self.fingerprint(),
            "cases": [{"index": c.index, "overrides": c.overrides, "position": list(c.position)}
                      for c in self.cases],
        }


# --------------------------------------------------------------------------------------


def _same_value(a, b) -> bool:
    if isinstance(a, str) or isinstance(b, str):
        return str(a) == str(b)
    return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)


def _magnitude(value, unit: str, field: str):
    """(coordinate, unit) of a study value: the magnitude in `unit` (or the value's own unit).

    Non-numeric strings (``"balls"``) are kept as strings.
    """
    if isinstance(value, bool):
        return str(value).lower(), ""
    if isinstance(value, (int, float)):
        return float(value), unit
    from ..units import ureg

    try:
        q = ureg.Quantity(str(value).strip())
    except Exception:
        return str(value), ""
    if not hasattr(q, "magnitude") or isinstance(q.magnitude, str):
        return str(value), ""
    try:
        if unit:
            return float(q.to(unit).magnitude), unit
        return float(q.magnitude), f"{q.units:~}" if not q.dimensionless else ""
    except Exception:
        raise InputError(field, value, f"not convertible to the axis unit {unit!r}") from None


def _axis_from_values(path: str, name: str, values: list, unit: str) -> Axis:
    explicit = bool(unit)
    parsed = [_magnitude(v, unit, path) for v in values]
    if not explicit:
        units = {u for (c, u) in parsed if not isinstance(c, str) and u}
        bare = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if units and bare:
            raise InputError(f"axis {path}", values, "mix of bare numbers (SI) and quantities; give every value a unit or set axis.unit")
        if units:
            unit = _magnitude(next(v for v, (c, u) in zip(values, parsed) if u), "", path)[1]
            parsed = [_magnitude(v, unit, path) for v in values]
    coords = [c for c, _ in parsed]
    if len({isinstance(c, str) for c in coords}) > 1:  # e.g. ["balls", "1 m"]: keep as labels
        coords, unit = [str(v) for v in values], ""
    if all(isinstance(c, str) for c in coords):
        unit = ""
    overrides = [f"{v} {unit}" if (explicit and isinstance(v, (int, float))
                                    and not isinstance(v, bool)) else v for v in values]
    return Axis(path=path, name=name, values=tuple(overrides), coords=tuple(coords), unit=unit)


def _fmt(x: float, unit: str):
    return f"{float(x)!r} {unit}" if unit else float(x)


def _draw(spec: RandomSpec, n: int, rng: np.random.Generator) -> list:
    p = spec.parameters
    if spec.distribution == "uniform":
        return list(rng.uniform(p["low"], p["high"], n))
    if spec.distribution == "normal":
        return list(rng.normal(p["mean"], p["std"], n))
    if spec.distribution == "lognormal":
        return list(rng.lognormal(p["mean"], p["sigma"], n))
    values = p["values"]
    w = p.get("weights")
    prob = None if w is None else np.asarray(w, float) / float(np.sum(w))
    idx = rng.choice(len(values), size=n, p=prob)
    return [values[i] for i in idx]


def _pydantic_to_input_error(exc: ValidationError, where: str) -> InputError:
    err = exc.errors()[0]
    loc = ""
    for part in err.get("loc", ()):
        loc += f"[{part}]" if isinstance(part, int) else (f".{part}" if loc else str(part))
    allowed = (_unknown_key(err["loc"], err.get("input")) if err["type"] == "extra_forbidden"
               else err.get("msg", "invalid").removeprefix("Value error, "))
    return InputError(f"{where}: {loc}" if loc else where, err.get("input"), allowed)


def _unknown_key(loc: tuple, value) -> str:
    """What an unknown key's table takes instead, the key most likely meant, and where the axes
    go if a list of tables (`[[study.axes]]`) was put inside [study]."""
    key = str(loc[-1])
    table = {(): StudyFile, ("study",): StudyHeader, ("axis",): AxisSpec, ("random",): RandomSpec}.get(
        tuple(p for p in loc[:-1] if not isinstance(p, int)))
    allowed = list(table.model_fields) if table else []
    hint = did_you_mean(key, allowed)
    if table is StudyHeader and isinstance(value, list):
        hint = "; [[axis]] and [[random]] are tables of their own, after [study] (docs/studies.md)"
    return "unknown key" + (f"; allowed here: {', '.join(allowed)}" if allowed else "") + hint


def study_from_dict(data: dict, *, source_text: str = "", source_path: Path | None = None,
                    where: str = "study") -> Study:
    """Validate a parsed study file and expand it into cases."""
    if isinstance(data, dict) and "study" not in data:
        raise InputError(f"{where}: study", "missing", "a study file starts with a [study] table (name, base, "
                         "mode) and its [[axis]] tables (docs/studies.md); a file without one is a scenario, "
                         "which `rotordrop run` runs")
    try:
        spec = StudyFile.model_validate(data)
    except ValidationError as exc:
        raise _pydantic_to_input_error(exc, where) from None
    head = spec.study
    base = head.base
    if source_path is not None and (base.endswith(".toml") or "/" in base):
        p = Path(base)
        if not p.is_absolute():
            p = (source_path.parent / p).resolve()
        if not p.exists():
            raise InputError(f"{where}: study.base", base, "a preset name or an existing scenario TOML file")
        base = str(p)

    fixed = dict(head.set)
    paths_seen: set[str] = set()
    names_seen: set[str] = set()

    def _claim(path: str, name: str, kind: str):
        if path in paths_seen:
            raise InputError(f"{where}: {kind}.path", path, "each field may be swept only once")
        if path in fixed:
            raise InputError(f"{where}: {kind}.path", path, "already fixed in [study.set]; sweep it or fix it, not both")
        if name in names_seen or name == "case":
            raise InputError(f"{where}: {kind}.name", name, "axis names must be unique and not 'case'")
        if "/" in name:
            raise InputError(f"{where}: {kind}.name", name, "a dimension name must not contain '/'")
        paths_seen.add(path)
        names_seen.add(name)

    axes: list[Axis] = []
    cases: list[Case] = []
    if head.mode in ("grid", "zip"):
        if spec.random:
            raise InputError(f"{where}: random", "[[random]]", f"only allowed with mode = 'random' (mode is {head.mode!r})")
        if not spec.axis:
            raise InputError(f"{where}: axis", [], "a grid or zip study needs at least one [[axis]]")
        for a in spec.axis:
            name = a.name or a.path
            _claim(a.path, name, "axis")
            if a.values is not None:
                axes.append(_axis_from_values(a.path, name, list(a.values), a.unit))
            else:
                if a.spacing == "log":
                    xs = np.geomspace(a.start, a.stop, a.num)
                else:
                    xs = np.linspace(a.start, a.stop, a.num)
                xs = [float(x) for x in xs]
                axes.append(Axis(a.path, name, tuple(_fmt(x, a.unit) for x in xs), tuple(xs), a.unit))
        for a in axes if head.mode == "grid" else ():
            if len(set(map(str, a.coords))) != len(a.coords):
                raise InputError(f"{where}: axis {a.path}", list(a.values), "values must be distinct")
        if head.mode == "grid":
            positions = itertools.product(*(range(len(a.values)) for a in axes))
            for i, pos in enumerate(positions):
                ov = dict(fixed)
                ov.update({a.path: a.values[j] for a, j in zip(axes, pos)})
                cases.append(Case(i, ov, tuple(pos), {a.name: a.coords[j] for a, j in zip(axes, pos)}))
        else:
            lengths = {len(a.values) for a in axes}
            if len(lengths) != 1:
                raise InputError(f"{where}: axis", {a.path: len(a.values) for a in axes},
                                 "zip mode needs every axis to have the same number of values")
            for i in range(lengths.pop()):
                ov = dict(fixed)
                ov.update({a.path: a.values[i] for a in axes})
                cases.append(Case(i, ov, (i,), {a.name: a.coords[i] for a in axes}))
    else:
        if spec.axis:
            raise InputError(f"{where}: axis", "[[axis]]", "random mode takes [[random]] entries, not [[axis]]")
        if not spec.random:
            raise InputError(f"{where}: random", [], "a random study needs at least one [[random]] entry")
        counts = {r.samples for r in spec.random if r.samples is not None}
        if head.samples is not None:
            counts.add(head.samples)
        if len(counts) != 1:
            raise InputError(f"{where}: samples", sorted(counts) or None,
                             "give one number of samples (study.samples or the same samples in every [[random]])")
        n = counts.pop()
        for k, r in enumerate(spec.random):
            _claim(r.path, r.path, "random")
            seed = r.seed if r.seed is not None else [head.seed, k]
            draws = _draw(r, n, np.random.default_rng(seed))
            if r.distribution == "choice":
                axes.append(_axis_from_values(r.path, r.path, draws, r.unit))
            else:
                xs = [float(x) for x in draws]
                axes.append(Axis(r.path, r.path, tuple(_fmt(x, r.unit) for x in xs), tuple(xs), r.unit))
        for i in range(n):
            ov = dict(fixed)
            ov.update({a.path: a.values[i] for a in axes})
            cases.append(Case(i, ov, (i,), {a.name: a.coords[i] for a in axes}))

    keep = head.keep_results
    if isinstance(keep, dict):
        for path in keep:
            if path not in paths_seen:
                raise InputError(f"{where}: study.keep_results", path, f"must name a swept field: {sorted(paths_seen)}")
    study = Study(name=head.name, base=base, mode=head.mode, axes=axes, fixed=fixed, cases=cases,
                  keep_results=keep, description=head.description, source_text=source_text,
                  source_path=source_path)
    if isinstance(keep, dict):  # fail now on an unconvertible keep value, not mid-study
        for c in cases[:1]:
            study.keeps(c)
    return study


def load_study(path) -> Study:
    """Read and validate a study TOML file (InputError on any problem)."""
    path = Path(path)
    text, data = read_toml(path, "study")
    return study_from_dict(data, source_text=text, source_path=path.resolve(), where=path.name)


def expand_cases(study: Study) -> list[Case]:
    return list(study.cases)
