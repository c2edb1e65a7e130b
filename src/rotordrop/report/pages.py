"""What the report's pages show (the templates' contexts): a run's verdict, metrics, solver,
figures and scenario; a study's key metrics over its axes, its cases and figures."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import xarray as xr

from rotordrop.analysis import metrics as analysis_metrics
from rotordrop.assess.criteria import flag_text, is_flag
from rotordrop.assess.verdict import verdict_line
from rotordrop.display import number_warnings, stopped_label, title
from rotordrop.studies.storage import JSON_LIST
from rotordrop.units_display import (
    canonical_key,
    display_unit,
    format_number,
    format_quantity,
    metric_label,
    metric_unit,
    pretty_unit,
    split_quantity,
)

from .html import figure_items, open_dataset, read_json, render_markdown
from .interactive import axis_title, tick

__all__ = ["run_context", "study_context", "MAX_STUDY_ROWS", "KEY_METRICS"]

MAX_STUDY_ROWS = 2000
MAX_METRIC_PLOTS = 8
#: an interactive figure of a longer run is drawn from this many samples at most
MAX_INTERACTIVE_SAMPLES = 200_000

#: summary keys shown in the solver box, not among the metrics
_SOLVER_KEYS = (
    "solver_method",
    "solver_status",
    "solver_message",
    "solver_steps",
    "solver_nfev",
    "solver_rejected",
    "wall_time_s",
    "rotordrop_version",
)
#: status keys of every summary (docs/outputs.md "Failed runs say so"): shown as alerts/solver
_STATUS_KEYS = (
    "ok",
    "complete",
    "metrics_scope",
    "metrics_valid_until_s",
    "metrics_omitted",
    "assessment",
    "scenario_name",
)
#: the study metrics plotted over the swept axes, when a study has them (paper names too)
KEY_METRICS = (
    *analysis_metrics.KEY_METRICS,
    "orbit_max_radius_m",
    "max_rotor_axial_displacement_m",
    "max_axial_displacement_m",
    "ring_spinup_time_upper_s",
)


# --- run --------------------------------------------------------------------------------------


def run_context(directory: Path, notes: list[str]) -> dict:
    summary, why = _read_object(directory / "summary.json")
    ds, status, results_note, computed = _read_results(directory, summary is None)
    if summary is None:
        summary = computed if computed is not None else {}
        how = "the summary below is computed from results.nc" if computed else "no summary to show"
        notes = notes + [f"{why}: {how}"]
    attrs = dict(ds.attrs) if ds is not None else {}
    name = attrs.get("scenario_name") or (
        summary.get("scenario_name") if isinstance(summary, dict) else None
    )
    # the run's --set overrides belong to its name, as in the CLI's and results.nc's title
    label = title(name, attrs.get("overrides")) if name else directory.resolve().name
    interactive = _interactive_run_figures(ds)
    return {
        "title": f"rotordrop run: {label}",
        "kind": "run",
        "alerts": _status_alerts(summary, status) + _number_alerts(summary),
        "notes": notes,
        "verdict": _verdict(summary.get("assessment") if isinstance(summary, dict) else None),
        "metrics": _metric_rows(summary),
        "solver": _solver_rows(attrs, summary),
        "results_note": results_note,
        "figure_items": figure_items(directory, interactive),
        "scenario": _scenario(attrs.get("scenario_toml"), attrs.get("scenario_name")),
        "interactive": bool(interactive),
    }


def _read_object(path: Path) -> tuple[dict | None, str | None]:
    """(a JSON file's object, None), or (None, why not) where it is missing or unreadable."""
    if not path.is_file():
        return None, f"no {path.name} in this directory"
    data = read_json(path)
    unreadable = f"{path.name} could not be read"
    if not isinstance(data, dict):
        return None, f"{path.name} holds no JSON object"
    if unreadable in data:
        return None, f"{unreadable} ({data[unreadable]})"
    return data, None


def _read_results(directory: Path, want_summary: bool):
    """(the variables the interactive figures need, run status, a note if unreadable, the
    summary computed from the file if `want_summary`: no usable summary.json)."""
    from rotordrop.analysis.status import run_status
    from rotordrop.plots.reading import thinned
    from rotordrop.simulate import open_results, summary_from_results

    results = directory / "results.nc"
    if not results.is_file():
        return None, None, "no results.nc in this directory", None
    try:
        with open_results(results) as ds:  # lazily, block by block: a run of any length
            status = run_status(ds)
            computed = summary_from_results(ds) if want_summary else None
            wanted = ("orbit_x", "orbit_y", "axial_force", "radial_force", "radial_clearance")
            return thinned(ds, MAX_INTERACTIVE_SAMPLES, wanted).load(), status, None, computed
    except (OSError, ValueError, KeyError) as exc:  # a damaged file should not stop the report
        return None, None, f"results.nc could not be read: {exc}", None


def _interactive_run_figures(ds) -> dict:
    """File name -> plotly HTML for the figures where zooming helps; {} without the data."""
    from .interactive import forces_figure, orbit_figure

    out = {}
    if ds is None or "bearing" not in ds.coords or ds.sizes.get("time", 0) < 2:
        return out
    if {"orbit_x", "orbit_y"} <= set(ds.data_vars):
        out["orbit.png"] = orbit_figure(ds)
    if {"axial_force", "radial_force"} <= set(ds.data_vars):
        out["forces.png"] = forces_figure(ds)
    return out


def _status_alerts(summary, status) -> list[str]:
    """What makes this run's numbers not the whole story: incomplete file, failed solver."""
    if status is not None and not status["complete"]:
        return [
            f"INCOMPLETE RUN: {status['solver_message']}. Every number below covers only "
            "what was written before it stopped."
        ]
    if not isinstance(summary, dict):
        return []
    if "ok" not in summary:
        return [
            "summary.json carries no solver status (written by an older rotordrop): "
            "check the solver attributes below before trusting the numbers."
        ]
    if summary["ok"]:
        return []
    return [
        f"{stopped_label(summary)}: {summary.get('solver_message')} (solver status "
        f"{summary.get('solver_status')}). The metrics cover only its valid part, t ≤ "
        f"{format_quantity(summary.get('metrics_valid_until_s'), 's')}; metrics over the run's "
        "end are omitted."
    ]


def _number_alerts(summary) -> list[str]:
    """The summary's flags on its numbers, as the CLI prints them (display.number_warnings)."""
    if not isinstance(summary, dict):
        return []
    return [f"WARNING: {line}" for line in number_warnings(summary)]


def _verdict(assessment) -> dict | None:
    """The assessment block of summary.json (docs/assessment.md) as the verdict box shows it."""
    if not isinstance(assessment, dict):
        return None
    checks = [c for c in assessment.get("checks") or [] if isinstance(c, dict)]
    governing = assessment.get("governing") or (checks[0] if checks else None)
    passed = bool(assessment.get("passed", all(c.get("passed") for c in checks)))
    return {
        "passed": passed,
        "line": verdict_line(assessment),
        "notes": [str(n) for n in assessment.get("notes") or []],
        "checks": [_check_row(c, c == governing) for c in checks],
    }


def _check_row(check: dict, governing: bool) -> dict:
    unit = str(check.get("unit") or "")
    value, limit = check.get("value"), check.get("limit")
    scale = max(
        (abs(v) for v in (value, limit) if isinstance(v, (int, float)) and math.isfinite(v)),
        default=0.0,
    )
    shown, factor, offset = display_unit(unit, scale)  # value and limit in one unit

    def text(v):
        number = format_number(v, unit, factor, offset)
        return f"{number} {shown}".strip()

    margin = check.get("margin")
    flag = is_flag(check)  # yes / no against "= no", not "1 ≤ 0"
    return {
        "criterion": str(check.get("criterion", "")).replace("_", " "),
        "bearing": check.get("bearing") or "—",
        "value": flag_text(value) if flag and value is not None else text(value),
        "limit": "no" if flag else text(limit),
        "sense": "=" if flag else "≥" if check.get("sense") == "min" else "≤",
        "margin": _margin_text(margin),
        "passed": bool(check.get("passed")),
        "governing": governing,
    }


def _margin_text(margin) -> str:
    """'+18.7 %', '-26.2 %'; a wide margin with an exponent ('+2.6e10 %' for 2.6e9 drops
    against a limit of 10, not '+25615759393.1 %')."""
    if not isinstance(margin, (int, float)) or not math.isfinite(margin):
        return "n/a"
    return ("+" if margin >= 0 else "") + format_number(100 * margin, "") + " %"


def _metric_rows(summary) -> list[dict]:
    """Every metric of the summary (registry order, then any other key) in engineering units."""
    from rotordrop.analysis.metrics import METRICS

    if not isinstance(summary, dict):
        return [
            {
                "key": "summary",
                "label": "summary.json",
                "value": json.dumps(summary),
                "unit": "",
                "definition": "",
            }
        ]
    definitions = {m.key: m.definition for m in METRICS}
    skip = set(_SOLVER_KEYS) | set(_STATUS_KEYS)
    keys = [m.key for m in METRICS if m.key in summary and m.key not in skip]
    keys += [k for k in summary if k not in definitions and k not in skip]
    rows = []
    for key in keys:
        value = summary[key]
        if isinstance(value, (dict, list)):
            number, unit = json.dumps(value, default=str), ""
        else:
            number, unit = split_quantity(value, metric_unit(key))
        rows.append(
            {
                "key": key,
                "label": metric_label(key),
                "value": number,
                "unit": unit,
                "definition": definitions.get(key, ""),
            }
        )
    return rows


def _solver_rows(attrs: dict, summary) -> list[tuple[str, str]]:
    summary = summary if isinstance(summary, dict) else {}

    def get(key):
        return attrs.get(key, summary.get(key))

    status = get("solver_status")
    message = get("solver_message")
    rows = [
        ("method", get("solver_method")),
        ("status", None if status is None else f"{status} ({message})" if message else str(status)),
        ("accepted steps", _count(get("solver_steps"))),
        ("rejected steps", _count(get("solver_rejected"))),
        ("right-hand-side evaluations", _count(get("solver_nfev"))),
        (
            "wall time",
            format_quantity(_float(get("wall_time_s")), "s")
            if get("wall_time_s") is not None
            else None,
        ),
        ("metrics cover", summary.get("metrics_scope")),
        ("written by rotordrop", get("rotordrop_version")),
    ]
    return [(label, str(value)) for label, value in rows if value is not None]


def _count(value):
    return None if value is None else format_number(int(value), "")


def _float(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def _flatten(data: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in data.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, path + "."))
        else:
            out[path] = value
    return out


def _reference(name: str | None) -> tuple[str, dict]:
    """What the scenario is compared with: its preset (by name), else the schema's defaults."""
    from rotordrop.scenario import Scenario, list_presets, load_scenario

    try:
        if name and name in list_presets():
            return f"preset {name}", _flatten(tomllib.loads(load_scenario(name).to_toml()))
        return "the schema defaults", _flatten(tomllib.loads(Scenario().to_toml()))
    except Exception:  # noqa: BLE001 - a reference that cannot be built just goes unshown
        return "no reference", {}


def _scenario(toml_text, name) -> dict | None:
    """The resolved scenario as rows (section, path, value, unit), changed fields marked."""
    from rotordrop.scenario.fields import field_spec

    if not toml_text:
        return None
    try:
        values = _flatten(tomllib.loads(str(toml_text)))
    except tomllib.TOMLDecodeError:
        return {"reference": "no reference", "changed": [], "sections": [], "toml": str(toml_text)}
    reference_name, reference = _reference(name)
    sections: dict[str, list] = {}
    changed = []
    for path, value in values.items():
        spec = field_spec(path)
        unit = (spec.unit or "") if spec is not None else ""
        number, shown = _field_text(value, unit)
        label = path in ("name", "description")  # what the scenario is called, not an input
        differs = bool(reference) and not label and not _same(value, reference.get(path))
        if differs:
            changed.append(path)
        section = path.split(".")[0] if "." in path else "scenario"
        was = (
            " ".join(_field_text(reference[path], unit)).strip()
            if path in reference
            else "(not set)"
        )
        sections.setdefault(section, []).append(
            {
                "path": path,
                "value": number,
                "unit": shown,
                "changed": differs,
                "reference": was if differs else "",
                "cls": "num"
                if isinstance(value, (int, float)) and not isinstance(value, bool)
                else "text",
            }
        )
    return {
        "reference": reference_name,
        "changed": changed,
        "sections": list(sections.items()),
        "toml": str(toml_text),
    }


def _field_text(value, unit: str) -> tuple[str, str]:
    if isinstance(value, (list, tuple)):
        return ", ".join(format_number(v, unit) for v in value), unit
    return split_quantity(value, unit)


def _same(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=0.0)
    return a == b


# --- study ------------------------------------------------------------------------------------


def study_context(directory: Path) -> dict:
    comparison = directory / "comparison.md"
    studies = []
    if (directory / "study.nc").is_file():
        studies.append(_study(directory / "study.nc", "Study results", "main"))
    for sub in sorted(directory.glob("*/study.nc")):  # the paper study: one study per table
        studies.append(_study(sub, f"Study {sub.parent.name}", sub.parent.name))
    name = next((s["name"] for s in studies if s.get("name")), None) if len(studies) == 1 else None
    paper = comparison.is_file() and len(studies) > 1
    ensemble = _ensemble(directory)
    kind = "paper study" if paper else "ensemble" if ensemble else "study"
    return {
        "title": f"rotordrop {kind}: {name or directory.resolve().name}",
        "kind": kind,
        "ensemble": ensemble,
        "comparison": render_markdown(comparison.read_text(encoding="utf-8"))
        if comparison.is_file()
        else None,
        "studies": studies,
        "figure_items": figure_items(directory),
        "interactive": any(s.get("plots") for s in studies),
    }


def _ensemble(directory: Path) -> dict | None:
    """An `assess` directory's verdict and spread table (ensemble.json), as `assess` prints
    them; None where there is none."""
    from rotordrop.assess.ensemble import ENSEMBLE_FILE, spread_rows, spread_title, verdict_text

    path = directory / ENSEMBLE_FILE
    if not path.is_file():
        return None
    report, why = _read_object(path)
    if report is None:
        return {"error": why}
    try:
        head, rows = spread_rows(report)
        judged = report["governing"] is not None
        return {
            "error": None,
            "title": spread_title(report),
            "line": verdict_text(report),
            "head": head,
            "rows": rows,
            "state": ("pass" if report["passed"] else "fail") if judged else "none",
        }
    except KeyError as exc:  # a damaged file should not stop the report
        return {
            "error": f"{ENSEMBLE_FILE} has no {exc.args[0]!r}: not an ensemble this rotordrop reads"
        }
    except (TypeError, ValueError) as exc:
        return {"error": f"{ENSEMBLE_FILE} could not be read: {exc}"}


def _study(path: Path, heading: str, anchor: str) -> dict:
    base = {"heading": heading, "anchor": anchor, "name": None}
    try:
        ds = open_dataset(path)
    except (OSError, ValueError) as exc:
        return {**base, "error": f"{path.name} could not be read: {exc}"}
    axes = _axes(ds)
    plots, note = _metric_plots(ds, axes, anchor)
    failed = int(ds.attrs.get("cases_failed", 0) or 0)
    table = _study_table(ds, axes)
    return {
        **base,
        "name": ds.attrs.get("study_name"),
        "error": None,
        "cases": table["total"],
        "failed": failed,
        "axes": [
            {
                "name": axis_title(ds, a),
                "ticks": ", ".join(tick(v) for v in np.unique(ds[a].values)),
            }
            for a in axes
        ],
        "plots": plots,
        "plot_note": note,
        "table": table,
        "attrs": [(str(k), str(v)) for k, v in ds.attrs.items()],
    }


def _axes(ds: xr.Dataset) -> list[str]:
    """The swept axes: the grid's dims, or the coordinates along `case` of a list study."""
    if "case" in ds.dims:
        return [str(c) for c in ds.coords if c != "case" and ds[c].dims == ("case",)]
    return [str(d) for d in ds.dims]


def _case_dims(ds) -> list[str]:
    return ["case"] if "case" in ds.dims else [str(d) for d in ds.dims]


def _numeric(da) -> bool:
    return np.issubdtype(da.dtype, np.number) and not np.issubdtype(da.dtype, np.bool_)


def _metric_plots(ds: xr.Dataset, axes: list[str], anchor: str) -> tuple[list[dict], str | None]:
    """Line (one axis) or heat map (two axes) of each key metric the study has."""
    from .interactive import metric_figure

    dims = _case_dims(ds)
    if not axes:
        return [], None
    names = [
        str(v)
        for v in ds.data_vars
        if _numeric(ds[v]) and set(ds[v].dims) <= set(dims) and np.isfinite(ds[v].values).any()
    ]
    key = [n for n in names if canonical_key(n).removeprefix("paper.") in KEY_METRICS]
    chosen = (key or [n for n in names if n not in ("case_index", "wall_time_s")])[
        :MAX_METRIC_PLOTS
    ]
    note = None
    if "case" in ds.dims:
        plot_axes = [axes[0]]
        view = lambda v: ds[v].assign_coords({axes[0]: ds[axes[0]]}).swap_dims(case=axes[0])  # noqa: E731
        if len(axes) > 1:
            note = f"a list study: drawn over {axes[0]} in case order"
    else:
        plot_axes = axes[:2]
        held = {a: 0 for a in axes[2:]}
        view = lambda v: ds[v].isel(held).transpose(*plot_axes)  # noqa: E731
        if held:
            note = "other axes held at their first value: " + ", ".join(
                f"{a} = {tick(ds[a].values[0])}" for a in held
            )
    plots = []
    for i, name in enumerate(chosen):
        unit = ds[name].attrs.get("units") or metric_unit(name)
        label = metric_label(name)
        html = metric_figure(view(name), plot_axes, label, unit, f"plotly-{anchor}-{i}")
        plots.append(
            {
                "name": name,
                "html": html,
                "caption": f"{label} ({name}) over {' × '.join(plot_axes)}",
            }
        )
    return plots, note


def _study_table(ds: xr.Dataset, axes: list[str]) -> dict:
    """One row per case: the axes, then every per-case variable, each column in one unit."""
    dims = _case_dims(ds)
    names = axes + [str(v) for v in ds.data_vars if set(ds[v].dims) <= set(dims)]
    columns, cells = [], []
    for name in names:
        var = ds[name]
        missing = {d: ds.sizes[d] for d in dims if d not in var.dims}
        values = np.asarray(var.expand_dims(missing).transpose(*dims).values).ravel()
        if name in axes:
            unit = pretty_unit(ds[name].attrs["units"]) if "units" in ds[name].attrs else ""
            columns.append({"key": name, "label": name, "unit": unit})
            cells.append([{"text": tick(v), "cls": "num"} for v in values])
            continue
        numeric = _numeric(var)
        if numeric and "flag_meanings" in var.attrs:  # a yes/no metric stored as 0/1
            values = [None if np.isnan(v) else bool(v) for v in values]
            numeric = False
        if var.attrs.get("comment") == JSON_LIST:  # its items, or — for none
            values = [
                ", ".join(map(str, json.loads(v))) or "—" if v else "" for v in map(str, values)
            ]
        unit = (var.attrs.get("units") or metric_unit(name)) if numeric else ""
        finite = [abs(float(v)) for v in values if numeric and np.isfinite(v)]
        shown, factor, offset = display_unit(unit, max(finite, default=0.0))
        columns.append({"key": name, "label": metric_label(name), "unit": shown})
        cells.append([_cell(v, unit, factor, offset) for v in values])
    n = len(cells[0]) if cells else 0
    error = names.index("error") if "error" in names else None
    rows = [
        {
            "cells": [col[i] for col in cells],
            "failed": error is not None and bool(cells[error][i]["text"]),
        }
        for i in range(min(n, MAX_STUDY_ROWS))
    ]
    return {"columns": columns, "rows": rows, "total": n, "truncated": n > MAX_STUDY_ROWS}


def _cell(value, unit: str, factor: float, offset: float) -> dict:
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    if isinstance(value, str):
        return {"text": value, "cls": ""}
    return {"text": format_number(value, unit, factor, offset), "cls": "num"}
