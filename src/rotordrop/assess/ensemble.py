"""The spread of a verdict over what nobody controls at a drop (docs/assessment.md, "The spread:
ensembles").

A drop is chaotic: its peak forces move by tens of percent with the instant it happens, so one
run is one sample. An ensemble draws the scenario's `[uncertainty]` inputs (the unbalance,
couple and eccentric phases, the friction coefficients within a band) with a fixed seed, runs
the drops as a study on the study engine (`rotordrop.studies`: processes or dask, resumable),
and reports every check of the runs' `assessment` blocks as median, P95 with a distribution-free
confidence interval, worst, and the probability of exceeding its limit with a Clopper–Pearson
interval; the ensemble verdict follows `uncertainty.verdict`.
"""

from __future__ import annotations

import csv
import io
import json
import math
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy import stats

from ..analysis.metrics import KEY_METRICS
from ..errors import InputError
from ..studies.run import execute_study
from ..studies.runner import atomic_write_text, to_jsonable
from ..studies.spec import Axis, Case, RandomSpec, Study, _draw
from ..studies.storage import CASES_FILE, read_records
from .criteria import Check, flag_text, is_flag

__all__ = [
    "SPREAD_METRICS",
    "aggregate",
    "draw_inputs",
    "ensemble_case",
    "ensemble_study",
    "exceedance_interval",
    "quantile_interval",
    "run_ensemble",
    "spread_table",
    "verdict_text",
]

PHASE_PATHS = ("rotor.unbalance.phase", "rotor.unbalance.couple_phase", "eccentric.phase")
CONTACTS = tuple((b, c) for b in ("upper", "lower") for c in ("axial", "radial"))
MU_KEYS = ("mu_dynamic", "mu_static")
#: summary metrics reported with their spread beside the checks (no limit: median, P95, worst)
SPREAD_METRICS = KEY_METRICS
P95 = 0.95
ENSEMBLE_FILE = "ensemble.json"
TABLE_FILE = "ensemble_cases.csv"
FIGURE_FILE = "ensemble_margins.png"


# ----------------------------------------------------------------------------- the draws


def _uniform(name: str, low: float, high: float, n: int, seed: int) -> np.ndarray:
    """n draws of U[low, high) for the input `name`: its own stream, default_rng([seed,
    crc32(name)]), so an input's draws depend neither on the other inputs nor on n (the first
    n of 2n drops are the n drops)."""
    spec = RandomSpec(path=name, distribution="uniform", parameters={"low": low, "high": high})
    rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
    return np.asarray(_draw(spec, n, rng), dtype=float)


def draw_inputs(scenario, n: int) -> dict[str, np.ndarray]:
    """The drawn overrides: scenario path -> n values in SI, from `scenario.uncertainty`."""
    u = scenario.uncertainty
    out: dict[str, np.ndarray] = {}
    if u.phases == "independent":
        for path in PHASE_PATHS:
            out[path] = _uniform(f"phase:{path}", 0.0, 2 * math.pi, n, u.seed)
    elif u.phases == "common":
        shift = _uniform("phase:common", 0.0, 2 * math.pi, n, u.seed)
        for path in PHASE_PATHS:
            out[path] = _get(scenario, path) + shift
    if u.friction_band > 0:
        b = u.friction_band
        for bearing, contact in CONTACTS:
            name = (
                "friction:all"
                if u.friction_scaling == "common"
                else f"friction:{bearing}.{contact}"
            )
            factor = _uniform(name, 1.0 - b, 1.0 + b, n, u.seed)
            for key in MU_KEYS:
                path = f"{bearing}.friction.{contact}.{key}"
                out[path] = _get(scenario, path) * factor
    return out


def _get(scenario, path: str) -> float:
    node = scenario
    for key in path.split("."):
        node = getattr(node, key)
    return float(node)


def _base_source(source) -> str:
    """A scenario file as an absolute path (workers may run elsewhere), a preset as its name."""
    p = Path(str(source))
    return str(p.resolve()) if p.suffix == ".toml" and p.exists() else str(source)


