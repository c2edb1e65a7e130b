"""A whirl-cycle-averaged spin-down against the same spin-down resolved throughout, on windows
(docs/coastdown.md, "Whirl-cycle averaging").

    rotordrop run Pang2023-spindown --no-figures -o runs/resolved
    rotordrop run Pang2023-spindown --no-figures -o runs/averaged --set solver.averaging.enabled=true
    python benchmarks/compare_averaged.py runs/averaged/results.nc runs/resolved/results.nc

Per window (the first 10 s, 30-40 s and the last 10 s of the resolved run): the spins at the
window's middle (near the stop a small lag in time is a large share of the speed left), the largest temperature per bearing, the mean orbit radius in the ring, the peak
radial force and the share of samples in each whirl regime; then the time to 1 000 r/min and the
energy residuals. Bounds (the issue's): speeds, temperatures and orbits 2 %, peak forces 5 %.
"""

from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

RPM = 30 / np.pi
BOUNDS = {"rpm": 0.02, "temperature": 0.02, "orbit": 0.02, "peak": 0.05}


def time_at_speed(ds, rpm: float) -> float:
    """The first time the rotor's spin falls below `rpm` (linear between samples)."""
    s, t = ds.rotor_speed.values * RPM, ds.time.values
    i = int(np.argmax(s < rpm))
    return float(np.interp(rpm, s[i : i - 2 : -1], t[i : i - 2 : -1])) if i > 0 else float("nan")


def window_rows(ds, t0, t1, t_at):
    w = ds.sel(time=slice(t0, t1))
    mid = ds.sel(time=min(0.5 * (t0 + t1), t_at), method="nearest")
    yield "rpm", "rotor rpm at the window's middle", float(mid.rotor_speed) * RPM
    for b in ("upper", "lower"):
        yield "rpm", f"ring rpm {b}", float(mid.ring_speed.sel(bearing=b)) * RPM
        yield (
            "temperature",
            f"largest temperature {b} (°C)",
            float(w.temperature.sel(bearing=b).max()) - 273.15,
        )
        radius = np.hypot(w.orbit_rel_x.sel(bearing=b), w.orbit_rel_y.sel(bearing=b))
        yield "orbit", f"mean orbit radius {b} (mm)", float(radius.mean()) * 1e3
        yield "peak", f"peak radial force {b} (N)", float(w.radial_force.sel(bearing=b).max())
        regime = w.whirl_regime.sel(bearing=b).values.astype(int)
        yield (
            None,
            f"whirl regime shares {b}",
            np.round(np.bincount(regime, minlength=6) / regime.size, 3),
        )


def compare(avg, ref):
    """Rows (window, quantity, averaged, resolved, relative difference or None, bound or None)."""
    t_end = float(ref.time[-1])
    # both at the same simulated time: the earlier of the two stops
    t_common = min(t_end, float(avg.time[-1]))
    for t0, t1 in ((0.0, 10.0), (30.0, 40.0), (t_end - 10.0, t_end)):
        rows_r = list(window_rows(ref, t0, t1, t_common))
        for (kind, name, x), (_, _, y) in zip(window_rows(avg, t0, t1, t_common), rows_r):
            window = f"{t0:5.1f}-{t1:<5.1f}"
            if kind is None:
                yield window, name, x, y, None, None
            else:
                yield window, name, x, y, (x - y) / abs(y), BOUNDS[kind]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("averaged")
    ap.add_argument("resolved")
    a = ap.parse_args(argv)
    avg, ref = (xr.open_dataset(p, engine="h5netcdf") for p in (a.averaged, a.resolved))
    print(
        f"{'window':<12} {'quantity':<34} {'averaged':>12} {'resolved':>12} {'diff':>8} {'bound':>6}"
    )
    for window, name, x, y, d, bound in compare(avg, ref):
        if d is None:
            print(f"{window} {name:<34} {x} {y}")
        else:
            ok = "ok" if abs(d) <= bound else "MISS"
            print(f"{window} {name:<34} {x:12.5g} {y:12.5g} {100 * d:+7.2f}% {ok:>6}")
    ta, tr = time_at_speed(avg, 1000), time_at_speed(ref, 1000)
    print(
        f"time to 1 000 r/min: averaged {ta:.3f} s, resolved {tr:.3f} s ({100 * (ta - tr) / tr:+.2f} %)"
    )
    for name, ds in (("averaged", avg), ("resolved", ref)):
        res = float(abs(ds.energy_residual).max() / ds.energy_dissipated[-1])
        print(
            f"{name}: energy residual {res:.2e} of the dissipated energy; "
            f"{ds.attrs.get('averaged_s', 0.0):.1f} s of {float(ds.time[-1]):.1f} s projected in "
            f"{ds.attrs.get('averaging_jumps', 0)} jumps; {ds.attrs['solver_steps']} steps"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
