"""The verdict of a run (docs/assessment.md §3): every verdict module's derived variables and
checks, gathered into the assessment block of summary.json and one line, PASS or FAIL."""

from __future__ import annotations

import math

from ..units_display import display_unit, format_number
from . import damage, stress, thermal, wear, whirl
from .criteria import Check, governing, is_flag

__all__ = [
    "MODULES",
    "assess",
    "derive",
    "judge",
    "case_metrics",
    "assessment_block",
    "verdict_line",
    "format_value",
]

#: the verdict modules, each with derive(ds, scenario) and checks(ds, scenario) (assess/__init__.py)
MODULES = (stress, thermal, damage, wear, whirl)


def derive(ds, scenario, modules=MODULES) -> dict:
    """Every module's new result variables; each module sees the variables of those before it.
    A module flagged IN_DATASET has its variables written by build_dataset already (the thermal
    network, which a streamed run advances chunk by chunk) and is only judged."""
    new = {}
    for module in modules:
        if getattr(module, "IN_DATASET", False):
            continue
        derived = module.derive(ds, scenario)
        new.update(derived)
        ds = ds.assign(derived)
    return new


def judge(ds, scenario, modules=MODULES) -> dict:
    """The assessment block of `ds`, which already holds the derived variables."""
    found, notes = [], []
    for module in modules:
        found += module.checks(ds, scenario)
        notes += module.notes(ds, scenario) if hasattr(module, "notes") else []
    return assessment_block(found, notes)


def assess(ds, scenario, modules=MODULES) -> tuple[dict, dict]:
    """(new result variables, the assessment block) of a run's dataset `ds`."""
    new = derive(ds, scenario, modules)
    return new, judge(ds.assign(new), scenario, modules)


def _jsonable(x):
    return x if not isinstance(x, float) or math.isfinite(x) else None


def _check_dict(c: Check) -> dict:
    return {k: _jsonable(v) for k, v in c.as_dict().items()}


def assessment_block(checks: list[Check], notes=()) -> dict:
    """{"passed", "governing", "checks" (governing first), "notes"}; NaN/inf become None. No
    checks at all is not a pass: nothing was judged."""
    ordered = governing(checks)
    return {
        "passed": bool(ordered) and all(c.passed for c in ordered),
        "governing": _check_dict(ordered[0]) if ordered else None,
        "checks": [_check_dict(c) for c in ordered],
        "notes": list(notes),
    }


def case_metrics(assessment: dict) -> dict:
    """The verdict as a study's case metrics (docs/assessment.md §3.4): passed, governing
    ("criterion (bearing)"), margin (the governing one) and margins[criterion][bearing]."""
    g = assessment.get("governing") or {}
    margins: dict = {}
    for c in assessment.get("checks", []):
        margins.setdefault(c["criterion"], {})[c["bearing"] or "machine"] = c["margin"]
    name = g.get("criterion")
    if name and g.get("bearing"):
        name += f" ({g['bearing']})"
    return {
        "passed": bool(assessment.get("passed")),
        "governing": name,
        "margin": g.get("margin"),
        "margins": margins,
    }


def format_value(value, unit: str, size: float | None = None) -> str:
    """`value` [SI `unit`] in engineering units (units_display), in the unit that suits `size`
    (default: the value itself), to 4 digits: 4440 MPa, 150 °C, 0.05 mm, 12.5 kN, 0.83."""
    if value is None or math.isnan(value):
        return "n/a"
    shown, factor, offset = display_unit(unit, abs(value if size is None else size))
    return f"{format_number(value, unit, factor, offset, digits=4)} {shown}".rstrip()


def verdict_line(assessment: dict) -> str:
    """ "PASS", or "FAIL: <criterion> <value> vs <limit> (<bearing>)" of the governing check
    ("FAIL: <criterion> (<bearing>)" for a flag such as whirl_runaway, whose limit is 0), then
    "; N other checks fail" where it is not the only failure."""
    g = assessment.get("governing")
    if assessment.get("passed"):
        return "PASS"
    if g is None:
        return "FAIL: nothing was checked"
    where = f" ({g['bearing']})" if g.get("bearing") else ""
    others = sum(1 for c in assessment.get("checks", ()) if not c.get("passed")) - 1
    tail = ""
    if others == 1:
        tail = "; 1 other check fails"
    elif others > 1:
        tail = f"; {others} other checks fail"
    if is_flag(g):
        return f"FAIL: {g['criterion']}{where}{tail}"
    size = max(
        (abs(v) for v in (g["value"], g["limit"]) if v is not None and math.isfinite(v)),
        default=0.0,
    )
    return (
        f"FAIL: {g['criterion']} {format_value(g['value'], g['unit'], size)} vs "
        f"{format_value(g['limit'], g['unit'], size)}{where}{tail}"
    )
