"""What sets the step in a steady rub (docs/coastdown.md, "What sets the step"; docs/solver.md §3).

    python benchmarks/rub_step_diagnosis.py            # from t = 0.8 s of Pang2023-spindown (~10 CPU s)
    python benchmarks/rub_step_diagnosis.py --preset Pang2023 --t0 0.3 --span 0.003
                                                       # the default drop's whirl (~15 CPU s)

Runs the preset's drop to T0 with the shipped solver (with `--windows W`, first a run of its
own resolved W simulated s at a time, printing its steps and evaluations per window), then,
from that state:

1. the spectrum of the full finite-difference Jacobian of the controlled states (numpy on the
   kernel's right-hand side): its largest eigenvalues and the states that carry them;
2. the ring states' oscillation in frequency bands against their absolute tolerance (is a fast
   oscillation that the error control must follow there, and how large is it?);
3. ROS34PW2 (the coefficients of solve/rosw.py) in numpy with W = I/(hγ) − J for J over a
   chosen set of columns (the shipped ring velocities, the rings' positions too, each
   bearing's 14 states, the rotor's and the rings' states, all 40 controlled states), at the
   shipped tolerances and looser ones: accepted and rejected steps, the mean step,
   right-hand-side evaluations per simulated ms, all of them and those of the steps alone
   (finite differences of the bearing blocks pair the two bearings in one evaluation, as
   rosw.py does) and the states whose scaled errors dominate the error norm; then, at the
   shipped tolerances, the order-4 RODAS4 with the whole Jacobian fresh at every step (a
   Rosenbrock method needs the exact one): does a higher order lengthen the step enough?
4. whether the error estimate is honest there: the embedded estimate against the step's local
   error from Richardson extrapolation;
5. what the choice of W does to the step's true local error: the embedded estimate and the
   Richardson local error (both in the error norm) of one step of 2, 4 and 8 µs from states
   1 µs apart, with the shipped block and with the rotor's and rings' columns, fresh.

One evaluation of the right-hand side costs ≈ 1.4 µs of CPU there: 10 simulated s per CPU s
allows ≈ 50 evaluations per simulated ms, all overheads included.
"""

from __future__ import annotations

import argparse

import numpy as np

from rotordrop.scenario import load_scenario
from rotordrop.solve import layout as L
from rotordrop.solve import rosw as R
from rotordrop.solve.integrate import OutputTimes, _Run, integrate
from rotordrop.solve.kernel import EMPTY, evaluate
from rotordrop.solve.model import build_model

PRESET = "Pang2023-spindown"
NC = L.N_CONTROLLED
ROTOR = ["X", "Y", "Z", "THX", "THY", "PHI", "VX", "VY", "VZ", "WX", "WY", "OMEGA"]
RING = ["XB", "YB", "ZB", "VXB", "VYB", "VZB", "WB", "PSIC", "XH", "YH", "ZH", "VXH", "VYH", "VZH"]
NAMES = ROTOR + [f"{n}_{b}" for b in L.BEARING_NAMES for n in RING]
RING_STATES = [L.XB, L.YB, L.ZB, L.VXB, L.VYB, L.VZB, L.WB]
ROTOR_STATES = [L.X, L.Y, L.Z, L.THX, L.THY, L.VX, L.VY, L.VZ, L.WX, L.WY, L.OMEGA]
BLOCKS = {  # columns of J per bearing (paired: both bearings in one evaluation), the rotor's
    # columns with them (rotor columns, per-bearing columns), or all
    "ring velocities (shipped)": [L.VXB, L.VYB, L.VZB, L.WB],
    "ring positions + velocities": RING_STATES,
    "bearing (ring + housing)": list(range(L.NSB)),
    "rotor + rings (18 evals)": (ROTOR_STATES, RING_STATES),
    "full (40 states)": None,
}
LOOSE = {"solver.slip_atol": "3e-4 m/s", "solver.atol": 1e-7}


