"""Load scenarios from presets, TOML files or dicts, with dotted-path overrides.

A file may start from another with `base = "..."`: a preset name, or a path relative to the
file that names it. Every failure is one InputError naming the field, the value and what is
allowed: unreadable or non-UTF-8 files, TOML errors, a `base` chain that loops, an empty file,
unknown keys (with the field they most likely meant), bad values and cross-field conflicts.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Mapping
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import tomli_w
from pydantic import BaseModel, ValidationError

from ..errors import InputError, did_you_mean
from ..inputfiles import parse_toml, read_text
from .checks import check_scenario
from .fields import field_spec, suggest
from .schema import Scenario

PRESET_PACKAGE = "rotordrop.scenario.presets"


def list_presets() -> dict[str, str]:
    """Preset name -> one-line description, by name (the default, `Pang2023`, first)."""
    out = {}
    for entry in sorted(resources.files(PRESET_PACKAGE).iterdir(), key=lambda p: p.name.removesuffix(".toml")):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text())
            out[entry.name[:-5]] = data.get("description", "").strip().splitlines()[0] if data.get("description") else ""
    return out


@lru_cache(maxsize=32)
def _preset(name: str) -> dict | None:
    """The parsed preset `name` (package data: read once), or None if there is none."""
    entry = resources.files(PRESET_PACKAGE).joinpath(f"{name}.toml")
    return tomllib.loads(entry.read_text(encoding="utf-8")) if entry.is_file() else None


def _locate(name: str, field: str, folder: Path | None) -> tuple[str, dict]:
    """(identity, data) of a preset name or a scenario file (relative to `folder` if given)."""
    preset = _preset(name)
    if preset is not None:
        return f"preset {name}", copy.deepcopy(preset)
    path = Path(name).expanduser()
    if folder is not None and not path.is_absolute():
        path = folder / path
    if not path.exists():
        where = f" (looked for {path})" if folder is not None else ""
        raise InputError(field, name, f"not a preset nor a file{where}; presets: " + ", ".join(list_presets())
                         + did_you_mean(name, list_presets()))
    return str(path.resolve()), parse_toml(read_text(path, field), name, field)


def _read_source(source, field: str = "scenario", folder: Path | None = None, chain: tuple = ()) -> dict:
    if isinstance(source, Mapping):
        return _resolve_base(copy.deepcopy(dict(source)), None, chain)
    name = str(source)
    ident, data = _locate(name, field, folder)
    if ident in chain:
        loop = " -> ".join(Path(c).name for c in (*chain, ident))
        raise InputError(field, name, f"the base chain loops ({loop}); a scenario cannot start from itself")
    if not data:
        raise InputError(field, name, "the file sets nothing (it would run the schema defaults unnoticed); "
                         'start it with base = "Pang2023" or set the fields that differ')
    if "study" in data:
        raise InputError(field, name, f"a study file, not a scenario (it has a [study] table): "
                         f"`rotordrop sweep {name}` runs it")
    here = None if ident.startswith("preset ") else Path(ident).parent
    return _resolve_base(data, here, (*chain, ident))


def _resolve_base(data: dict, folder: Path | None, chain: tuple) -> dict:
    """A scenario may start from another (`base = "Pang2023"`) and change only what differs."""
    base = data.pop("base", None)
    if base is None:
        return data
    field = f"base (in {Path(chain[-1]).name})" if chain else "base"
    if not isinstance(base, str) or not base.strip():
        raise InputError(field, base, "a preset name or a scenario file path")
    merged = _read_source(base, field, folder, chain)
    paths = _set_paths(data)
    _retract(merged, paths)
    _note_changes(merged, base, paths)
    _deep_update(merged, data)
    return merged


def _set_paths(data: dict, prefix: str = "") -> list[str]:
    """The dotted paths of the fields a scenario table sets (its notes left out)."""
    out = []
    for key, value in data.items():
        if prefix or key not in ("assumptions", "base"):
            path = f"{prefix}{key}"
            out += _set_paths(value, f"{path}.") if isinstance(value, dict) else [path]
    return out


def _about(path: str, key: str) -> bool:
    """Whether setting `path` changes what the assumption `key` is about: the key's field or one
    under it; a key without a bearing (`housing`, `friction`) is about both bearings'."""
    bare = path.partition(".")[2] if path.startswith(("upper.", "lower.")) else None
    return any(p is not None and (p == key or p.startswith(f"{key}.")) for p in (path, bare))


