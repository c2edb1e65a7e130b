"""The spin-down use case: speed over the whole spin-down, where the steps go, memory, accuracy.

    python benchmarks/bench_spindown.py --whole            # Pang2023-spindown to 1 000 r/min (~80 CPU s)
    python benchmarks/bench_spindown.py --window 10        # shipped vs reference over the first 10 s
    python benchmarks/bench_spindown.py --window 10 --late # ... and over the last 10 s (two whole runs)
    python benchmarks/bench_spindown.py --window 10 --set solver.atol=1e-7  # ... and a candidate
    python benchmarks/bench_spindown.py --whole --set solver.averaging.enabled=true  # averaged
    python benchmarks/bench_spindown.py --whole --preset Pang2023-spindown-long --resolved
        # the averaged preset whole, then resolved throughout, and compare_averaged.py's table

Each run is a separate process (its peak memory is its own) that streams to a temporary
results.nc as the CLI does. Speed is printed as simulated s per wall s and per CPU s (the
machine may be shared: CPU time is what one core would take) against the issue's target of
10 simulated s per wall s. `--whole` also draws the figures (bounded memory: their peak is
part of the process's) and prints the solver's steps per simulated second against the spin
speed: where the steps go. The accuracy table compares the shipped solver settings with a
reference ten times tighter (REFERENCE) on a window: speeds, orbit radius in the ring and
energy audit within 2 %, peak radial forces within 5 % (the issue's bounds; docs/coastdown.md).
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PRESET = "Pang2023-spindown"  # the default of --preset
TARGET = 10.0  # simulated s per wall s (the issue)
REFERENCE = {
    "solver.rtol": 1e-7,
    "solver.slip_atol": "3e-8 m/s",
    "solver.atol": 1e-9,
    "solver.averaging.enabled": False,
}
RESOLVED = {
    "solver.averaging.enabled": False,
    "solver.max_steps": 10**9,
}  # --resolved: the shipped tolerances, no averaging
RPM = 30 / np.pi
BOUNDS = {"speed": 0.02, "orbit": 0.02, "force": 0.05}


def _record_steps(log):
    """Wrap the integrator's per-chunk call to log (t, accepted steps, spin) after each chunk."""
    import rotordrop.solve.integrate as integ
    from rotordrop.solve import layout as L

    inner = integ._advance

    def advance(step_chunk, model, t, y, h, t_end, k1, t_chunk, y_chunk, stats, duration):
        out = inner(step_chunk, model, t, y, h, t_end, k1, t_chunk, y_chunk, stats, duration)
        log.append((out[0], int(stats[1]), float(y[L.OMEGA])))
        return out

    integ._advance = advance


def _window_values(ds, t0, t1) -> dict:
    w = ds.sel(time=slice(t0, t1))
    radius = np.hypot(w.orbit_rel_x.values, w.orbit_rel_y.values)
    dissipated = float(ds.energy_dissipated[-1])
    return {
        "rotor_rpm_end": float(w.rotor_speed[-1]) * RPM,
        **{
            f"ring_rpm_end_{b}": float(w.ring_speed.sel(bearing=b)[-1]) * RPM
            for b in ("upper", "lower")
        },
        **{
            f"orbit_mm_mean_{b}": float(radius[:, i].mean()) * 1e3
            for i, b in enumerate(("upper", "lower"))
        },
        **{
            f"peak_radial_N_{b}": float(w.radial_force.sel(bearing=b).max())
            for b in ("upper", "lower")
        },
        "energy_residual_rel": float(np.abs(ds.energy_residual.values).max()) / dissipated,
    }


