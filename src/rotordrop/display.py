"""A run's summary as people read it: engineering units, both bearings side by side, and a
warning for every flag that says a number should not be trusted.

One source for the CLI's table (`rotordrop run`), `Result.__repr__` and `Result._repr_html_`.
The rows come from the metric registry (`analysis/metrics.py`, docs/metrics.md): a metric
whose key names a bearing (`..._upper_...`, `..._lower_...`) is a row of the bearing table with
one column per bearing, every other metric a row of the rotor table. SI values are shown in
kN, MPa, mm, r/min and °C (temperatures in K), times in s (the first contact in ms).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from html import escape

from .analysis.metrics import BEARINGS, ENERGY_TARGET, METRICS, PENETRATION_SUSPECT_FRACTION
from .errors import Interrupted
from .units_display import display_unit, format_number, format_quantity

__all__ = [
    "Row",
    "bearing_rows",
    "rotor_rows",
    "summary_html",
    "title",
    "number_warnings",
    "verdict_text",
    "warnings",
]

#: labels the key does not spell well
_LABELS = {
    "mean_axial_force_after_0p1s": "mean axial force after 0.1 s",
    "settled_axial_force": "settled axial force (last 10 %)",
    "axial_depth_amplitude_0p2_0p5s": "axial depth amplitude 0.2-0.5 s",
    "energy_residual_relative": "energy residual / dissipated",
    "max_hertz_pressure": "max Hertz pressure",
    "penetration_suspect": "penetration > 10 % of clearance",
}
#: rotor-table metrics left out (the run's status line says them)
_NOT_SHOWN = {"solver_nfev"}


@dataclass(frozen=True)
class Row:
    label: str
    values: tuple[str, ...]  # one per column: the value, or one per bearing
    unit: str


def _stem(key: str, unit: str) -> str:
    suffix = "_" + unit.replace("/", "_") if unit else ""
    return key[: -len(suffix)] if suffix and key.endswith(suffix) else key


def _bearing_of(key: str) -> str | None:
    return next((b for b in BEARINGS if f"_{b}_" in f"{key}_"), None)


def row(label: str, unit: str, values) -> Row:
    """A table row of SI `values` in `unit`, all in the one display unit their size calls for
    (units_display: kN, MPa, mm, r/min, °C, ms below 0.1 s)."""
    sizes = [
        abs(v)
        for v in values
        if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    ]
    shown, factor, offset = display_unit(unit, max(sizes, default=0.0))
    return Row(label, tuple(_cell(v, unit, factor, offset) for v in values), shown)


def _cell(value, unit: str, factor: float, offset: float) -> str:
    """One value as its row shows it; a name such as `forward_whirl_locked` with spaces, so that
    a narrow table can wrap it rather than cut it."""
    if isinstance(value, str):
        return value.replace("_", " ")
    return format_number(value, unit, factor, offset, digits=4)


def _label(key: str, unit: str) -> str:
    stem = _stem(key, unit)
    return _LABELS.get(stem, stem.replace("_", " "))


def rotor_rows(summary: dict) -> list[Row]:
    """The metrics of the whole rotor (one value each), in the registry's order."""
    rows = []
    for m in METRICS:
        if _bearing_of(m.key) is None and m.key in summary and m.key not in _NOT_SHOWN:
            rows.append(row(_label(m.key, m.unit), m.unit, (summary[m.key],)))
    return rows


def bearing_rows(summary: dict) -> list[Row]:
    """The per-bearing metrics, one value per bearing (BEARINGS order), in the registry's order."""
    rows, seen = [], set()
    for m in METRICS:
        b = _bearing_of(m.key)
        if b is None:
            continue
        template = m.key.replace(f"_{b}", "_{b}", 1)
        if template in seen:
            continue
        seen.add(template)
        keys = [template.format(b=other) for other in BEARINGS]
        if not any(k in summary for k in keys):
            continue
        label = _label(template.replace("_{b}", ""), m.unit)
        rows.append(row(label, m.unit, [summary.get(k) for k in keys]))
    return rows


def _mm(value) -> str:
    return format_quantity(value, "m")