def _retract(data: dict, paths: list[str]) -> None:
    """Drop the inherited assumptions about the values a derived file or an override sets: they
    justify the base's value, not this scenario's (docs/inputs.md, "Files, paths, addresses")."""
    notes = data.get("assumptions")
    if isinstance(notes, dict):
        for key in [k for k in notes if any(_about(p, k) for p in paths)]:
            del notes[key]


def _note_changes(data: dict, origin: str, paths: list[str]) -> None:
    """Prefix the inherited description with what a derived file or an override changes
    ("Pang2023 with rotor.mass changed; Pang2023: …"): unchanged, it would describe the base's
    values. A description set alongside replaces it; a new name alone changes nothing."""
    changed = [p for p in paths if p not in ("name", "description", "citation")]
    text = data.get("description")
    if changed and "description" not in paths and isinstance(text, str) and text:
        data["description"] = f"{origin} with {', '.join(changed)} changed; {origin}: {text}"


def _deep_update(target: dict, update: dict) -> None:
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(target.get(key), dict):
            _deep_update(target[key], value)
        else:
            target[key] = value


def parse_override(text: str) -> tuple[str, Any]:
    """Parse a CLI override `path=value`; the value is read as TOML when it can be, else as text,
    and always as text for a text field (the bearing `61809` is a name, not a number)."""
    if "=" not in text:
        raise InputError("--set", text, "expected path=value, e.g. rotor.mass='50 kg'")
    path, raw = text.split("=", 1)
    path, raw = path.strip(), raw.strip()
    if not path:
        raise InputError("--set", text, "no field path before '='; expected path=value, e.g. rotor.mass='50 kg'")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    spec = field_spec(path)
    if spec is not None and spec.kind == "text" and not isinstance(value, str):
        value = raw
    return path, value


def _did_you_mean(path: str) -> str:
    guess = suggest(path)
    return f"did you mean '{guess}'? " if guess else ""


def _set_path(data: dict, path: str, value) -> None:
    keys = path.split(".")
    if not all(keys):
        raise InputError(path, value, "an empty name in the dotted path; expected e.g. rotor.mass")
    node = data
    model: type[BaseModel] | None = Scenario
    for i, key in enumerate(keys):
        fields = model.model_fields if model is not None else {}
        if key not in fields:
            where = ".".join(keys[:i]) or "the scenario"
            raise InputError(path, value, f"unknown key '{key}' in {where}; {_did_you_mean(path)}"
                             f"allowed: {', '.join(fields)}")
        sub = _submodel(fields[key].annotation)
        if i == len(keys) - 1:
            node[key] = value
        else:
            if sub is None:
                raise InputError(path, value, f"'{key}' has no sub-fields")
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise InputError(".".join(keys[:i + 1]), node, "a table of fields")
            model = sub


def _submodel(annotation):
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    return None


def _lookup(data, loc):
    node = data
    for key in loc:
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            return None
    return node


def _model_at(loc) -> type[BaseModel] | None:
    model: type[BaseModel] | None = Scenario
    for key in loc:
        model = _submodel(model.model_fields[key].annotation) if model and key in model.model_fields else None
    return model


def _path(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _range_message(kind: str, path: str, msg: str) -> str:
    spec = field_spec(path)
    if spec is None or spec.lo is None or spec.hi is None:
        return msg
    if spec.kind == "count":
        return f"allowed: a whole number from {spec.lo} to {spec.hi}"
    if kind in ("greater_than", "greater_than_equal") and spec.sign:
        return f"must be {'greater than 0' if spec.sign == '> 0' else 'at least 0'}; plausible range {spec.range_text()}"
    return f"outside the plausible range {spec.range_text()}"


def _choice_message(path: str, value) -> str:
    spec = field_spec(path)
    choices = [str(c) for c in spec.choices] if spec else []
    return "allowed: " + ", ".join(f"'{c}'" for c in choices) + did_you_mean(value, choices)


_PLAIN = {
    "bool_type": "allowed: true or false",
    "bool_parsing": "allowed: true or false",
    "string_type": "expected text (a quoted string)",
    "dict_type": 'expected a table, e.g. {"rotor.mass" = "why this value"}',
    "model_type": "expected a table of fields",
}


def _message(err: dict, path: str, value) -> str:
    kind, msg = err["type"], err["msg"].removeprefix("Value error, ")
    if kind == "extra_forbidden":
        model = _model_at(err["loc"][:-1])
        allowed = ", ".join(model.model_fields) if model else ""
        return f"unknown key; {_did_you_mean(path)}allowed here: {allowed}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal", "plausible_range"):
        return _range_message(kind, path, msg)
    if kind == "literal_error":
        return _choice_message(path, value)
    return _PLAIN.get(kind, msg)