def _worker(spec: dict) -> dict:
    import xarray as xr

    from rotordrop.scenario import load_scenario
    from rotordrop.simulate import simulate

    preset = spec["preset"]
    simulate(
        load_scenario(preset, {"drop.duration": 0.01, "solver.stream": False})
    )  # compile/load, untimed
    log = []
    _record_steps(log)
    sc = load_scenario(
        preset,
        {**spec["overrides"], **({"drop.duration": spec["duration"]} if spec["duration"] else {})},
    )
    with tempfile.TemporaryDirectory() as tmp:
        tmp = spec.get("keep") or tmp
        Path(tmp).mkdir(parents=True, exist_ok=True)
        cpu0 = time.process_time()
        r = simulate(sc, stream_to=Path(tmp) / "results.nc")
        cpu = time.process_time() - cpu0
        if spec["figures"]:
            r.save(tmp, figures=True)
        ds = xr.open_dataset(Path(tmp) / "results.nc", engine="h5netcdf")
        t_end = float(ds.time[-1])
        # a window (a, b): from a for b seconds; a < 0: the last -a seconds
        windows = {
            name: _window_values(ds, t_end + a if a < 0 else a, t_end if a < 0 else a + b)
            for name, (a, b) in spec["windows"].items()
        }
        ds.close()
    return {
        "simulated_s": t_end,
        "wall_s": r.summary["wall_time_s"],
        "cpu_s": cpu,
        "steps": r.summary["solver_steps"],
        "max_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "windows": windows,
        "step_log": log,
    }


def _run(spec: dict) -> dict:
    res = subprocess.run(
        [sys.executable, __file__, "--worker", json.dumps(spec)], capture_output=True, text=True
    )
    if res.returncode:
        sys.exit(res.stderr)
    return json.loads(res.stdout.strip().splitlines()[-1])


def _speed_row(name, r):
    rate, cpu_rate = r["simulated_s"] / r["wall_s"], r["simulated_s"] / r["cpu_s"]
    return (
        f"{name:<28} {r['simulated_s']:9.2f} {r['wall_s']:8.1f} {r['cpu_s']:7.1f} {rate:9.3f} {cpu_rate:9.3f} "
        f"{TARGET:6.0f} {'yes' if rate >= TARGET else 'NO':>4} {r['steps']:9d} {r['steps'] / r['simulated_s']:9.0f} "
        f"{r['max_rss_MB']:8.0f}"
    )


def _where_steps_go(log):
    """Steps per simulated second in bands of the spin speed."""
    t, steps, spin = (np.array(c, dtype=float) for c in zip(*log))
    dt, dn = np.diff(t, prepend=0.0), np.diff(steps, prepend=0.0)
    print("\nwhere the steps go (shipped settings): steps per simulated second against the spin")
    print(
        f"{'spin band r/min':>18} {'simulated s':>12} {'steps':>10} {'steps / s':>10} {'mean step us':>13}"
    )
    first = t <= 0.5
    print(
        f"{'drop, t <= 0.5 s':>18} {dt[first].sum():12.2f} {dn[first].sum():10.0f} "
        f"{dn[first].sum() / dt[first].sum():10.0f} {1e6 * dt[first].sum() / dn[first].sum():13.2f}"
    )
    edges = [20001, 15000, 10000, 5000, 0]
    for hi, lo in zip(edges, edges[1:]):
        m = ~first & (spin * RPM < hi) & (spin * RPM >= lo)
        if m.any():
            print(
                f"{f'{lo}-{min(hi, 20000)}':>18} {dt[m].sum():12.2f} {dn[m].sum():10.0f} "
                f"{dn[m].sum() / dt[m].sum():10.0f} {1e6 * dt[m].sum() / dn[m].sum():13.2f}"
            )


def _accuracy(shipped, ref, name="shipped"):
    print(f"\naccuracy: {name} settings against the reference", json.dumps(REFERENCE))
    print(
        f"{'window':<8} {'quantity':<22} {name:>12} {'reference':>12} {'rel. diff':>10} {'bound':>7} {'ok':>4}"
    )
    for name, a in shipped["windows"].items():
        b = ref["windows"][name]
        for key, v in a.items():
            kind = (
                "force"
                if key.startswith("peak")
                else ("orbit" if key.startswith("orbit") else "speed")
            )
            if key == "energy_residual_rel":
                print(
                    f"{name:<8} {key:<22} {v:12.3g} {b[key]:12.3g} {'':>10} {'1e-3':>7} {'yes' if v <= 1e-3 else 'NO':>4}"
                )
                continue
            d = abs(v - b[key]) / abs(b[key])
            print(
                f"{name:<8} {key:<22} {v:12.4g} {b[key]:12.4g} {d:10.2%} {BOUNDS[kind]:7.0%} "
                f"{'yes' if d <= BOUNDS[kind] else 'NO':>4}"
            )


