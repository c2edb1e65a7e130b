"""Wall time of a drop: the compiled model against the same model uncompiled under scipy RK45.

    python benchmarks/bench_drop.py                 # table on stdout (~2.5 min on 2 cores)
    python benchmarks/bench_drop.py --json out.json # also write the figures

Compiled: `simulate(preset)` for the full preset drop (0.5 s), JIT cache warm (one untimed run
first), median of `--repeats` (3) runs, end-to-end wall (build_model + integrate + dataset +
summary) and the integration alone.

Baseline (docs/solver.md): the SAME scenario with `solver.method = "RK45"` (scipy solve_ivp)
and the kernel run as plain Python (NUMBA_DISABLE_JIT=1 set in a fresh subprocess before
rotordrop is imported), on a short horizon `--baseline-duration` (default 0.04 s for Pang2023,
which covers the first impacts and ~35 ms of rubbing and takes ~45 s here; 0.3 s for the centric
preset, whose first 0.3 s cost ~10x less per simulated second). Its wall time per simulated
second is compared with the compiled run's wall time per simulated second (the headline
ratio); the compiled run on the same short horizon is also given (like-for-like ratio),
because the cost per simulated second is not uniform over a drop.

Targets printed next to the figures: "first": <= 5 s for the default 0.5 s drop and >= 50x the
baseline; "fast": <= 0.5 s and >= 300x. The key metrics of the timed settings are then
printed beside a tight-tolerance dopri5 reference of the same drop.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time

from _common import fmt_table, time_runs  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

PRESETS = ("Pang2023", "Pang2023-centric")
# baseline horizon per preset, each ~30-60 s uncompiled on a 2-core x86 box: the eccentric drop
# rubs from ~5 ms on and is dense from the start; the centric one stays cheap for longer
BASELINE_DURATION = {"Pang2023": 0.04, "Pang2023-centric": 0.3}
TARGETS = (("first", 5.0, 50.0), ("fast", 0.5, 300.0))


# --------------------------------------------------------------------------- baseline worker
def _baseline_worker(preset: str, duration: float) -> None:
    """Runs in a subprocess with NUMBA_DISABLE_JIT=1; prints one JSON line."""
    import numba

    from rotordrop.simulate import simulate

    t0 = time.perf_counter()
    r = simulate(preset, overrides={"drop.duration": duration, "solver.method": "RK45"})
    wall = time.perf_counter() - t0
    a = r.dataset.attrs
    print(json.dumps({
        "preset": preset, "duration_s": duration, "method": a["solver_method"],
        "numba_disable_jit": int(numba.config.DISABLE_JIT),
        "wall_s": wall, "integration_wall_s": float(a["wall_time_s"]),
        "nfev": int(a["solver_nfev"]), "status": int(a["solver_status"]),
        "peak_axial_force_N": r.summary["peak_axial_force_N"],
    }))


def run_baseline(preset: str, duration: float) -> dict:
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    cmd = [sys.executable, os.path.abspath(__file__), "--baseline-worker", preset, repr(duration)]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"baseline worker failed ({p.returncode}):\n{p.stderr[-3000:]}")
    res = json.loads(p.stdout.strip().splitlines()[-1])
    if res["numba_disable_jit"] != 1:
        raise RuntimeError("the baseline subprocess did not run with the JIT disabled")
    return res


# --------------------------------------------------------------------------- compiled runs
def time_compiled(preset: str, repeats: int, duration: float | None = None, warm: bool = True) -> dict:
    from rotordrop.simulate import simulate

    ov = {} if duration is None else {"drop.duration": duration}
    if warm:
        simulate(preset, overrides=ov)  # loads (or builds) the numba cache; untimed
    walls, integ, r = time_runs(preset, ov, repeats)
    a = r.dataset.attrs
    return {
        "preset": preset, "duration_s": float(r.model.scenario.drop.duration),
        "simulated_s": float(r.dataset.time.values[-1]), "method": a["solver_method"],
        "wall_s": statistics.median(walls), "wall_runs_s": walls,
        "integration_wall_s": statistics.median(integ),
        "steps": int(a["solver_steps"]), "nfev": int(a["solver_nfev"]), "rejected": int(a["solver_rejected"]),
    }


ACCURACY_KEYS = ("peak_axial_force_N", "peak_radial_force_upper_N", "peak_radial_force_lower_N",
                 "mean_axial_force_after_0p1s_N", "settled_axial_force_N", "ring_speed_end_upper_rad_s",
                 "ring_speed_end_lower_rad_s", "ring_spinup_time_upper_s", "orbit_max_radius_upper_m",
                 "orbit_major_upper_m", "max_ball_load_upper_N", "energy_residual_relative")


def compare_to_reference(preset: str) -> list:
    """Key metrics of the preset as shipped beside a tight-tolerance dopri5 run of the same drop:
    speed is not bought with accuracy silently."""
    from rotordrop.scenario import load_scenario
    from rotordrop.simulate import simulate
    from rotordrop.validation import REFERENCE

    fast = simulate(preset).summary
    ref = simulate(load_scenario(preset, REFERENCE)).summary  # the validation set's (docs/solver.md §5)
    return [(k, float(fast[k]), float(ref[k])) for k in ACCURACY_KEYS]


# --------------------------------------------------------------------------- table
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", metavar="PATH", help="write the figures as JSON")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline-duration", type=float, default=None,
                    help="simulated seconds of the uncompiled RK45 baseline, all presets "
                         "(default: 0.04 s eccentric, 0.3 s centric)")
    ap.add_argument("--presets", nargs="+", default=list(PRESETS))
    ap.add_argument("--baseline-worker", nargs=2, metavar=("PRESET", "DURATION"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.baseline_worker:
        _baseline_worker(args.baseline_worker[0], float(args.baseline_worker[1]))
        return 0
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        ap.error("unset NUMBA_DISABLE_JIT for the compiled runs")

    results = []
    for preset in args.presets:
        bdur = args.baseline_duration or BASELINE_DURATION.get(preset, 0.04)
        print(f"[{preset}] compiled, full drop (warm + {args.repeats} timed) ...", file=sys.stderr, flush=True)
        full = time_compiled(preset, args.repeats)
        print(f"[{preset}] compiled, {bdur} s horizon ...", file=sys.stderr, flush=True)
        short = time_compiled(preset, args.repeats, bdur, warm=False)
        print(f"[{preset}] uncompiled RK45 baseline, {bdur} s horizon ...", file=sys.stderr, flush=True)
        base = run_baseline(preset, bdur)
        print(f"[{preset}] tight reference (the validation set's) ...", file=sys.stderr, flush=True)
        accuracy = compare_to_reference(preset)
        base_per_s = base["wall_s"] / base["duration_s"]
        full_per_s = full["wall_s"] / full["simulated_s"]
        short_per_s = short["wall_s"] / short["simulated_s"]
        results.append({
            "preset": preset, "compiled_full": full, "compiled_short": short, "baseline": base,
            "accuracy": accuracy,
            "baseline_wall_per_sim_s": base_per_s, "compiled_wall_per_sim_s": full_per_s,
            "compiled_short_wall_per_sim_s": short_per_s,
            "speedup": base_per_s / full_per_s, "speedup_same_horizon": base_per_s / short_per_s,
            "targets": {name: {"wall_max_s": wmax, "speedup_min": smin,
                               "wall_ok": full["wall_s"] <= wmax, "speedup_ok": base_per_s / full_per_s >= smin}
                        for name, wmax, smin in TARGETS},
        })

    def ok(b):
        return "yes" if b else "NO"

    headers = ["preset", "run", "sim s", "wall s", "integr s", "wall/sim s", "nfev", "speedup"]
    rows = []
    for r in results:
        f, s, b = r["compiled_full"], r["compiled_short"], r["baseline"]
        rows.append([r["preset"], f"compiled {f['method']} (full drop)", f"{f['simulated_s']:.3f}", f"{f['wall_s']:.2f}",
                     f"{f['integration_wall_s']:.2f}", f"{r['compiled_wall_per_sim_s']:.2f}", f["nfev"],
                     f"{r['speedup']:.0f}x"])
        rows.append(["", f"compiled {s['method']} (short)", f"{s['simulated_s']:.3f}", f"{s['wall_s']:.2f}",
                     f"{s['integration_wall_s']:.2f}", f"{r['compiled_short_wall_per_sim_s']:.2f}", s["nfev"],
                     f"{r['speedup_same_horizon']:.0f}x"])
        rows.append(["", "baseline: uncompiled RK45 (short)", f"{b['duration_s']:.3f}", f"{b['wall_s']:.2f}",
                     f"{b['integration_wall_s']:.2f}", f"{r['baseline_wall_per_sim_s']:.1f}", b["nfev"], "1x"])
    print(f"rotordrop drop benchmark  ({platform.processor() or platform.machine()}, {os.cpu_count()} cpu, "
          f"python {platform.python_version()}; compiled = median of {args.repeats}, warm JIT cache)")
    print(fmt_table(headers, rows, left=2))
    print("speedup = baseline wall per simulated second / this row's wall per simulated second "
          "(wall = end-to-end simulate())")
    print()
    theaders = ["preset", "target", "wall <=", "measured", "met", "speedup >=", "measured", "met"]
    trows = []
    for r in results:
        for name, wmax, smin in TARGETS:
            t = r["targets"][name]
            trows.append([r["preset"], name, f"{wmax:g} s", f"{r['compiled_full']['wall_s']:.2f} s", ok(t["wall_ok"]),
                          f"{smin:g}x", f"{r['speedup']:.0f}x", ok(t["speedup_ok"])])
    print(fmt_table(theaders, trows, left=2))
    print()
    print("accuracy of the timed settings against the validation set's tight reference (dopri5, rtol 1e-8, atol 1e-11, slip_atol 3e-8), full drop")
    aheaders = ["preset", "metric", "timed run", "reference", "difference"]
    arows = []
    for r in results:
        for i, (key, a, b) in enumerate(r["accuracy"]):
            # the residual is itself an error measure: show both, no ratio
            diff = "—" if key == "energy_residual_relative" else f"{100 * (a - b) / b:+.3f} %"
            arows.append([r["preset"] if i == 0 else "", key, f"{a:.6g}", f"{b:.6g}", diff])
    print(fmt_table(aheaders, arows, left=2))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": {"cpu": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
                                   "python": platform.python_version()},
                       "repeats": args.repeats,
                       "results": results}, fh, indent=2)
            fh.write("\n")
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
