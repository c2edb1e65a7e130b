"""The fast tier's validation set: the presets and scenarios off them, the fast tier against a
tight reference, and which metrics are chaotic (docs/solver.md §5).

A metric is *chaotic* on a scenario when the tight references — `REFERENCE`, a tenfold tighter
and a tenfold looser one and one with capped steps (`CHECKS`, all far tighter than the fast
tier) — disagree on it by
more than the accuracy target: then it moves with errors far below what any practical
setting makes, no fast setting can be held to it, and it is kept out of the accuracy claim.

    from rotordrop.validation import SCENARIOS, compare, verify
    rows = compare("tilted, static start")   # one dict per metric
    result = verify("my_machine.toml")        # any scenario against the same references
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import time

from .analysis.metrics import ENERGY_TARGET
from .errors import SolverError
from .scenario import load_scenario
from .simulate import simulate
from .solve.model import build_model

TARGET = 0.02  # relative, every non-chaotic metric
#: the tight reference; its steps are capped at 100 µs whatever the scenario's `solver.max_step`
#: (the shipped tier's 20 µs), so that the references do not move with the shipped settings
REFERENCE = {
    "solver.method": "dopri5",
    "solver.rtol": 1e-8,
    "solver.atol": 1e-11,
    "solver.slip_atol": 3e-8,
    "solver.max_step": 1e-4,
}
#: the other references: the spread of a metric over all of them marks it chaotic. Two differ
#: in their tolerances, one in its step sequence only (the reference's tolerances, steps of at
#: most 5 µs): tightening alone can leave a late burst that tops the first impact below it in
#: all three by chance (docs/solver.md §5)
CHECKS = (
    {
        "solver.method": "dopri5",
        "solver.rtol": 1e-9,
        "solver.atol": 1e-12,
        "solver.slip_atol": 3e-9,
        "solver.max_step": 1e-4,
    },
    {
        "solver.method": "dopri5",
        "solver.rtol": 1e-7,
        "solver.atol": 1e-10,
        "solver.slip_atol": 3e-7,
        "solver.max_step": 1e-4,
    },
    {**REFERENCE, "solver.max_step": 5e-6},
)
CHECK_LABELS = ("check, tenfold tighter", "check, tenfold looser", "check, steps <= 5 us")

#: name → (preset, overrides): the two drop presets, then nine scenarios that each differ from
#: them in one thing that matters
SCENARIOS: dict[str, tuple[str, dict]] = {
    "Pang2023 (preset)": ("Pang2023", {}),
    "Pang2023-centric (preset)": ("Pang2023-centric", {}),
    "tilted, synchronous start": (
        "Pang2023",
        {"eccentric.angle": "0.09 deg", "drop.duration": 0.3},
    ),
    "tilted, static start": (
        "Pang2023",
        {
            "eccentric.angle": 0.0,
            "drop.initial_state": "prescribed",
            "prescribed.theta_x": 5e-4,
            "prescribed.theta_y": -2e-4,
            "drop.duration": 0.3,
        },
    ),
    "65 kg at 25 000 r/min": (
        "Pang2023",
        {"rotor.mass": "65 kg", "drop.speed": "25000 rpm", "drop.duration": 0.3},
    ),
    "30 kg at 12 000 r/min, centric": (
        "Pang2023-centric",
        {"rotor.mass": "30 kg", "drop.speed": "12000 rpm"},
    ),
    "lumped supports": (
        "Pang2023",
        {"upper.support": "lumped", "lower.support": "lumped", "drop.duration": 0.3},
    ),
    "rigid supports": (
        "Pang2023",
        {"upper.support": "rigid", "lower.support": "rigid", "drop.duration": 0.3},
    ),
    "housing on springs": (
        "Pang2023",
        {
            "upper.housing.fixed": False,
            "lower.housing.fixed": False,
            "upper.housing.radial_damping": "2e4 N*s/m",
            "lower.housing.radial_damping": "2e4 N*s/m",
            "drop.duration": 0.3,
        },
    ),
    "horizontal rotor": (
        "Pang2023-centric",
        {"environment.gravity_direction": [0.0, -1.0, 0.0], "drop.duration": 0.3},
    ),
    # the coast-down's own tier (atol 1e-8) with the default energy audit, which the coast-down
    # preset turns off for its 60 s
    "coast-down, first 2 s": (
        "Pang2023-coastdown",
        {"drop.duration": 2.0, "solver.stream": False, "solver.energy_rtol": 2e-3},
    ),
}

#: the compared metrics (summary keys)
METRICS = (
    "peak_axial_force_N",
    "peak_radial_force_upper_N",
    "peak_radial_force_lower_N",
    "orbit_max_radius_upper_m",
    "orbit_max_radius_lower_m",
    "ring_spinup_time_upper_s",
    "ring_spinup_time_lower_s",
    "ring_speed_end_upper_rad_s",
    "ring_speed_end_lower_rad_s",
)


def _relative(a, b):
    if a is None or b is None:
        return math.nan
    if a == b:
        return 0.0
    scale = max(abs(a), abs(b))
    return (a - b) / scale if scale > 0 else 0.0


def _magnitude(x):
    return math.inf if math.isnan(x) else abs(x)


def _run(preset: str, overrides: dict, tier: dict) -> tuple[dict, float]:
    return _run_cached(preset, json.dumps({**overrides, **tier}, sort_keys=True))


@functools.cache
def _run_cached(preset: str, overrides_json: str) -> tuple[dict, float]:
    """One run per distinct scenario in a process: the references are shared between the
    fast settings compared against them."""
    t0 = time.perf_counter()
    s = simulate(load_scenario(preset, json.loads(overrides_json))).summary
    return s, time.perf_counter() - t0


def compare(name: str, fast: dict | None = None) -> dict:
    """The fast tier (the shipped settings, changed by `fast`) against the reference on scenario
    `name`: per metric the values, the fast tier's error, the spread of the CHECKS around the
    reference and whether the metric is chaotic; plus energy residuals and wall times."""
    preset, overrides = SCENARIOS[name]
    f, wall_f = _run(preset, overrides, fast or {})
    r1, wall_1 = _run(preset, overrides, REFERENCE)
    checks = [_run(preset, overrides, c)[0] for c in CHECKS]
    return _compared(name, (f, wall_f), (r1, wall_1), checks)


def _compared(
    name: str, fast: tuple[dict, float], reference: tuple[dict, float], checks: list[dict]
) -> dict:
    """The comparison of `compare` and `verify` from the runs' (summary, wall time) pairs."""
    (f, wall_f), (r1, wall_1) = fast, reference
    rows = []
    for key in METRICS:
        if r1.get(key) is None:
            continue  # e.g. no axial contact, or a ring that never spins up
        spread = max((_relative(c.get(key), r1[key]) for c in checks), key=_magnitude)
        rows.append(
            {
                "metric": key,
                "fast": f.get(key),
                "reference": r1[key],
                "checks": [c.get(key) for c in checks],
                "error": _relative(f.get(key), r1[key]),
                "spread": spread,
                "chaotic": not abs(spread) <= TARGET,
            }
        )
    return {
        "scenario": name,
        "rows": rows,
        "energy_residual_fast": f["energy_residual_relative"],
        "energy_residual_reference": r1["energy_residual_relative"],
        "wall_fast_s": wall_f,
        "wall_reference_s": wall_1,
    }