def ensemble_study(source, overrides: dict | None = None, samples: int | None = None) -> Study:
    """The ensemble as a study: one case per drop, the fixed overrides plus that drop's draws."""
    import tomli_w

    from ..scenario import load_scenario

    fixed = dict(overrides or {})
    if samples is not None:
        fixed["uncertainty.samples"] = samples
    scenario = load_scenario(source, fixed)
    n = scenario.uncertainty.samples
    drawn = draw_inputs(scenario, n)
    axes = [
        Axis(
            path,
            path,
            tuple(float(x) for x in xs),
            tuple(float(x) for x in xs),
            "rad" if path in PHASE_PATHS else "",
        )
        for path, xs in drawn.items()
    ]
    cases = [
        Case(
            i,
            {**fixed, **{a.path: a.values[i] for a in axes}},
            (i,),
            {a.name: a.coords[i] for a in axes},
        )
        for i in range(n)
    ]
    text = tomli_w.dumps(
        {
            "ensemble": {
                "scenario": str(source),
                "set": to_jsonable(fixed),
                "uncertainty": scenario.uncertainty.model_dump(),
            }
        }
    )
    return Study(
        name=f"assess-{scenario.name}",
        base=_base_source(source),
        mode="random",
        axes=axes,
        fixed=fixed,
        cases=cases,
        description=f"ensemble of {n} drops",
        source_text=text,
        extra_attrs={"ensemble_samples": n},
    )


# ------------------------------------------------------------------------ the statistics


def quantile_interval(x, p: float, confidence: float) -> tuple[float, float]:
    """Distribution-free equal-tailed interval [x_(l), x_(u)] of the p-quantile from the order
    statistics of the sample x: K = #{x_i < ξ_p} ~ Bin(n, p), so P(x_(l) ≤ ξ_p ≤ x_(u)) =
    F(u − 1) − F(l − 1) ≥ confidence with l the largest rank with F(l − 1) ≤ α/2 and u the
    smallest with F(u − 1) ≥ 1 − α/2 (α = 1 − confidence). An end the sample cannot reach
    (l < 1, u > n) is unbounded: −inf / +inf."""
    xs = np.sort(np.asarray(x, dtype=float))
    n = xs.size
    alpha = 1.0 - confidence
    cdf = stats.binom.cdf(np.arange(n + 1), n, p)  # cdf[k] = F(k), k = 0..n
    lows = np.nonzero(cdf[:n] <= alpha / 2)[0]  # F(l − 1) for l = 1..n
    highs = np.nonzero(cdf >= 1.0 - alpha / 2)[0]
    lo = xs[lows[-1]] if lows.size else -math.inf  # rank l = index + 1 -> xs[l − 1]
    u = highs[0] + 1 if highs.size else n + 1
    hi = xs[u - 1] if u <= n else math.inf
    return float(lo), float(hi)


def exceedance_interval(k: int, n: int, confidence: float) -> tuple[float, float]:
    """Clopper–Pearson (exact binomial) two-sided interval of P(exceed) from k exceedances in n
    drops (scipy.stats.binomtest)."""
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="exact")
    return float(ci.low), float(ci.high)


def _empirical(xs: np.ndarray, p: float) -> float:
    """The empirical p-quantile x_(⌈n p⌉) (a sample value; no interpolation toward +inf)."""
    return float(np.quantile(xs, p, method="inverted_cdf"))


def _spread(worse: np.ndarray, sign: float, confidence: float) -> dict:
    """median, P95 [CI], worst of values given as `worse` = sign × value (larger is worse;
    a missing value is +inf, the worst)."""
    lo, hi = quantile_interval(worse, P95, confidence)
    ends = sorted((sign * lo, sign * hi))
    return {
        "median": sign * _empirical(worse, 0.5),
        "p95": sign * _empirical(worse, P95),
        "p95_ci": ends,
        "worst": sign * float(np.max(worse)),
    }


