"""Integrator comparison on one short horizon of the eccentric preset (first impact + rubbing).

    python benchmarks/compare_solvers.py                  # ~1 min on 2 cores
    python benchmarks/compare_solvers.py --duration 0.05 --json out.json

Candidates (all over the compiled rhs): dopri5 at the preset tolerances (rtol 1e-6, atol 1e-9),
dopri5 at a looser (1e-5) and a tighter (1e-7) rtol, the compiled Rosenbrock-W loop `rosw`
(ring blocks implicit) at 1e-6 and 1e-7, scipy LSODA, BDF, Radau and, for
reference, scipy RK45. Errors are relative to a tight reference, dopri5 at rtol 1e-9 /
atol 1e-12, on the same horizon, of: peak axial force, peak radial force (upper), rotor speed at
the end, ring speed at the end (upper and lower) and rotor_z at the end.

Every candidate runs in its own subprocess (JIT cache warmed there with a 0.1 ms drop first,
untimed; median of --repeats = 3 timed runs). One that runs longer than --timeout (180 s, all repeats) is killed and rerun on half the horizon
(against a reference on that horizon); the table says so.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

from _common import fmt_table, time_runs  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

PRESET = "Pang2023"
REFERENCE = ("reference dopri5", "dopri5", 1e-9, 1e-12)
CANDIDATES = (
    ("dopri5 (preset)", "dopri5", None, None),
    ("dopri5 rtol 1e-5", "dopri5", 1e-5, None),
    ("dopri5 rtol 1e-7", "dopri5", 1e-7, None),
    ("rosw (preset)", "rosw", None, None),
    ("rosw rtol 1e-7", "rosw", 1e-7, None),
    ("LSODA", "LSODA", None, None),
    ("BDF", "BDF", None, None),
    ("Radau", "Radau", None, None),
    ("RK45 (scipy)", "RK45", None, None),
)
# (column, how to read it from a Result)
QUANTITIES = (
    ("peak Fax", "peak_axial_force_N"),
    ("peak Frad up", "peak_radial_force_upper_N"),
    ("omega end", "rotor_speed_end_rad_s"),
    ("ring up end", "ring_speed_end_upper_rad_s"),
    ("ring lo end", "ring_speed_end_lower_rad_s"),
    ("rotor_z end", "rotor_z_end_m"),
)


def _worker(method: str, rtol: float | None, atol: float | None, duration: float, repeats: int) -> None:
    import warnings

    from rotordrop.simulate import simulate

    ov = {"drop.duration": duration, "solver.method": method}
    if rtol is not None:
        ov["solver.rtol"] = rtol
    if atol is not None:
        ov["solver.atol"] = atol
    simulate(PRESET, overrides={"drop.duration": 1e-4})  # warm the JIT cache, untimed
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        walls, integ, r = time_runs(PRESET, ov, repeats)
    s, a = r.summary, r.dataset.attrs
    values = {k: s.get(k) for _, k in QUANTITIES if k in s}
    values["rotor_z_end_m"] = float(r.dataset["rotor_z"].values[-1])
    print(json.dumps({
        "method": method, "rtol": float(r.model.scenario.solver.rtol), "atol": float(r.model.scenario.solver.atol),
        "duration_s": duration, "t_end_s": float(r.dataset.time.values[-1]),
        "wall_s": statistics.median(walls), "integration_wall_s": statistics.median(integ), "wall_runs_s": walls,
        "steps": int(a["solver_steps"]), "nfev": int(a["solver_nfev"]), "rejected": int(a["solver_rejected"]),
        "status": int(a["solver_status"]), "warnings": len(w), "values": values,
    }))


def run_one(method, rtol, atol, duration, timeout, repeats=1):
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", method, repr(rtol), repr(atol), repr(duration),
           str(repeats)]
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return None
    if p.returncode != 0:
        return {"error": p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f"rc {p.returncode}"}
    return json.loads(p.stdout.strip().splitlines()[-1])


def _rel(x, ref):
    if x is None or ref is None:
        return None
    return abs(x - ref) / abs(ref) if ref != 0 else abs(x - ref)


def _pct(e):
    if e is None:
        return "n/a"
    return f"{100 * e:.2g}%" if e >= 1e-6 else f"{100 * e:.0e}%"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=0.03, help="simulated seconds (default 0.03)")
    ap.add_argument("--timeout", type=float, default=180.0, help="seconds before a candidate's horizon is cut")
    ap.add_argument("--json", metavar="PATH")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs per candidate (median reported)")
    ap.add_argument("--worker", nargs=5, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        m, rt, at, d, n = args.worker
        def opt(x):
            return None if x == "None" else float(x)

        _worker(m, opt(rt), opt(at), float(d), int(n))
        return 0

    refs = {}

    def reference(duration):
        if duration not in refs:
            print(f"reference dopri5 rtol 1e-9 atol 1e-12, {duration:g} s ...", file=sys.stderr, flush=True)
            refs[duration] = run_one(REFERENCE[1], REFERENCE[2], REFERENCE[3], duration, None)
        return refs[duration]

    reference(args.duration)
    results = []
    for label, method, rtol, atol in CANDIDATES:
        duration, cut = args.duration, False
        while True:
            print(f"{label}, {duration:g} s ...", file=sys.stderr, flush=True)
            r = run_one(method, rtol, atol, duration, args.timeout, args.repeats)
            if r is not None or duration < args.duration / 8:
                break
            duration, cut = duration / 2, True
        if r is None:
            r = {"error": f"over {args.timeout:g} s even at {duration:g} s"}
        r.update(label=label, cut=cut, horizon_s=duration)
        if "error" not in r:
            ref = reference(duration)
            r["errors"] = {k: _rel(r["values"].get(k), ref["values"].get(k)) for _, k in QUANTITIES}
            r["abs_error_rotor_z_end_m"] = abs(r["values"]["rotor_z_end_m"] - ref["values"]["rotor_z_end_m"])
        results.append(r)

    ref = refs[args.duration]
    headers = ["method", "rtol", "horizon s", "wall s", "integr s", "steps", "nfev"] + [f"err {c}" for c, _ in QUANTITIES]
    rows = []
    for r in results:
        if "error" in r:
            rows.append([r["label"], "", f"{r['horizon_s']:g}", "failed*"] + [""] * (len(headers) - 4))
            continue
        rows.append([r["label"], f"{r['rtol']:g}", f"{r['horizon_s']:g}" + (" (cut)" if r["cut"] else ""),
                     f"{r['wall_s']:.2f}", f"{r['integration_wall_s']:.2f}",
                     r["steps"] if r["steps"] >= 0 else "n/a", r["nfev"]]
                    + [_pct(r["errors"][k]) for _, k in QUANTITIES])
    rows.append([REFERENCE[0], f"{ref['rtol']:g}", f"{ref['horizon_s'] if 'horizon_s' in ref else args.duration:g}",
                 f"{ref['wall_s']:.2f}", f"{ref['integration_wall_s']:.2f}", ref["steps"], ref["nfev"]]
                + ["0"] * len(QUANTITIES))
    print(f"{PRESET}, {args.duration:g} s horizon (first axial impact ~5.5 ms, then rubbing); "
          f"errors relative to dopri5 rtol 1e-9 / atol 1e-12")
    print(fmt_table(headers, rows))
    v = ref["values"]
    print("reference values: " + ", ".join(
        f"{c} = {v[k]:.6g}" for c, k in QUANTITIES) + "  (N, N, rad/s, rad/s, rad/s, m)")
    print(f"wall = end-to-end simulate(), median of {args.repeats}, in a fresh process with a warm JIT cache; integr = integration alone; "
          "scipy methods do not report steps")
    for r in results:
        if "error" in r:
            print(f"* {r['label']} failed: {r['error']}")
    if any(r.get("cut") for r in results):
        print("(cut): the method ran over the timeout on the full horizon; rerun on the horizon shown, "
              "errors against a reference on that horizon")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"preset": PRESET, "duration_s": args.duration, "reference": refs, "results": results},
                      fh, indent=2, default=str)
            fh.write("\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
