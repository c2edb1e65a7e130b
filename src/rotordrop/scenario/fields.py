"""The scenario schema read as data: every leaf field's path, kind, SI unit, allowed range and
meaning.

Used to phrase input errors (the unit and the range of the field at fault), to suggest the
field a misspelt path meant, and by the tests that walk every field with bad values.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import types
import typing
from dataclasses import dataclass

import annotated_types as at
from pydantic import BaseModel
from pydantic.fields import FieldInfo

from .schema import Plausible, Quantity, Scenario

__all__ = ["FieldSpec", "default_text", "field_spec", "leaf_fields", "markdown_reference", "suggest", "suggest_prefix"]

# units shown beside SI in range messages
_ALSO = {"rad": ("deg", 180.0 / math.pi), "rad/s": ("rpm", 30.0 / math.pi)}


@dataclass(frozen=True)
class FieldSpec:
    """One leaf field. kind: number | count | bool | choice | text | vector | mapping | tables."""

    path: str
    kind: str
    unit: str | None = None
    sign: str | None = None  # "> 0" or ">= 0": the physical limit
    lo: float | None = None  # the plausible range (SI), sign included
    hi: float | None = None
    choices: tuple = ()
    optional: bool = False
    description: str = ""  # what the field means (its schema description)

    def allows(self, x: float) -> bool:
        """Whether the SI number `x` is inside this field's range."""
        if not math.isfinite(x):
            return False
        if self.sign == "> 0" and x <= 0 or self.sign == ">= 0" and x < 0:
            return False
        return (self.lo is None or x >= self.lo) and (self.hi is None or x <= self.hi)

    def range_text(self) -> str:
        """'0.01 to 1e+05 kg', with deg or rpm beside radians."""
        unit = f" {self.unit}" if self.unit else ""
        text = f"{self.lo:g} to {self.hi:g}{unit}"
        if self.unit in _ALSO:
            name, f = _ALSO[self.unit]
            text += f" ({self.lo * f:.4g} to {self.hi * f:.4g} {name})"
        return text


    def allowed_text(self) -> str:
        """What the field takes, in words (for `rotordrop fields`)."""
        if self.kind == "number":
            sign = {"> 0": "> 0; ", ">= 0": ">= 0; "}.get(self.sign or "", "")
            text = f"{sign}{self.range_text()}"
        elif self.kind == "count":
            text = f"whole number {self.lo} to {self.hi}"
        elif self.kind == "choice":
            text = " | ".join(map(str, self.choices))
        else:
            text = {"bool": "true | false", "text": "text", "vector": "3 numbers",
                    "mapping": "table of text", "tables": "tables by name"}[self.kind]
        return text + (" (optional)" if self.optional else "")


def _metadata(info: FieldInfo):
    """The base type and the flattened metadata of a field (through Optional and Annotated)."""
    meta = list(info.metadata)
    tp = info.annotation
    optional = False
    args = typing.get_args(tp)
    if typing.get_origin(tp) in (typing.Union, types.UnionType) and type(None) in args:
        optional = True
        tp = next(a for a in args if a is not type(None))
    while typing.get_origin(tp) is typing.Annotated:
        tp, *more = typing.get_args(tp)
        meta.extend(more)
    flat = []
    for m in meta:
        flat.extend(m.metadata if isinstance(m, FieldInfo) else [m])
    return tp, flat, optional


def _bounds(meta) -> dict:
    """unit, sign (a zero limit: "> 0" or ">= 0"), lo and hi of the flattened metadata."""
    out: dict = {}
    for m in meta:
        if isinstance(m, Quantity):
            out["unit"] = m.unit
        elif isinstance(m, Plausible):
            out["plausible"] = (m.lo, m.hi)
        elif isinstance(m, (at.Gt, at.Ge)):
            limit = m.gt if isinstance(m, at.Gt) else m.ge
            if limit == 0:
                out["sign"] = "> 0" if isinstance(m, at.Gt) else ">= 0"
            out["lo"] = limit
        elif isinstance(m, at.Le):
            out["hi"] = m.le
    if "plausible" in out:
        out["lo"], out["hi"] = out.pop("plausible")
    return out


def _spec(path: str, info: FieldInfo) -> FieldSpec:
    return dataclasses.replace(_kind(path, info), description=info.description or "")


