"""Load scenarios from presets, TOML files or dicts, with dotted-path overrides."""

from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import tomli_w
from pydantic import BaseModel, ValidationError

from ..errors import InputError
from .schema import Scenario

PRESET_PACKAGE = "rotordrop.scenario.presets"


def list_presets() -> dict[str, str]:
    """Preset name -> one-line description."""
    out = {}
    for entry in sorted(resources.files(PRESET_PACKAGE).iterdir(), key=lambda p: p.name):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text())
            out[entry.name[:-5]] = data.get("description", "").strip().splitlines()[0] if data.get("description") else ""
    return out


def _read_source(source) -> dict:
    if isinstance(source, Mapping):
        return _resolve_base(copy.deepcopy(dict(source)), "dict")
    text = None
    name = str(source)
    preset = resources.files(PRESET_PACKAGE).joinpath(f"{name}.toml")
    if preset.is_file():
        text = preset.read_text()
    else:
        path = Path(name)
        if path.is_file():
            text = path.read_text()
        else:
            raise InputError("scenario", name, "not a preset nor a file; presets: " + ", ".join(list_presets()))
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("scenario", name, f"not valid TOML ({exc})") from None
    return _resolve_base(data, name)


def _resolve_base(data: dict, name: str, depth: int = 0) -> dict:
    """A scenario may start from another (`base = "Pang2023"`) and change only what differs."""
    base = data.pop("base", None)
    if base is None:
        return data
    if depth > 8:
        raise InputError("base", base, "scenario bases nest too deep (a cycle?)")
    merged = _resolve_base(_read_source(base), str(base), depth + 1)
    _deep_update(merged, data)
    return merged


def _deep_update(target: dict, update: dict) -> None:
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(target.get(key), dict):
            _deep_update(target[key], value)
        else:
            target[key] = value


def parse_override(text: str) -> tuple[str, Any]:
    """Parse a CLI override `path=value`; the value is read as TOML when it can be, else as text."""
    if "=" not in text:
        raise InputError("--set", text, "expected path=value, e.g. rotor.mass='50 kg'")
    path, raw = text.split("=", 1)
    path, raw = path.strip(), raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return path, value


def _set_path(data: dict, path: str, value) -> None:
    keys = path.split(".")
    if not all(keys):
        raise InputError(path, value, "a dotted path such as rotor.mass")
    node = data
    model: type[BaseModel] | None = Scenario
    for i, key in enumerate(keys):
        fields = model.model_fields if model is not None else {}
        if key not in fields:
            where = ".".join(keys[:i]) or "the scenario"
            raise InputError(path, value, f"unknown key '{key}' in {where}; allowed: {', '.join(fields)}")
        annotation = fields[key].annotation
        sub = _submodel(annotation)
        if i == len(keys) - 1:
            node[key] = value
        else:
            if sub is None:
                raise InputError(path, value, f"'{key}' has no sub-fields")
            node = node.setdefault(key, {})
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


def load_scenario(source="Pang2023", overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Return the validated Scenario of a preset name, TOML path or dict, with overrides applied.

    Raises InputError naming the first invalid field, its value and what is allowed.
    """
    data = _read_source(source)
    for path, value in (overrides or {}).items():
        _set_path(data, path, value)
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = [p for p in err["loc"] if not str(p).startswith("function-")]
        field = ".".join(str(p) for p in loc)
        value = err.get("input", _lookup(data, loc))
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            model = Scenario
            for key in loc[:-1]:
                model = _submodel(model.model_fields[key].annotation) if model and key in model.model_fields else None
            allowed = ", ".join(model.model_fields) if model else ""
            msg = f"unknown key; allowed here: {allowed}" if allowed else "unknown key"
        elif msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        raise InputError(field, value, msg) from None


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