#: the runs of `verify`, in order: the scenario as given, then the reference and the checks
VERIFY_RUNS = ("solver as given", "reference", *CHECK_LABELS)


def verify(
    source: str,
    overrides: dict | None = None,
    *,
    executor: str = "processes",
    workers: int | None = None,
    on_start=None,
    on_done=None,
) -> dict:
    """Any scenario (a preset name or a TOML file, with `overrides`) run with its own solver
    settings against the reference and the checks: `compare`'s result for it, the same
    accuracy claim (`failures`). Five drops, run by the studies' `executor` on `workers`
    processes; `on_start(scenario)` is called once the input is checked, `on_done(run, wall_s)`
    as each drop finishes (run: a VERIFY_RUNS label).

    Raises InputError for bad input before any drop runs, SolverError when a run fails (its
    message names which)."""
    from .studies.executors import Task, execute

    overrides = dict(overrides or {})
    scenario = load_scenario(source, overrides)  # bad input: before anything runs
    build_model(scenario)
    name = scenario.name
    tiers = ({}, REFERENCE, *CHECKS)
    tasks = [Task(i, source, {**overrides, **tier}, None) for i, tier in enumerate(tiers)]
    runs: list = [None] * len(tasks)
    outcomes = execute(tasks, _verify_case, executor, workers=workers)  # checks its arguments
    if on_start is not None:
        on_start(scenario)
    with contextlib.closing(outcomes):  # a failed run: the others are not waited for
        for out in outcomes:
            label = VERIFY_RUNS[out["index"]]
            if out["status"] != "ok":
                raise SolverError(f"{name}, {label}: {out['error']}")
            runs[out["index"]] = (out["metrics"], out["wall_time_s"])
            if on_done is not None:
                on_done(label, out["wall_time_s"])
    return _compared(name, runs[0], runs[1], [r[0] for r in runs[2:]])


