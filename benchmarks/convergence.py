"""Discretisation convergence of the contact model (docs/model.md §5.5).

    python benchmarks/convergence.py                 # ~6 min on 2 cores, one process
    python benchmarks/convergence.py --late          # + the tilted drop's whole 0.5 s (~4.5 min more)
    python benchmarks/convergence.py --late --markdown conv.md --json conv.json --cache .conv-cache
    python benchmarks/convergence.py --quick         # the default level and its doublings only

Peak forces, ring spin-up, orbit size and whirl onset against the pad's azimuthal segments
(`segments`) and radial rings (`rings`), the bore's axial slices (`slices`, both bearings
together), and the placement of the pad segments (`segment_phase` 0 vs 0.5: shifted by half a
segment), for the tilted drop (`Pang2023`, eccentric 0.05°: the pad lands on its edge, 0.35 s)
and the centric drop (`Pang2023-centric`, 0.5 s). One factor is varied at a time around the
default (DEFAULT: 36 segments, 1 ring, 4 slices, phase 0).

Every case runs with the reference integrator (dopri5, rtol 1e-8, atol 1e-10 m, steps of up to
100 µs) on a 100 kHz
output grid (the peaks are read from the output samples; 20 kHz would put a 0.1 % sampling
error on the sharpest radial peak). The default and the finest level (FINEST: 72/2/8) are rerun
at rtol 1e-9, rtol 1e-10, atol 1e-11 and atol 1e-12: the largest change there is the metric's
solver scatter. Where it reaches CHAOS (0.5 %, a quarter of the 2 % tolerance) the metric is
chaotic: its discretisation changes cannot be told from the scatter, and it is reported apart.

Metrics and their windows (all from the result dataset):

- first impacts: the peak axial force and each bearing's peak radial force and largest orbit
  radius (hypot(orbit_x, orbit_y), relative to the housing) over the 50 ms after that contact
  first closes (axial: the pad; radial: that bearing's bore);
- late: the same peaks and orbit radius after that window, to the end of the run;
- `ring_spinup_time_{b}_s` as `Result.summary` defines it (docs/metrics.md §2);
- first bore contact: the first time the orbit reaches the clearance at that bearing (first
  sample with `contact_radial`, interpolated on the penetration);
- whirl onset: the first time from which the bore contact of that bearing stays closed at every
  output sample for at least 10 ms (3.3 revolutions at 20 000 r/min): the start of the
  continuous rub;
- the whirl type of `Result.summary` (values table only).

Printed per scenario: the values (metric × discretisation level) and the changes in %: against
the next finer (doubled) level, (fine − coarse)/|fine|, and against the half-segment shift,
(shifted − unshifted)/|unshifted|, beside the solver scatter and a verdict at the default.
`--late` adds the solver scatter of the tilted drop's late peaks over the presets' whole 0.5 s.
`--cache DIR` keeps each case's result (the variables the metrics read, ~8 MB a case) so that a
rerun only recomputes the tables.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from _common import fmt_table  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

REFERENCE = {
    "solver.method": "dopri5",
    "solver.rtol": 1e-8,
    "solver.atol": 1e-10,
    "solver.max_step": 1e-4,  # not the presets' 20 µs: the study does not move with the shipped tier
    "solver.output_rate": 100_000,
}
SOLVER_CHECKS = (
    ("rtol 1e-9", {"solver.rtol": 1e-9}),
    ("rtol 1e-10", {"solver.rtol": 1e-10}),
    ("atol 1e-11", {"solver.atol": 1e-11}),
    ("atol 1e-12", {"solver.atol": 1e-12}),
)
FINEST = dict(segments=72, rings=2, slices=8, phase=0.0)  # the solver checks run here too
CHAOS = 0.5  # %: solver scatter from which a metric counts as chaotic (a quarter of the tolerance)
TOLERANCE = 2.0  # %: a doubling that changes a converged metric by less than this is enough
FIRST_WINDOW = 0.05  # s after a contact first closes: the first-impact window
WHIRL_HOLD = 0.01  # s of uninterrupted bore contact that marks the whirl onset

SCENARIOS = {
    "tilted": dict(
        preset="Pang2023",
        duration=0.35,
        title="Pang2023 (tilted: eccentric 0.05°, inclined axis), 0.35 s",
    ),
    "centric": dict(preset="Pang2023-centric", duration=0.5, title="Pang2023-centric, 0.5 s"),
}
DEFAULT = dict(
    segments=36, rings=1, slices=4, phase=0.0
)  # the shipped default (docs/model.md §5.5)

# the discretisation levels: (family, value) -> changes to DEFAULT
SEGMENTS = (12, 24, 36, 48, 72)
RINGS = (1, 2, 4)
SLICES = (1, 2, 3, 4, 6, 8)
QUICK_SEGMENTS, QUICK_RINGS, QUICK_SLICES = (36, 72), (1, 2), (4, 8)

# (key, label, unit scale, unit, group) — group "first": the first-impact window, "time": event
# times, "late": after the first-impact window to the end of the run
METRICS = (
    ("peak_axial_first", "peak axial force, first impact", 1.0, "N", "first"),
    ("peak_radial_first_upper", "peak radial force upper, first impacts", 1.0, "N", "first"),
    ("peak_radial_first_lower", "peak radial force lower, first impacts", 1.0, "N", "first"),
    ("orbit_max_first_upper", "orbit max radius upper, first impacts", 1e6, "µm", "first"),
    ("orbit_max_first_lower", "orbit max radius lower, first impacts", 1e6, "µm", "first"),
    ("spinup_upper", "ring spin-up time upper", 1e3, "ms", "time"),
    ("spinup_lower", "ring spin-up time lower", 1e3, "ms", "time"),
    ("first_bore_contact_upper", "first bore contact upper", 1e3, "ms", "time"),
    ("first_bore_contact_lower", "first bore contact lower", 1e3, "ms", "time"),
    ("whirl_onset_upper", "whirl onset upper (10 ms continuous rub)", 1e3, "ms", "time"),
    ("whirl_onset_lower", "whirl onset lower (10 ms continuous rub)", 1e3, "ms", "time"),
    ("peak_axial_late", "peak axial force, late", 1.0, "N", "late"),
    ("peak_radial_late_upper", "peak radial force upper, late", 1.0, "N", "late"),
    ("peak_radial_late_lower", "peak radial force lower, late", 1.0, "N", "late"),
    ("orbit_max_late_upper", "orbit max radius upper, late", 1e6, "µm", "late"),
    ("orbit_max_late_lower", "orbit max radius lower, late", 1e6, "µm", "late"),
)


# --------------------------------------------------------------------------------------
# metrics from a result dataset
# --------------------------------------------------------------------------------------


def _first_crossing(t, flag, pen):
    """First time `flag` is set, refined to the zero crossing of `pen` before it; None if never."""
    idx = np.flatnonzero(flag)
    if idx.size == 0:
        return None
    i = int(idx[0])
    if i > 0 and pen[i - 1] < 0 <= pen[i]:
        return float(t[i - 1] + (-pen[i - 1]) / (pen[i] - pen[i - 1]) * (t[i] - t[i - 1]))
    return float(t[i])


def continuous_contact_onset(t, contact, hold):
    """First sample time from which `contact` stays set at every sample for at least `hold`
    seconds (None if it never does within the record)."""
    c = np.asarray(contact, dtype=float) > 0.5
    if not c.any():
        return None
    # start and end index of every run of consecutive set samples
    d = np.diff(np.concatenate(([0], c.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    for s, e in zip(starts, ends):
        if t[e] - t[s] >= hold - 1e-12:
            return float(t[s])
    return None


def case_metrics(ds, summary) -> dict:
    t = np.asarray(ds.time.values, dtype=float)
    out = {}
    fax = np.nansum(np.asarray(ds.axial_force.transpose("time", "bearing").values), axis=1)
    t_ax = summary.get("first_axial_contact_time_s")
    if t_ax is not None:
        out["peak_axial_first"] = float(np.max(fax[(t >= t_ax) & (t <= t_ax + FIRST_WINDOW)]))
        late = t > t_ax + FIRST_WINDOW
        out["peak_axial_late"] = float(np.max(fax[late])) if late.any() else None
    else:
        out["peak_axial_first"] = out["peak_axial_late"] = None
    for b in ("upper", "lower"):
        frad = np.asarray(ds.radial_force.sel(bearing=b).values)
        rad = np.hypot(ds.orbit_x.sel(bearing=b).values, ds.orbit_y.sel(bearing=b).values)
        c = np.asarray(ds.contact_radial.sel(bearing=b).values) > 0.5
        t_rc = _first_crossing(t, c, np.asarray(ds.penetration_radial.sel(bearing=b).values))
        out[f"first_bore_contact_{b}"] = t_rc
        out[f"peak_radial_first_{b}"] = out[f"orbit_max_first_{b}"] = None
        out[f"peak_radial_late_{b}"] = out[f"orbit_max_late_{b}"] = None
        if t_rc is not None:
            w = (t >= t_rc) & (t <= t_rc + FIRST_WINDOW)
            out[f"peak_radial_first_{b}"] = float(np.max(frad[w]))
            out[f"orbit_max_first_{b}"] = float(np.max(rad[w]))
            late = t > t_rc + FIRST_WINDOW
            if late.any():
                out[f"peak_radial_late_{b}"] = float(np.max(frad[late]))
                out[f"orbit_max_late_{b}"] = float(np.max(rad[late]))
        out[f"spinup_{b}"] = summary.get(f"ring_spinup_time_{b}_s")
        out[f"whirl_onset_{b}"] = continuous_contact_onset(t, c, WHIRL_HOLD)
        out[f"whirl_{b}"] = summary.get(f"whirl_{b}")
    return out


# --------------------------------------------------------------------------------------
# cases
# --------------------------------------------------------------------------------------


def overrides_for(d: dict) -> dict:
    return {
        "upper.segments": d["segments"],
        "upper.rings": d["rings"],
        "upper.segment_phase": d["phase"],
        "upper.slices": d["slices"],
        "lower.slices": d["slices"],
    }


def level_key(d: dict) -> str:
    return f"seg{d['segments']}_ph{d['phase']:g}_r{d['rings']}_sl{d['slices']}"


def case_name(scen: str, d: dict, solver: str = "ref", duration: float | None = None) -> str:
    s = f"{scen}_{level_key(d)}_{solver.replace(' ', '')}"
    return s if duration is None else f"{s}_T{duration:g}"


KEEP = (
    "rotor_speed",
    "orbit_x",
    "orbit_y",
    "orbit_rel_x",
    "orbit_rel_y",
    "ring_speed",
    "axial_force",
    "radial_force",
    "contact_axial",
    "contact_radial",
    "penetration_axial",
    "penetration_radial",
    "radial_clearance",
)  # what the metrics read (summarize() finds what it needs among them)


def run_case(
    scen: str,
    d: dict,
    solver: str = "ref",
    solver_ov: dict | None = None,
    duration: float | None = None,
    cache: Path | None = None,
    log=print,
) -> dict:
    """Run one case (or read its reduced dataset from `cache`) and return its metrics."""
    import xarray as xr

    from rotordrop.analysis.metrics import summarize

    name = case_name(scen, d, solver, duration)
    path = cache / f"{name}.nc" if cache is not None else None
    if path is not None and path.exists():
        ds = xr.load_dataset(path)
    else:
        from rotordrop.scenario import load_scenario
        from rotordrop.simulate import simulate

        sc = SCENARIOS[scen]
        ov = {
            **REFERENCE,
            **(solver_ov or {}),
            "drop.duration": duration or sc["duration"],
            **overrides_for(d),
        }
        t0 = time.perf_counter()
        r = simulate(load_scenario(sc["preset"], ov))
        wall = time.perf_counter() - t0
        ds = r.dataset[list(KEEP)]
        ds.attrs["case_wall_s"] = wall
        log(f"  {name}: {wall:.1f} s, {r.summary['solver_steps']} steps")
        if path is not None:
            cache.mkdir(parents=True, exist_ok=True)
            ds.to_netcdf(path)
    return {
        "name": name,
        "wall_s": float(ds.attrs["case_wall_s"]),
        "steps": int(ds.attrs["solver_steps"]),
        "metrics": case_metrics(ds, summarize(ds)),
    }


def levels(quick: bool):
    """(family, label, discretisation) in table order; the default appears once per family."""
    segs, rings, slices = (
        (QUICK_SEGMENTS, QUICK_RINGS, QUICK_SLICES) if quick else (SEGMENTS, RINGS, SLICES)
    )
    out = []
    for n in segs:
        for ph in (0.0, 0.5):
            out.append(
                (
                    "segments",
                    f"seg {n}" + (" ½" if ph else ""),
                    {**DEFAULT, "segments": n, "phase": ph},
                )
            )
    for n in rings:
        out.append(("rings", f"rings {n}", {**DEFAULT, "rings": n}))
    for n in slices:
        out.append(("slices", f"slices {n}", {**DEFAULT, "slices": n}))
    return out


# --------------------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------------------


def _pct(a, b):
    """(a − b)/|b| in %, None if either is missing."""
    if a is None or b is None or not np.isfinite(a) or not np.isfinite(b) or b == 0:
        return None
    return 100.0 * (a - b) / abs(b)


def _fmt_pct(x):
    return "–" if x is None else f"{x:+.2f}"


def _fmt_val(x, scale):
    if x is None:
        return "–"
    v = x * scale
    return f"{v:.1f}" if abs(v) < 1e4 else f"{v:.0f}"


def changes(results: dict, quick: bool):
    """Per metric: {column label: % change}. Columns: doublings within each family, the
    half-segment shift at each segment count, the solver scatter."""
    segs, rings, slices = (
        (QUICK_SEGMENTS, QUICK_RINGS, QUICK_SLICES) if quick else (SEGMENTS, RINGS, SLICES)
    )
    cols = []
    for fam, vals, key in (
        ("seg", segs, "segments"),
        ("rings", rings, "rings"),
        ("slices", slices, "slices"),
    ):
        for n in vals:
            if 2 * n in vals:
                cols.append((f"{fam} {n}→{2 * n}", {**DEFAULT, key: n}, {**DEFAULT, key: 2 * n}))
    shift = [
        (f"½-shift @{n}", {**DEFAULT, "segments": n}, {**DEFAULT, "segments": n, "phase": 0.5})
        for n in segs
    ]
    out = {}
    for key, *_ in METRICS:
        row = {}
        for label, coarse, fine in cols:
            row[label] = _pct(results[level_key(fine)][key], results[level_key(coarse)][key])
        for label, base, shifted in shift:
            row[label] = _pct(results[level_key(shifted)][key], results[level_key(base)][key])
        sc = [
            _pct(results[f"solver {s}"][key], results[level_key(DEFAULT)][key])
            for s, _ in SOLVER_CHECKS
        ]
        sc += [
            _pct(results[f"finest solver {s}"][key], results[level_key(FINEST)][key])
            for s, _ in SOLVER_CHECKS
        ]
        sc = [abs(x) for x in sc if x is not None]
        row["solver"] = max(sc) if sc else None
        out[key] = row
    return out


def verdict(row: dict, default_cols: list[str]) -> str:
    """chaotic: the solver scatter alone reaches a quarter of the tolerance (CHAOS), so a change
    below the tolerance cannot be told from it; converged: every doubling and the half-segment
    shift at the default level stay below the tolerance; else not converged (naming the largest
    change)."""
    s = row.get("solver")
    if s is not None and s >= CHAOS:
        return "chaotic"
    vals = [abs(row[c]) for c in default_cols if row.get(c) is not None]
    if not vals:
        return "n/a"
    big = max(vals)
    if big < TOLERANCE:
        return "converged" + (" (at solver noise)" if s is not None and big <= s else "")
    return f"not converged ({max(default_cols, key=lambda c: abs(row.get(c) or 0))})"


def default_columns() -> list[str]:
    """The doublings starting at the default level and its half-segment shift."""
    d = DEFAULT
    return [
        f"seg {d['segments']}→{2 * d['segments']}",
        f"rings {d['rings']}→{2 * d['rings']}",
        f"slices {d['slices']}→{2 * d['slices']}",
        f"½-shift @{d['segments']}",
    ]


def build_tables(results: dict, quick: bool):
    lv = levels(quick)
    headers = ["metric", "unit"] + [lab for _, lab, _ in lv] + [s for s, _ in SOLVER_CHECKS]
    rows = []
    for key, label, scale, unit, _ in METRICS:
        r = [label, unit] + [_fmt_val(results[level_key(d)][key], scale) for _, _, d in lv]
        r += [_fmt_val(results[f"solver {s}"][key], scale) for s, _ in SOLVER_CHECKS]
        rows.append(r)
    for b in ("upper", "lower"):
        rows.append(
            [f"whirl type {b}", ""]
            + [str(results[level_key(d)][f"whirl_{b}"]) for _, _, d in lv]
            + [str(results[f"solver {s}"][f"whirl_{b}"]) for s, _ in SOLVER_CHECKS]
        )
    values = (headers, rows)

    ch = changes(results, quick)
    cols = list(next(iter(ch.values())).keys())
    dcols = [c for c in default_columns() if c in cols]
    h2 = (
        ["metric", "default"]
        + [c if c != "solver" else "solver scatter" for c in cols]
        + [f"verdict (default {DEFAULT['segments']}/{DEFAULT['rings']}/{DEFAULT['slices']})"]
    )
    rows2 = []
    for key, label, scale, unit, _ in METRICS:
        row = ch[key]
        v = _fmt_val(results[level_key(DEFAULT)][key], scale)
        cells = [
            _fmt_pct(row[c]) if c != "solver" else ("–" if row[c] is None else f"{row[c]:.2f}")
            for c in cols
        ]
        rows2.append([label, v if v == "–" else f"{v} {unit}"] + cells + [verdict(row, dcols)])
    return values, (h2, rows2), ch


def md_table(headers, rows):
    esc = lambda s: str(s).replace("|", "\\|")  # noqa: E731
    lines = [
        "| " + " | ".join(esc(h) for h in headers) + " |",
        "|" + "|".join("---" if i == 0 else "---:" for i in range(len(headers))) + "|",
    ]
    lines += ["| " + " | ".join(esc(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


# --------------------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--markdown", type=Path, help="also write the tables as markdown to FILE")
    ap.add_argument("--json", type=Path, help="write every case's metrics and the changes as JSON")
    ap.add_argument(
        "--cache", type=Path, help="keep per-case metrics here; cached cases are not rerun"
    )
    ap.add_argument("--quick", action="store_true", help="only the default level and its doublings")
    ap.add_argument(
        "--late", action="store_true", help="add the tilted drop's whole-0.5 s peaks (~2.5 min)"
    )
    ap.add_argument(
        "--scenario",
        choices=sorted(SCENARIOS),
        action="append",
        help="run only these scenarios (repeatable; default: all)",
    )
    a = ap.parse_args(argv)
    log = lambda *x: print(*x, file=sys.stderr, flush=True)  # noqa: E731

    from rotordrop.simulate import simulate

    simulate("Pang2023", overrides={"drop.duration": 1e-4})  # compile / warm the JIT cache

    md, out_json, total = [], {}, 0.0
    for scen in a.scenario or list(SCENARIOS):
        log(f"{scen}:")
        res = {}
        for _, _, d in levels(a.quick):
            if level_key(d) not in res:  # the default level is in every family
                r = run_case(scen, d, cache=a.cache, log=log)
                res[level_key(d)] = r["metrics"]
                total += r["wall_s"]
        r = run_case(scen, FINEST, cache=a.cache, log=log)
        res[level_key(FINEST)] = r["metrics"]
        total += r["wall_s"]
        for s, ov in SOLVER_CHECKS:
            for lev, pre in ((DEFAULT, "solver"), (FINEST, "finest solver")):
                r = run_case(scen, lev, solver=s, solver_ov=ov, cache=a.cache, log=log)
                res[f"{pre} {s}"] = r["metrics"]
                total += r["wall_s"]
        values, chg, ch = build_tables(res, a.quick)
        title = SCENARIOS[scen]["title"]
        print(
            f"\n{title}: values (dopri5 rtol 1e-8 atol 1e-10 unless named; '½' = segment_phase 0.5)"
        )
        print(fmt_table(*values, left=2))
        print(
            f"\n{title}: change in % (doubling: (fine − coarse)/|fine|; ½-shift: (shifted − unshifted)/|unshifted|;"
            f" solver scatter: largest |change| at a tighter rtol or atol, at the default and at"
            f" {FINEST['segments']}/{FINEST['rings']}/{FINEST['slices']})"
        )
        print(fmt_table(*chg))
        md += [
            f"**{title}: values**\n",
            md_table(*values),
            "",
            f"**{title}: change in %**\n",
            md_table(*chg),
            "",
        ]
        out_json[scen] = {"cases": res, "changes": ch}

    if a.late:
        log("tilted, whole 0.5 s:")
        lres = {}
        for s, ov in (("ref", {}),) + SOLVER_CHECKS:
            r = run_case(
                "tilted", DEFAULT, solver=s, solver_ov=ov, duration=0.5, cache=a.cache, log=log
            )
            lres[s] = r["metrics"]
            total += r["wall_s"]
        keys = [m for m in METRICS if m[4] == "late"]
        headers = ["metric", "unit", "reference", *[s for s, _ in SOLVER_CHECKS], "scatter %"]
        rows = []
        for key, label, scale, unit, _ in keys:
            sc = [_pct(lres[s][key], lres["ref"][key]) for s, _ in SOLVER_CHECKS]
            sc = [abs(x) for x in sc if x is not None]
            rows.append(
                [
                    label,
                    unit,
                    _fmt_val(lres["ref"][key], scale),
                    *[_fmt_val(lres[s][key], scale) for s, _ in SOLVER_CHECKS],
                    f"{max(sc):.2f}" if sc else "–",
                ]
            )
        print(
            f"\nPang2023, whole 0.5 s (default {DEFAULT['segments']}/{DEFAULT['rings']}/{DEFAULT['slices']}): solver scatter of the late metrics"
        )
        print(fmt_table(headers, rows, left=2))
        md += [
            f"**Pang2023, whole 0.5 s (default {DEFAULT['segments']}/{DEFAULT['rings']}/{DEFAULT['slices']}):"
            " solver scatter of the late metrics**\n",
            md_table(headers, rows),
            "",
        ]
        out_json["tilted_0.5s"] = lres

    print(f"\ncompute: {total:.0f} s of simulate() (cached cases count their original run)")
    if a.markdown:
        a.markdown.write_text("\n".join(md))
    if a.json:
        a.json.write_text(
            json.dumps(
                out_json,
                indent=1,
                default=lambda x: None if isinstance(x, float) and math.isnan(x) else x,
            )
        )


if __name__ == "__main__":
    main()