def _kind(path: str, info: FieldInfo) -> FieldSpec:
    tp, meta, optional = _metadata(info)
    origin = typing.get_origin(tp)
    if origin is typing.Literal:
        return FieldSpec(path, "choice", choices=typing.get_args(tp), optional=optional)
    if origin is tuple:
        return FieldSpec(path, "vector", unit="", optional=optional)
    if origin is dict:  # notes (text) or the scenario's own bearings (tables)
        kind = "mapping" if typing.get_args(tp)[1] is str else "tables"
        return FieldSpec(path, kind, optional=optional)
    kind = {bool: "bool", str: "text", int: "count", float: "number"}[tp]
    b = _bounds(meta)
    if path.endswith(("contact.axial.stiffness", "contact.radial.stiffness")):
        b["unit"] = "N/m^n"
    return FieldSpec(path, kind, b.get("unit"), b.get("sign"), b.get("lo"), b.get("hi"), optional=optional)


def _walk(model: type[BaseModel], prefix: str, out: dict) -> None:
    for name, info in model.model_fields.items():
        path = f"{prefix}{name}"
        sub = info.annotation
        if isinstance(sub, type) and issubclass(sub, BaseModel):
            _walk(sub, f"{path}.", out)
        else:
            out[path] = _spec(path, info)


@functools.lru_cache(maxsize=1)
def leaf_fields() -> dict[str, FieldSpec]:
    """Every leaf field of the Scenario, by dotted path, in schema order."""
    out: dict[str, FieldSpec] = {}
    _walk(Scenario, "", out)
    return out


def field_spec(path: str) -> FieldSpec | None:
    """The spec of a leaf path; list indices (gravity_direction[0]) map to their field."""
    return leaf_fields().get(path.split("[", 1)[0])


@functools.lru_cache(maxsize=1)
def _groups() -> tuple[str, ...]:
    """Every path and every table above one (`upper`, `upper.friction`, `upper.friction.axial`)."""
    return tuple(
        sorted({".".join(p.split(".")[:i]) for p in leaf_fields() for i in range(1, p.count(".") + 2)})
    )


def suggest(path: str) -> str | None:
    """The schema path or table a misspelt or incomplete `path` most likely meant (`rotor.masss`
    -> `rotor.mass`, `rotr` -> `rotor`), or None."""
    paths = list(leaf_fields())
    tail = [p for p in paths if p.endswith("." + path.rsplit(".", 1)[-1])]
    if len(tail) >= 1 and "." not in path:
        return tail[0]
    close = difflib.get_close_matches(path, _groups(), n=1, cutoff=0.75)
    return close[0] if close else None


def suggest_prefix(prefix: str) -> list[str]:
    """The groups or paths a prefix that starts no path most likely meant: those it ends
    (`housing` -> `upper.housing`, `lower.housing`), else the closest spelling (`uper` ->
    `upper`, `upper.frction` -> `upper.friction`); empty if none is close."""
    ending = [g for g in _groups() if g.endswith("." + prefix)] if prefix else []
    return ending or difflib.get_close_matches(prefix, _groups(), n=1, cutoff=0.75)


def _cell(text) -> str:
    return str(text).replace("|", "\\|")


@functools.lru_cache(maxsize=1)
def _defaults() -> Scenario:
    return Scenario()


def default_text(path: str) -> str:
    """A leaf field's schema default as a scenario file writes it: `"71913C"`, `true`, `45.0`,
    `none` (unset: the field's description says what is used then)."""
    value = functools.reduce(getattr, path.split("."), _defaults())
    if value is None or isinstance(value, bool):
        return str(value).lower()
    return f'"{value}"' if isinstance(value, str) else str(value)


def markdown_reference() -> str:
    """The table of every field for docs/fields.md: path, default, what it takes, what it means.
    The two bearings share their fields (one row `{upper,lower}.…`, both defaults where they
    differ). docs/fields.md holds it (tested): paste this function's text there after a change."""
    rows = ["| field | default | takes | meaning |", "|---|---|---|---|"]
    for path, spec in leaf_fields().items():
        if path.startswith("lower."):
            continue  # with its upper twin
        shown, value = path, f"`{default_text(path)}`"
        if path.startswith("upper."):
            bare = path.removeprefix("upper.")
            shown = "{upper,lower}." + bare
            if default_text(f"lower.{bare}") != default_text(path):
                value += f" / `{default_text(f'lower.{bare}')}`"
        rows.append(f"| `{shown}` | {_cell(value)} | {_cell(spec.allowed_text())} | {_cell(spec.description)} |")
    return "\n".join(rows) + "\n"