def _case_checks(records: dict, n: int) -> dict:
    """(criterion, bearing) -> {unit, sense, limit, values[n], passed[n]}; a drop that failed
    or lacks the check has NaN and counts as an exceedance."""
    table: dict = {}
    for i in range(n):
        r = records.get(i) or {}
        summary = r.get("metrics") if r.get("status") == "ok" else None
        for c in ((summary or {}).get("assessment") or {}).get("checks", []):
            key = (c["criterion"], c.get("bearing"))
            row = table.setdefault(
                key,
                {
                    "unit": c.get("unit", ""),
                    "sense": c.get("sense", "max"),
                    "limit": c["limit"],
                    "values": np.full(n, np.nan),
                    "passed": np.zeros(n, bool),
                },
            )
            row["passed"][i] = bool(c.get("passed"))
            row["values"][i] = _value(c, row["passed"][i])
    return table


def _value(check: dict, passed: bool) -> float:
    """A check's value; JSON's null is an infinite value (summary.json writes no inf): on the
    good side when the check passed (s0 of an unloaded bearing), else unknown (NaN)."""
    if check.get("value") is not None:
        return float(check["value"])
    if passed:
        return math.inf if check.get("sense") == "min" else -math.inf
    return math.nan


def _check_stats(key, row, n: int, u) -> dict:
    sign = -1.0 if row["sense"] == "min" else 1.0
    missing = np.isnan(row["values"])
    worse = np.where(missing, np.inf, sign * row["values"])
    out = {
        "criterion": key[0],
        "bearing": key[1],
        "unit": row["unit"],
        "sense": row["sense"],
        "limit": row["limit"],
        "n": n,
        "missing": int(np.sum(missing)),
    }
    out.update(_spread(worse, sign, u.confidence))
    k = int(n - np.sum(row["passed"]))
    low, high = exceedance_interval(k, n, u.confidence)
    margin = _margin(out["p95"], row["limit"], row["sense"], key)
    out.update(exceedances=k, p_exceed=k / n, p_exceed_ci=[low, high], p95_margin=margin)
    out["passed"] = high <= u.target if u.verdict == "exceedance" else margin >= 0
    return out


def _margin(value: float, limit: float, sense: str, key) -> float:
    """The Check's relative margin; an infinite value is ±inf (s0 of an unloaded bearing passes)."""
    if math.isinf(value):
        good = (value < 0) == (sense == "max")
        return math.inf if good else -math.inf
    return Check(key[0], key[1], value, limit, "", sense).margin


def _metric_stats(records: dict, n: int, confidence: float) -> list[dict]:
    out = []
    for name in SPREAD_METRICS:
        vals = np.full(n, np.nan)
        for i in range(n):
            r = records.get(i) or {}
            v = (r.get("metrics") or {}).get(name) if r.get("status") == "ok" else None
            vals[i] = np.nan if not isinstance(v, (int, float)) else float(v)
        if np.isfinite(vals).any():
            worse = np.where(np.isfinite(vals), vals, np.inf)
            out.append(
                {
                    "metric": name,
                    "n": n,
                    "missing": int(np.sum(~np.isfinite(vals))),
                    **_spread(worse, 1.0, confidence),
                }
            )
    return out


def aggregate(records: dict, n: int, uncertainty) -> dict:
    """The ensemble report of n drops' records (cases.jsonl): every check's spread and
    exceedance, the plain metrics' spread, the verdict (`uncertainty.verdict`)."""
    checks = [_check_stats(k, row, n, uncertainty) for k, row in _case_checks(records, n).items()]
    if uncertainty.verdict == "exceedance":
        checks.sort(key=lambda c: (c["passed"], -c["p_exceed_ci"][1], _nan_last(c["p95_margin"])))
    else:
        checks.sort(key=lambda c: (c["passed"], _nan_last(c["p95_margin"])))
    failed = sum(1 for i in range(n) if (records.get(i) or {}).get("status") != "ok")
    return {
        "samples": n,
        "cases_failed": failed,
        "rule": uncertainty.verdict,
        "target": uncertainty.target,
        "confidence": uncertainty.confidence,
        "quantile": P95,
        "passed": all(c["passed"] for c in checks) if checks else None,
        "governing": checks[0] if checks else None,
        "checks": checks,
        "metrics": _metric_stats(records, n, uncertainty.confidence),
    }