_SHAPE_ERRORS = ("tuple_type", "missing", "too_long", "too_short")


def _input_error(exc: ValidationError, data: dict) -> InputError:
    err = exc.errors()[0]
    loc = [p for p in err["loc"] if not str(p).startswith("function-")]
    if err["type"] in _SHAPE_ERRORS and loc and isinstance(loc[-1], int):
        loc = loc[:-1]  # a vector of the wrong length: the vector is at fault, not an element
    path = _path(loc)
    value = _lookup(data, loc) if err["type"] in _SHAPE_ERRORS else err.get("input", _lookup(data, loc))
    spec = field_spec(path)
    if spec is not None and spec.kind == "vector" and err["type"] in _SHAPE_ERRORS:
        return InputError(path, value, "expected a vector of 3 numbers, e.g. [0, 0, -1]")
    return InputError(path or "scenario", value, _message(err, path, value))


def load_scenario(source="Pang2023", overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Return the validated Scenario of a preset name, TOML path or dict, with overrides applied.

    Raises InputError naming the first invalid field, its value and what is allowed.
    """
    _check_overrides(overrides)
    data = _read_source(source)
    for path, value in (overrides or {}).items():
        _set_path(data, path, value)
    _retract(data, list(overrides or {}))
    origin = str(source) if isinstance(source, (str, Path)) else str(data.get("name", "the scenario"))
    _note_changes(data, origin, list(overrides or {}))
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise _input_error(exc, data) from None
    scenario._overrides = dict(overrides or {})
    _attach_bearings(scenario)
    return check_scenario(scenario)


def scenario_of_results(attrs: Mapping) -> Scenario | None:
    """The scenario a results file was run with, from its attrs (`scenario_toml`, the resolved
    scenario in SI), or None where it holds none. Raises InputError if it no longer loads."""
    toml = attrs.get("scenario_toml")
    return None if toml is None else load_scenario(tomllib.loads(str(toml)))


def _check_overrides(overrides) -> None:
    if overrides is None:
        return
    if not isinstance(overrides, Mapping):
        raise InputError("overrides", overrides, "a mapping of dotted field path to value, e.g. {'rotor.mass': '50 kg'}")
    for path in overrides:
        if not isinstance(path, str):
            raise InputError("overrides key", path, "a dotted field path such as 'rotor.mass'")


def _attach_bearings(sc: Scenario) -> None:
    """Give each bearing its record (`TouchdownBearing.data`): the scenario's own `[catalogue]`
    entry of that name (checked here) or the built-in one; InputError naming `upper.bearing`
    or `lower.bearing` if neither has it."""
    from ..bearings.catalogue import get_bearing, scenario_catalogue

    own = scenario_catalogue(sc.catalogue)
    for which in ("upper", "lower"):
        tb = getattr(sc, which)
        try:
            tb._data = get_bearing(tb.bearing, own)
        except InputError as exc:
            raise InputError(f"{which}.bearing", tb.bearing, exc.allowed) from None


def _drop_none(obj):
    if isinstance(obj, dict):
        return {k: _drop_none(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple)):
        return [_drop_none(v) for v in obj]
    return obj


def scenario_to_toml(scenario: Scenario) -> str:
    """The fully resolved scenario as TOML (SI numbers; unset optional fields omitted)."""
    return tomli_w.dumps(_drop_none(scenario.model_dump(mode="json")))


Scenario.to_toml = scenario_to_toml  # type: ignore[attr-defined]