def _verify_case(base: str, overrides: dict, case_dir) -> dict:
    """One run of `verify` (a studies runner): the compared summary values; nothing is kept."""
    s = simulate(load_scenario(base, overrides)).summary
    return {k: s.get(k) for k in (*METRICS, "energy_residual_relative")}


#: the columns of `table_rows`
TABLE_HEAD = ("scenario", "metric", "fast tier", "reference", "error", "ref. spread")


def table_rows(result: dict):
    """`compare`'s or `verify`'s result as rows of text under TABLE_HEAD: per metric, then the
    energy residual and the wall times; a chaotic metric's spread is marked with *."""
    for i, r in enumerate(result["rows"]):
        yield [
            result["scenario"] if i == 0 else "",
            r["metric"],
            f"{r['fast']:.6g}",
            f"{r['reference']:.6g}",
            f"{100 * r['error']:+.2f} %",
            f"{100 * r['spread']:+.2f} %" + (" *" if r["chaotic"] else ""),
        ]
    yield [
        "",
        "energy residual / dissipated",
        f"{result['energy_residual_fast']:.1e}",
        f"{result['energy_residual_reference']:.1e}",
        "",
        "",
    ]
    yield [
        "",
        "wall time (s)",
        f"{result['wall_fast_s']:.2f}",
        f"{result['wall_reference_s']:.1f}",
        "",
        "",
    ]


def claim_text(result: dict) -> str:
    """One line: whether the accuracy claim holds on the compared scenario, and what breaks it."""
    bad = failures(result)
    if not bad:
        return (
            f"met: every non-chaotic metric within {100 * TARGET:g} % of the reference, "
            f"energy residual <= {ENERGY_TARGET:g}"
        )
    return "MISSED " + "; ".join(f"{k} {v}" for k, v in bad.items())


def failures(result: dict) -> dict[str, str]:
    """What breaks the accuracy claim on one compared scenario, criterion → how much ("energy"
    for the energy residual, else the metric); empty: the claim holds."""
    bad = {
        r["metric"]: f"{100 * r['error']:+.2f} %"
        for r in result["rows"]
        if not r["chaotic"] and not abs(r["error"]) <= TARGET
    }
    if not abs(result["energy_residual_fast"]) <= ENERGY_TARGET:
        bad["energy"] = f"residual {result['energy_residual_fast']:.2e}"
    return bad