def _nan_last(x: float) -> float:
    return -math.inf if math.isnan(x) else x


# ------------------------------------------------------------------------------ running


def ensemble_case(base, overrides, case_dir=None) -> dict:
    """The ensemble's study runner: a drop's whole summary, its assessment block with every
    check's value and limit (a study's default runner may keep only the margins)."""
    from ..studies.runner import simulate_case, write_case_files

    result = simulate_case(base, overrides, case_dir)
    summary = dict(result.summary)
    if case_dir is not None:
        write_case_files(result, case_dir, summary)
    return summary


ensemble_case.uses_scenario = True  # the study engine loads the first drops' scenarios first


def run_ensemble(
    source,
    overrides: dict | None = None,
    out_dir=None,
    *,
    samples: int | None = None,
    executor: str = "processes",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    runner: Callable | None = None,
) -> tuple[Path, dict]:
    """Draw, run (resuming: the cases already in `out_dir` are reused) and aggregate; writes
    ensemble.json, ensemble_cases.csv and ensemble_margins.png beside the study's files.
    Returns (the directory, the report)."""
    from ..scenario import load_scenario

    if samples is not None and (
        isinstance(samples, bool) or not isinstance(samples, int) or samples < 1
    ):
        raise InputError("--samples", samples, "a whole number of drops >= 1, e.g. 64")
    study = ensemble_study(source, overrides, samples)
    out = execute_study(
        study,
        out_dir,
        executor=executor,
        scheduler=scheduler,
        resume=True,
        workers=workers,
        progress=progress,
        runner=runner or ensemble_case,
    )
    uncertainty = load_scenario(study.base, study.fixed).uncertainty
    records = read_records(out / CASES_FILE)
    report = {
        "scenario": str(source),
        "set": study.fixed,
        "directory": str(out),
        "uncertainty": uncertainty.model_dump(),
        "drawn": [a.path for a in study.axes],
        **aggregate(records, len(study.cases), uncertainty),
    }
    atomic_write_text(out / ENSEMBLE_FILE, json.dumps(to_jsonable(report), indent=1) + "\n")
    atomic_write_text(out / TABLE_FILE, _case_table(study, records))
    from .ensemble_figure import margins_figure

    margins_figure(records, report, out / FIGURE_FILE)
    return out, report


def _case_table(study: Study, records: dict) -> str:
    """One row per drop: its draws (SI), status, every check's value and the spread metrics."""
    keys = _case_checks(records, len(study.cases))
    head = [
        "case",
        "status",
        *(a.path for a in study.axes),
        *(f"{c}.{b}" if b else c for c, b in keys),
        *SPREAD_METRICS,
    ]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(head)
    for c in study.cases:
        r = records.get(c.index) or {}
        m = r.get("metrics") or {}
        w.writerow(
            [
                c.index,
                r.get("status", "pending"),
                *(c.coords[a.name] for a in study.axes),
                *(_cell(row["values"][c.index]) for row in keys.values()),
                *(_cell(m.get(k)) for k in SPREAD_METRICS),
            ]
        )
    return buf.getvalue()


def _cell(v) -> str:
    return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.6g}"


# ----------------------------------------------------------------------------- printing


def _row_format(unit: str, values) -> tuple:
    """A formatter of SI values in one engineering unit for a whole row (the CLI's units,
    rotordrop.units_display; temperatures in °C, pressures in MPa), and that unit's name."""
    from ..units_display import display_unit, format_number

    finite = [abs(v) for v in values if v is not None and math.isfinite(v)]
    name, factor, offset = display_unit(unit, max(finite, default=0.0))
    return (lambda x: format_number(x, unit, factor, offset, digits=4)), name


