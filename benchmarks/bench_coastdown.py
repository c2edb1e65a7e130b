"""The coast-down use case: simulated seconds per wall second and memory.

    python benchmarks/bench_coastdown.py                 # the Pang2023-coastdown preset, 60 s (~1 min)
    python benchmarks/bench_coastdown.py --duration 10   # a shorter cut

Runs the preset as shipped (results streamed to a temporary results.nc, no figures), after an
untimed 0.01 s warm-up, and prints the integration's wall time, the simulated seconds per wall
second against the target (>= 1), the peak resident memory of this process, the rotor and ring
speeds at the end and the largest radial force. Each length runs in its own process, so the
peak memory of a 2 s and a 60 s run can be compared: bounded memory means they are the same.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

TARGET = 1.0  # simulated s per wall s


def _worker(duration: float) -> None:
    from rotordrop.scenario import load_scenario
    from rotordrop.simulate import simulate

    simulate(load_scenario("Pang2023-coastdown", {"drop.duration": 0.01, "solver.stream": False}))
    with tempfile.TemporaryDirectory() as tmp:
        r = simulate(load_scenario("Pang2023-coastdown", {"drop.duration": duration}),
                     stream_to=Path(tmp) / "results.nc")
        s = r.summary
        out = {"simulated_s": float(r.dataset.time[-1]), "wall_s": s["wall_time_s"],
               "steps": s["solver_steps"], "rotor_rpm_end": s["rotor_speed_end_rad_s"] * 30 / 3.141592653589793,
               "ring_upper_rpm_end": s["ring_speed_end_upper_rad_s"] * 30 / 3.141592653589793,
               "peak_radial_N": max(s["peak_radial_force_upper_N"], s["peak_radial_force_lower_N"]),
               "max_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
        r.dataset.close()
    print(json.dumps(out))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, nargs="+", default=[2.0, 60.0],
                    help="simulated seconds, one process each (default 2 and 60)")
    ap.add_argument("--json", metavar="PATH")
    ap.add_argument("--worker", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker is not None:
        _worker(args.worker)
        return 0
    rows = []
    for d in args.duration:
        print(f"coast-down, {d:g} s ...", file=sys.stderr, flush=True)
        res = subprocess.run([sys.executable, __file__, "--worker", str(d)], capture_output=True, text=True, check=True)
        rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
    print("Pang2023-coastdown (20 000 r/min, outer rings on damped springs; streamed output, 1 kHz)")
    print(f"{'simulated s':>12} {'wall s':>8} {'sim s / wall s':>15} {'target':>7} {'met':>4} {'steps':>9} "
          f"{'peak RSS MB':>12} {'rotor r/min end':>16} {'ring r/min end':>15} {'max radial N':>13}")
    for r in rows:
        rate = r["simulated_s"] / r["wall_s"]
        print(f"{r['simulated_s']:12.2f} {r['wall_s']:8.2f} {rate:15.2f} {TARGET:7.1f} {'yes' if rate >= TARGET else 'NO':>4} "
              f"{r['steps']:9d} {r['max_rss_MB']:12.0f} {r['rotor_rpm_end']:16.0f} {r['ring_upper_rpm_end']:15.0f} "
              f"{r['peak_radial_N']:13.0f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