def warnings(summary: dict) -> list[str]:
    """One line per flag that says the run or a number in it is not to be trusted."""
    out = []
    if not summary.get("complete", True):
        out.append("results.nc is incomplete: the run stopped before it closed the file")
    status = summary.get("solver_status")
    if status not in (0, None):
        omitted = len(summary.get("metrics_omitted") or [])
        out.append(
            f"solver status {status}: {summary.get('solver_message')}; the metrics cover "
            f"t <= {summary.get('metrics_valid_until_s')} s (end values at that time), {omitted} "
            "metrics over the run's end are omitted (metrics_omitted in summary.json)"
        )
    return out + number_warnings(summary)


def stopped_label(summary: dict) -> str:
    """How a run that is not ok ended, in capitals: RUN INTERRUPTED (Ctrl-C) or RUN FAILED."""
    return "RUN INTERRUPTED" if summary.get("solver_status") == Interrupted.STATUS else "RUN FAILED"


def number_warnings(summary: dict) -> list[str]:
    """The flags on the numbers themselves, whatever the run's status: a contact beyond its law's
    range, an energy residual beyond the solver's target (the HTML report shows these beside its
    own status lines)."""
    out = []
    for b in BEARINGS:
        if summary.get(f"penetration_suspect_{b}"):
            depths = (
                (kind, summary.get(f"max_penetration_{kind}_{b}_m")) for kind in ("axial", "radial")
            )
            # the contacts that touched (negative: the closest approach of one that never did)
            shown = ", ".join(f"{kind} {_mm(d)}" for kind, d in depths if d is not None and d > 0)
            out.append(
                f"{b} bearing: contact penetration ({shown}) beyond "
                f"{PENETRATION_SUSPECT_FRACTION * 100:g} % of its clearance: the contact law is outside "
                "the small-penetration range it is valid for (docs/metrics.md)"
            )
    residual = summary.get("energy_residual_relative")  # a number, or null: a run of one sample
    if isinstance(residual, (int, float)) and not abs(residual) <= ENERGY_TARGET:
        value = format_number(residual, "") if math.isfinite(residual) else "not finite"
        out.append(
            f"energy residual {value} of the dissipated energy, beyond the "
            f"{format_number(ENERGY_TARGET, '')} the solver's accuracy is validated to "
            "(docs/solver.md §5): check this scenario with `rotordrop verify` (a long run "
            "with a shorter drop.duration) or tighter solver tolerances"
        )
    return out


def overrides_text(overrides: dict | str | None) -> str:
    """`path=value, ...` of a run's overrides ("" without; a text is already that)."""
    if isinstance(overrides, str):
        return overrides
    return ", ".join(f"{k}={v}" for k, v in (overrides or {}).items())


def title(name: str, overrides: dict | str | None = None) -> str:
    """A run's name with its overrides: `Pang2023 (rotor.mass=65 kg)`."""
    text = overrides_text(overrides)
    return f"{name} ({text})" if text else name


def verdict_text(summary: dict) -> str | None:
    """The verdict line of the summary's assessment (docs/assessment.md), None without one."""
    if "assessment" not in summary:
        return None
    from .assess.verdict import verdict_line

    return verdict_line(summary["assessment"])


def _html_table(header: tuple[str, ...], rows: list[Row]) -> str:
    cells = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join(
        "<tr><td>"
        + escape(r.label)
        + "</td>"
        + "".join(f'<td style="text-align:right">{escape(v)}</td>' for v in r.values)
        + f"<td>{escape(r.unit)}</td></tr>"
        for r in rows
    )
    return f"<table><thead><tr>{cells}</tr></thead><tbody>{body}</tbody></table>"


def summary_html(summary: dict, heading: str) -> str:
    """The summary as HTML (Jupyter): heading, verdict, warnings, both tables side by side."""
    state = "ok" if summary.get("ok") else "RUN FAILED: metrics of its valid part only"
    parts = [f"<h4>{escape(heading)} — {escape(state)}</h4>"]
    verdict = verdict_text(summary)
    if verdict:
        parts.append(f"<p><b>{escape(verdict)}</b></p>")
    parts += [f'<p style="color:#b00">warning: {escape(w)}</p>' for w in warnings(summary)]
    rotor = _html_table(("rotor", "value", "unit"), rotor_rows(summary))
    bearings = _html_table(("bearing", *BEARINGS, "unit"), bearing_rows(summary))
    parts.append(
        f'<div style="display:flex;gap:2em;align-items:flex-start">{rotor}{bearings}</div>'
    )
    return "\n".join(parts)