def spread_rows(report: dict) -> tuple[list[str], list[list[str]]]:
    """The spread table as text, its header and one row per check then per metric: criterion,
    bearing, median, P95 [CI], worst, limit, unit, P(exceed) [CI] (`assess` and the report)."""
    conf = f"{report['confidence']:.0%}"
    head = [
        "criterion",
        "bearing",
        "median",
        f"P95 [{conf} CI]",
        "worst",
        "limit",
        "unit",
        f"P(exceed) [{conf} CI]",
    ]
    rows = []
    for c in report["checks"]:
        plo, phi = c["p_exceed_ci"]
        rows.append(
            [
                c["criterion"],
                c["bearing"] or "—",
                *_spread_cells(c, c["unit"], with_limit=True),
                f"{c['p_exceed']:.3f} [{plo:.3f}, {phi:.3f}]",
            ]
        )
    for m in report["metrics"]:
        rows.append([*_metric_words(m["metric"]), *_spread_cells(m, _metric_unit(m["metric"])), ""])
    return head, rows


def spread_title(report: dict) -> str:
    return (
        f"{report['scenario']}: {report['samples']} drops ({report['cases_failed']} failed; "
        f"intervals {report['confidence']:.0%})"
    )


def spread_table(report: dict):
    """`spread_rows` as a rich Table."""
    from rich.table import Table

    head, rows = spread_rows(report)
    table = Table(title=spread_title(report))
    for col in head:
        table.add_column(
            col, justify="left" if col in ("criterion", "bearing", "unit") else "right"
        )
    for row in rows:
        table.add_row(*row)
    return table


def _metric_words(key: str) -> tuple[str, str]:
    """(the metric in words, its bearing or ''): 'peak_radial_force_upper_N' -> ('peak radial
    force', 'upper'), as `run`'s summary names it."""
    from ..units_display import metric_label

    label = metric_label(key)
    words, _, bearing = label.rpartition(", ")
    return (words, bearing) if bearing in ("upper", "lower") else (label, "")


def _spread_cells(row: dict, unit: str, with_limit: bool = False) -> list[str]:
    """Median, P95 [CI], worst, limit and unit cells of one row, in one engineering unit. An
    unbounded end of the interval, null in ensemble.json, reads −∞ / ∞ as it does in memory."""
    lo, hi = row["p95_ci"]
    lo, hi = -math.inf if lo is None else lo, math.inf if hi is None else hi
    limit = row["limit"] if with_limit else None
    flag = with_limit and is_flag(row)  # yes / no against "= no", as the run's verdict box
    show, name = (
        (flag_text, "")
        if flag
        else _row_format(unit, [row["median"], row["p95"], lo, hi, row["worst"], limit])
    )
    return [
        show(row["median"]),
        f"{show(row['p95'])} [{show(lo)}, {show(hi)}]",
        show(row["worst"]),
        ("= no" if flag else show(limit)) if with_limit else "",
        name,
    ]


def _metric_unit(name: str) -> str:
    from ..analysis.metrics import metric

    m = metric(name)
    return m.unit if m is not None else ""


def verdict_text(report: dict) -> str:
    """One line: ENSEMBLE PASS / FAIL, the rule and the governing check."""
    g = report["governing"]
    n = report["samples"]
    drops = f"{n} drop" if n == 1 else f"{n} drops"
    if g is None:
        carry = "carries" if n == 1 else "carry"
        return (
            f"ENSEMBLE: NO VERDICT — the {drops} {carry} no assessment checks (nothing was judged)"
        )
    where = f"{g['criterion']}" + (f" ({g['bearing']})" if g["bearing"] else "")
    lo, hi = g["p_exceed_ci"]
    show, name = _row_format(g["unit"], [g["p95"], g["limit"]])
    unit = f" {name}".rstrip()
    tail = (
        f"governing {where}: P(exceed) {g['p_exceed']:.3f} [{lo:.3f}, {hi:.3f}] at "
        f"{report['confidence']:.0%}, target ≤ {report['target']:g}; "
        f"P95 {show(g['p95'])}{unit}, limit {show(g['limit'])}{unit}"
    )
    word = "PASS" if report["passed"] else "FAIL"
    return f"ENSEMBLE {word} ({report['rule']} rule, {drops}) — {tail}"