def _compare_resolved(averaged: Path, resolved: Path) -> None:
    """compare_averaged.py's table of the two whole runs' files."""
    import compare_averaged  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

    print("\naccuracy: the shipped (averaged) run against the same run resolved throughout")
    compare_averaged.main([str(averaged), str(resolved)])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--whole", action="store_true", help="the whole spin-down, shipped settings, with figures"
    )
    ap.add_argument(
        "--window", type=float, help="accuracy over the first WINDOW s (shipped vs reference)"
    )
    ap.add_argument(
        "--late", action="store_true", help="with --window: also the last WINDOW s (two whole runs)"
    )
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="with --window: also run a candidate with these overrides; with --whole alone: the "
        "whole run's overrides (repeatable)",
    )
    ap.add_argument("--preset", default=PRESET, help=f"the spin-down preset (default {PRESET})")
    ap.add_argument(
        "--resolved",
        action="store_true",
        help="with --whole: also the whole run resolved throughout (no averaging), compared",
    )
    ap.add_argument("--json", metavar="PATH")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker is not None:
        print(json.dumps(_worker(json.loads(args.worker))))
        return 0
    rows = {}
    header = (
        f"{'run':<28} {'sim s':>9} {'wall s':>8} {'CPU s':>7} {'sim/wall':>9} {'sim/CPU':>9} {'target':>6} "
        f"{'met':>4} {'steps':>9} {'steps/s':>9} {'RSS MB':>8}"
    )
    keep = Path(tempfile.mkdtemp())
    whole = {"preset": args.preset, "duration": None, "windows": {}}
    if args.whole:
        print("whole spin-down ...", file=sys.stderr, flush=True)
        overrides = {} if args.window else dict(kv.split("=", 1) for kv in args.set)
        rows["whole"] = _run(
            {**whole, "overrides": overrides, "figures": True, "keep": str(keep / "a")}
        )
    if args.whole and args.resolved:
        print("whole spin-down, resolved ...", file=sys.stderr, flush=True)
        rows["resolved"] = _run(
            {**whole, "overrides": RESOLVED, "figures": False, "keep": str(keep / "r")}
        )
    if args.window:
        w = args.window
        windows = {"first": (0.0, w)} | ({"late": (-w, w)} if args.late else {})
        candidate = dict(kv.split("=", 1) for kv in args.set)
        runs = (("shipped", {}), ("reference", REFERENCE)) + (
            (("candidate", candidate),) if candidate else ()
        )
        for name, overrides in runs:
            print(
                f"{name}, {'whole run' if args.late else f'{w:g} s'} ...",
                file=sys.stderr,
                flush=True,
            )
            rows[name] = _run(
                {
                    "preset": args.preset,
                    "overrides": overrides,
                    "duration": None if args.late else w,
                    "figures": False,
                    "windows": windows,
                }
            )
    print(f"{args.preset}: 20 000 -> 1 000 r/min, brake + windage; streamed output, 1 kHz")
    print(header)
    for name, r in rows.items():
        print(_speed_row(name, r))
    if "whole" in rows:
        _where_steps_go(rows["whole"]["step_log"])
    if "resolved" in rows:
        _compare_resolved(keep / "a" / "results.nc", keep / "r" / "results.nc")
    shutil.rmtree(keep, ignore_errors=True)
    if "reference" in rows:
        _accuracy(rows["shipped"], rows["reference"])
    if "candidate" in rows:
        print("candidate overrides:", json.dumps(dict(kv.split("=", 1) for kv in args.set)))
        _accuracy(rows["candidate"], rows["reference"], "candidate")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