def _rhs(model, t, y, count):
    count[0] += 1
    out = np.empty(y.size)
    evaluate(t, y, model.p, out, EMPTY)
    return out


def _jacobian(model, t, y, f0, per_bearing, count):
    """Forward-difference J (n × n): all controlled columns (None), the bearing blocks only (a
    list of a bearing's states), or (rotor states, a bearing's states): the rotor's columns
    whole and the bearing blocks' columns on the rotor's and their own bearing's rows."""
    n = y.size
    jac = np.zeros((n, n))
    if per_bearing is None:
        rotor, per_bearing = range(NC), []
    elif isinstance(per_bearing, tuple):
        rotor, per_bearing = per_bearing
    else:
        rotor = []
    # a paired column's rows: its own bearing's (the bearings do not act on each other) and,
    # with the rotor's columns in J, the rotor's
    first = 0 if rotor else L.S0
    cols = [(j,) for j in rotor]
    cols += [tuple(L.sb(b) + k for b in range(L.N_BEARINGS)) for k in per_bearing]
    for group in cols:
        yp = y.copy()
        steps = [1e-7 * max(abs(y[j]), 1e3 * model.atol[j]) for j in group]
        for j, d in zip(group, steps):
            yp[j] += d
        df = _rhs(model, t, yp, count) - f0
        for j, d in zip(group, steps):
            if j in rotor:
                jac[:, j] = df / d
            else:
                rows = np.r_[first : L.S0, L.sb((j - L.S0) // L.NSB) + np.arange(L.NSB)]
                jac[rows, j] = df[rows] / d
    return jac


def _tableau(gamma, alpha, a, c, m, e, order):
    """A Rosenbrock method in the transformed form of solve/rosw.py: γ, the stages' times, the
    strictly lower a_ij and c_ij (rows), the solution's m_i and the error's e_i, and the order of
    the error estimate (the step-size exponent is 1/(order + 1))."""
    return {"gamma": gamma, "alpha": alpha, "a": a, "c": c, "m": m, "e": e, "order": order}


#: RODAS4 (Hairer & Wanner 1996, rodas.f): order 4, embedded order 3, 6 stages, L-stable,
#: stiffly accurate; a Rosenbrock method, not a W-method: it keeps its order only with the
#: exact Jacobian
# fmt: off
_R4A = (1.544, 0.9466785280815826, 0.2557011698983284, 3.314825187068521, 2.896124015972201,
        0.9986419139977817, 1.221224509226641, 6.019134481288629, 12.53708332932087,
        -0.687886036105895)
_R4C = (-5.6688, -2.430093356833875, -0.2063599157091915, -0.1073529058151375,
        -9.594562251023355, -20.47028614809616, 7.496443313967647, -10.24680431464352,
        -33.99990352819905, 11.7089089320616, 8.083246795921522, -7.981132988064893,
        -31.52159432874371, 16.31930543123136, -6.058818238834054)
# fmt: on
METHODS = {
    "ROS34PW2": _tableau(
        R.GAMMA,
        (0.0, R.ALPHA2, R.ALPHA3, R.ALPHA4),
        ((R.A21,), (R.A31, R.A32), (R.A41, R.A42, R.A43)),
        ((R.C21,), (R.C31, R.C32), (R.C41, R.C42, R.C43)),
        (R.M1, R.M2, R.M3, R.M4),
        (R.E1, R.E2, R.E3, R.E4),
        2,
    ),
    "RODAS4": _tableau(
        0.25,
        (0.0, 0.386, 0.21, 0.63, 1.0, 1.0),
        (_R4A[:1], _R4A[1:3], _R4A[3:6], _R4A[6:10], (*_R4A[6:10], 1.0)),
        (_R4C[:1], _R4C[1:3], _R4C[3:6], _R4C[6:10], _R4C[10:15]),
        (*_R4A[6:10], 1.0, 1.0),
        (0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        3,
    ),
}


def _step(model, t, y, f0, h, jac, count, method="ROS34PW2"):
    """One step of `method` on the kernel's right-hand side: (y_new, error estimate)."""
    return rosenbrock_step(lambda ts, ys: _rhs(model, ts, ys, count), t, y, f0, h, jac, method)


def rosenbrock_step(f, t, y, f0, h, jac, method="ROS34PW2"):
    """One step of `method` (METHODS) on y' = f(t, y) with W = I/(hγ) − jac and f0 = f(t, y):
    (y_new, error estimate)."""
    tab = METHODS[method]
    winv = np.linalg.inv(np.eye(y.size) / (h * tab["gamma"]) - jac)
    u = [winv @ f0]
    for alpha, a, c in zip(tab["alpha"][1:], tab["a"], tab["c"]):
        rhs = f(t + alpha * h, _combine(y, a, u)) + _combine(0.0, c, u) / h
        u.append(winv @ rhs)
    return _combine(y, tab["m"], u), _combine(0.0, tab["e"], u)


def _combine(start, weights, vectors):
    """start + Σ w_i v_i, summed left to right."""
    for w, v in zip(weights, vectors):
        start = start + w * v
    return start


def run_w(model, t, y, span, per_bearing, every, method="ROS34PW2"):
    """Integrate `span` s with `method`; J refreshed every `every` accepted steps and after a
    rejection."""
    count, jac_count = [0], [0]
    t0, h, age, accepted, rejected = t, 5e-6, 0, 0, 0
    share = np.zeros(NC)
    f0 = _rhs(model, t, y, count)
    jac = _jacobian(model, t, y, f0, per_bearing, jac_count)
    max_step = model.scenario.solver.max_step
    while t < t0 + span:
        h = min(h, max_step)
        y_new, err = _step(model, t, y, f0, h, jac, count, method)
        scale = model.atol[:NC] + model.rtol[:NC] * np.maximum(abs(y[:NC]), abs(y_new[:NC]))
        e2 = (err[:NC] / scale) ** 2
        norm = np.sqrt(e2.mean()) if np.all(np.isfinite(y_new)) else np.inf
        if norm <= 1.0:
            t, y, f0 = t + h, y_new, _rhs(model, t + h, y_new, count)
            accepted, age = accepted + 1, age + 1
            share += e2 / max(e2.sum(), 1e-300)
        else:
            rejected += 1
        if norm > 1.0 or age >= every:
            if age > 0:
                jac, age = _jacobian(model, t, y, f0, per_bearing, jac_count), 0
        exponent = -1 / (METHODS[method]["order"] + 1)
        h *= (
            0.1 if not np.isfinite(norm) else min(5.0, max(0.2, 0.9 * max(norm, 1e-10) ** exponent))
        )
    top = np.argsort(-share)[:3]
    dominant = ", ".join(f"{NAMES[i]} {share[i] / accepted:.2f}" for i in top)
    per_ms = np.array([count[0] + jac_count[0], count[0]]) / (t - t0) / 1e3
    return accepted, rejected, (t - t0) / accepted, per_ms, dominant


def spectrum(model, t, y, top=12):
    jac = _jacobian(model, t, y, _rhs(model, t, y, [0]), None, [0])[:NC, :NC]
    lam, vec = np.linalg.eig(jac)
    print(
        f"\n1. largest eigenvalues of the full FD Jacobian at t = {t:.4f} s (40 controlled states)"
    )
    print(f"{'|λ| 1/s':>10} {'Re λ':>11} {'f Hz':>9}  states (|eigenvector| in tolerance units)")
    for i in np.argsort(-abs(lam))[:top]:
        if lam[i].imag < 0:
            continue
        v = abs(vec[:, i]) / model.atol[:NC]
        states = " ".join(f"{NAMES[j]}({v[j] / v.max():.2f})" for j in np.argsort(-v)[:3])
        print(f"{abs(lam[i]):10.3g} {lam[i].real:11.3g} {lam[i].imag / 2 / np.pi:9.0f}  {states}")


def oscillation(preset, t, span=0.02, rate=200e3):
    """Band rms of the lower ring's states over `span` s from t (compiled rosw, dense output)."""
    m = build_model(load_scenario(preset, {"drop.duration": t + span, "solver.output_rate": rate}))
    kept = []
    integrate(m, sink=lambda ts, ys: kept.append((ts[ts >= t], ys[ts >= t])))
    ts, ys = (np.concatenate(c) for c in zip(*kept))
    window = np.hanning(ts.size)
    freq = np.fft.rfftfreq(ts.size, 1.0 / rate)
    bands = [(0, 500), (500, 3000), (3000, 12000), (12000, rate / 2)]
    print(
        f"\n2. oscillation of the lower ring over {span} s from t = {t:.2f} s: rms per band (× atol)"
    )
    print(
        f"{'state':<6} {'atol':>8} "
        + " ".join(f"{f'{a / 1e3:g}-{b / 1e3:g} kHz':>19}" for a, b in bands)
    )
    s = L.sb(1)
    for name, i in (("WB", s + L.WB), ("VXB", s + L.VXB), ("XB", s + L.XB), ("VXH", s + L.VXH)):
        g = ys[:, i] - np.polyval(np.polyfit(ts - ts[0], ys[:, i], 3), ts - ts[0])
        power = 2 * abs(np.fft.rfft(g * window)) ** 2 / (ts.size**2 * np.mean(window**2))
        rms = [np.sqrt(power[(freq >= a) & (freq < b)].sum()) for a, b in bands]
        print(
            f"{name:<6} {m.atol[i]:8.2g} "
            + " ".join(f"{r:10.2g} ({r / m.atol[i]:5.0f}×)" for r in rms)
        )


def estimate_check(model, t, y, checks=100):
    """The embedded error estimate against the local error of the order-3 step (Richardson:
    one step of h against two of h/2, ×8/7), both in the error norm, along the shipped block's
    accepted steps (J fresh for each check)."""
    block, count = BLOCKS["ring velocities (shipped)"], [0]
    ratios, h = [], 5e-6
    for _ in range(checks):
        norm, true, y_h, _ = _local_error(model, t, y, h, block, count)
        if norm > 1.0:
            h *= 0.5
            continue
        ratios.append(norm / true)
        t, y = t + h, y_h
        h *= min(5.0, max(0.2, 0.9 * max(norm, 1e-10) ** (-1 / 3)))
    q = np.percentile(ratios, [10, 50, 90])
    print(
        f"\n4. embedded error estimate / local error of the step, shipped tolerances and block, "
        f"{len(ratios)} steps: median {q[1]:.2f} (10-90 %: {q[0]:.2f}-{q[2]:.2f})"
    )


def _local_error(model, t, y, h, block, count):
    """One step of h from (t, y) with J over `block`, fresh: (embedded estimate, its local error
    from Richardson extrapolation, one step of h against two of h/2, ×8/7; both in the error
    norm), the step's y and its J."""
    f0 = _rhs(model, t, y, count)
    jac = _jacobian(model, t, y, f0, block, count)
    y_h, err = _step(model, t, y, f0, h, jac, count)
    y_half, _ = _step(model, t, y, f0, h / 2, jac, count)
    f_half = _rhs(model, t + h / 2, y_half, count)
    jac_half = _jacobian(model, t + h / 2, y_half, f_half, block, count)
    y_two, _ = _step(model, t + h / 2, y_half, f_half, h / 2, jac_half, count)
    scale = model.atol[:NC] + model.rtol[:NC] * np.maximum(abs(y[:NC]), abs(y_h[:NC]))
    norm = np.sqrt(np.mean((err[:NC] / scale) ** 2))
    true = np.sqrt(np.mean(((y_h - y_two)[:NC] * 8 / 7 / scale) ** 2))
    return norm, true, y_h, jac


def error_by_w(model, t, y, states=30, steps=(2e-6, 4e-6, 8e-6)):
    """Medians of `_local_error` over `states` states 1 µs apart, per W and step."""
    print(f"\n5. one step's error by W: medians over {states} states 1 µs apart from t = {t:.3f} s")
    print(f"{'W columns':<28} {'h µs':>5} {'estimate':>9} {'local error':>11}  (× tolerance)")
    for name in ("ring velocities (shipped)", "rotor + rings (18 evals)"):
        for h in steps:
            count, tt, yy, rows = [0], t, y.copy(), []
            for _ in range(states):
                norm, true, _, jac = _local_error(model, tt, yy, h, BLOCKS[name], count)
                rows.append((norm, true))
                f0 = _rhs(model, tt, yy, count)
                yy, tt = _step(model, tt, yy, f0, 1e-6, jac, count)[0], tt + 1e-6
            est, true = np.median(rows, axis=0)
            print(f"{name:<28} {h * 1e6:5.0f} {est:9.3g} {true:11.3g}")


def windows(model, window):
    """The shipped run to the model's duration, its steps and evaluations per `window` s."""
    run = _Run(model, OutputTimes(model.scenario.drop.duration, 1e3), "rosw")
    print(f"0. the shipped run per {window * 1e3:g} ms: accepted, rejected, evaluations, mean step")
    before, k = run.stats.copy(), 1
    while not run.finished:
        run.resolve(min(k * window, run.t_end))
        nfev, acc, rej = run.stats - before
        before, k = run.stats.copy(), k + 1
        print(
            f"  to {run.t:7.4f} s {acc:8d} {rej:7d} {nfev:9d} {window / max(acc, 1) * 1e6:7.2f} µs"
        )
    print(f"  total {run.stats[1]} accepted, {run.stats[2]} rejected, {run.stats[0]} evaluations\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default=PRESET, help="the scenario (a preset or a TOML file)")
    ap.add_argument("--t0", type=float, default=0.8, help="start of the steady-rub window (s)")
    ap.add_argument("--span", type=float, default=0.01, help="simulated s per W-method run")
    ap.add_argument("--windows", type=float, help="print the run's steps per this many s")
    args = ap.parse_args(argv)
    model = build_model(
        load_scenario(args.preset, {"drop.duration": args.t0, "solver.output_rate": "1 kHz"})
    )
    if args.windows:
        windows(model, args.windows)
    res = integrate(model)
    t, y = float(res.t[-1]), res.y[-1].copy()
    print(
        f"{args.preset} at t = {t:.3f} s: spin {y[L.OMEGA] * 30 / np.pi:.0f} r/min ({res.steps} steps so far)"
    )
    spectrum(model, t, y)
    oscillation(args.preset, t)
    print(f"\n3. ROS34PW2 with W over a set of columns, {args.span} s from t = {t:.3f} s")
    print(
        f"{'tolerances':<9} {'W columns':<28} {'reuse':>5} {'acc':>6} {'rej':>5} {'step µs':>8} "
        f"{'evals/ms':>8} {'(steps)':>8}  dominant states in the error norm (mean share)"
    )
    for tol, overrides in (("shipped", {}), ("loose", LOOSE)):
        m = build_model(load_scenario(args.preset, {"drop.duration": 1.0, **overrides}))
        runs = [
            (block, cols, every, "ROS34PW2")
            for block, cols in BLOCKS.items()
            for every in ((12,) if isinstance(cols, list) else (12, 1))
        ]
        if not overrides:  # the order: RODAS4 needs the exact Jacobian, so all of it, fresh
            runs.append(("RODAS4, full (40 states)", None, 1, "RODAS4"))
        for name, cols, every, method in runs:
            acc, rej, step, evals, dom = run_w(m, t, y.copy(), args.span, cols, every, method)
            print(
                f"{tol:<9} {name:<28} {every:5d} {acc:6d} {rej:5d} {step * 1e6:8.2f} "
                f"{evals[0]:8.0f} {evals[1]:8.0f}  {dom}"
            )
    print(f"(loose: {LOOSE})")
    estimate_check(model, t, y.copy())
    error_by_w(model, t, y.copy())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
