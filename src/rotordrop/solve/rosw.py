"""A compiled Rosenbrock-W step (ROS34PW2) that treats only the stiff ring velocities implicitly.

Why: measured Jacobians of drops in rubbing contact have their large eigenvalues (down to
−9e6 s⁻¹) in the inner rings' velocity states (ẋ_b, ẏ_b, ż_b, ω_b): the friction law's steep
stiction slope and the contact damping acting on a ring of 0.02–0.2 kg. Every other mode is
slower than ~6e4 s⁻¹. A W-method keeps its order for *any* matrix W, so this one uses the
finite-difference Jacobian of each inner ring's velocity block (ẋ_b, ẏ_b, ż_b, ω_b: 4 × 4 per
bearing, both bearings from the same 4 extra evaluations, since the rings do not act on each
other directly), zero elsewhere, and keeps it for `jac_every` steps: implicit where it must
be, explicit where it can be. (Adding the ring positions to the block gave the same step
count and accuracy at a higher cost per step; in a spin-down's steady rub no wider block, up
to the full Jacobian, pays either: the step is set by accuracy there, docs/coastdown.md,
"What sets the step in the steady rub". In the default drop's growing whirl a W with the
rotor's and the rings' states lengthens the step 3–3.6×, but only fresh at every step, where
its 18 finite-difference evaluations cost more than that saves; and the order-4 RODAS4 with
the whole Jacobian needs as many evaluations per simulated ms as ROS34PW2 with it, or more:
docs/solver.md §3, "What sets the default drop's step".)

ROS34PW2 (Rang & Angermann 2005): 4 stages, order 3, embedded order 2, L-stable, stiffly
accurate; here in the transformed form of Hairer & Wanner (no Jacobian–vector products):
  (I/(hγ) − J) U_i = f(t + α_i h, y + Σ_j a_ij U_j) + Σ_j (c_ij / h) U_j,
  y₁ = y + Σ m_i U_i,  error = Σ e_i U_i.
Output samples come from the cubic Hermite interpolant of (y, f) at both ends of a step. The
step runs in the shared loop of stepping.py (step control, acceptance, output samples).
"""

import numba
import numpy as np

from .kernel import energy_audit, evaluate
from .layout import N_BEARINGS, NSB, S0, VXB, VYB, VZB, WB
from .stepping import step_loop

GAMMA = 0.43586652150845900
ALPHA2, ALPHA3, ALPHA4 = 0.87173304301691801, 0.73157995778885238, 1.0
A21 = 2.0
A31, A32 = 1.4192173174557652, -0.25923221167296978
A41, A42, A43 = 4.1847604823191613, -0.28519201735549599, 2.2942803602790423
C21 = -4.5885607205580836
C31, C32 = -4.1847604823191613, 0.28519201735549599
C41, C42, C43 = -6.3681792001283597, -6.7956209444668367, 2.8700986043310550
M1, M2, M3, M4 = 4.1847604823191613, -0.28519201735549599, 2.2942803602790423, 1.0
E1, E2, E3, E4 = 0.27774994764796860, -1.4032398951759992, 1.7726301276675510, 0.5

STIFF = np.array([VXB, VYB, VZB, WB])
STIFF_SCALE = np.array([1e-2, 1e-2, 1e-2, 1.0])  # typical sizes for FD steps
NS = 4
# the Jacobian's age in the workspace's int array `jac_state`
NEED_JAC, JAC_AGE, JAC_EVERY = 0, 1, 2


@numba.njit(cache=True)
def _stiff_index(b, k):
    return S0 + b * NSB + STIFF[k]


@numba.njit(cache=True)
def _factor(a, piv):
    """LU with partial pivoting of a small square matrix, in place."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        d = a[k, k]
        if d == 0.0:
            continue
        for i in range(k + 1, n):
            a[i, k] /= d
            f = a[i, k]
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]


@numba.njit(cache=True)
def _lu_solve(a, piv, x):
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
    for i in range(n):
        for j in range(i):
            x[i] -= a[i, j] * x[j]
    for i in range(n - 1, -1, -1):
        for j in range(i + 1, n):
            x[i] -= a[i, j] * x[j]
        x[i] /= a[i, i]


@numba.njit(cache=True)
def _solve_stage(rhs_, u, hg, lu, piv, x):
    """u = (I/(hγ) − J)⁻¹ rhs with J nonzero only on the ring-velocity blocks (x: a block's
    work vector)."""
    n = rhs_.shape[0]
    for i in range(n):
        u[i] = hg * rhs_[i]
    for b in range(N_BEARINGS):
        for k in range(NS):
            x[k] = rhs_[_stiff_index(b, k)]
        _lu_solve(lu[b], piv[b], x)
        for k in range(NS):
            u[_stiff_index(b, k)] = x[k]


@numba.njit(cache=True)
def _refresh_jacobian(t, y, f0, p, jac, yt, ft, none, stats):
    """Finite-difference Jacobian of the ring-velocity blocks (both bearings at once)."""
    n = y.shape[0]
    for k in range(NS):
        for i in range(n):
            yt[i] = y[i]
        dk = np.empty(N_BEARINGS)
        for b in range(N_BEARINGS):
            j = _stiff_index(b, k)
            dk[b] = 1e-7 * max(abs(y[j]), STIFF_SCALE[k])
            yt[j] += dk[b]
        evaluate(t, yt, p, ft, none)
        for b in range(N_BEARINGS):
            for r in range(NS):
                i = _stiff_index(b, r)
                jac[b, r, k] = (ft[i] - f0[i]) / dk[b]
    stats[0] += NS


@numba.njit(cache=True)
def _attempt(ws, t, y, h, p, f0, y_new, f_new, err, stats):
    """y_new from (t, y) with f0 = f(t, y) and the embedded error (f_new is left to `_accept`)."""
    u1, u2, u3, u4, yt, ft, rh, jac, lu, piv, x, jac_state, none = ws
    n = y.shape[0]
    if jac_state[NEED_JAC]:
        _refresh_jacobian(t, y, f0, p, jac, yt, ft, none, stats)
        jac_state[NEED_JAC] = 0
        jac_state[JAC_AGE] = 0
    hg = h * GAMMA
    for b in range(N_BEARINGS):
        for r in range(NS):
            for c in range(NS):
                lu[b, r, c] = -jac[b, r, c]
            lu[b, r, r] += 1.0 / hg
        _factor(lu[b], piv[b])
    # stage 1
    _solve_stage(f0, u1, hg, lu, piv, x)
    # stage 2
    for i in range(n):
        yt[i] = y[i] + A21 * u1[i]
    evaluate(t + ALPHA2 * h, yt, p, ft, none)
    for i in range(n):
        rh[i] = ft[i] + (C21 / h) * u1[i]
    _solve_stage(rh, u2, hg, lu, piv, x)
    # stage 3
    for i in range(n):
        yt[i] = y[i] + A31 * u1[i] + A32 * u2[i]
    evaluate(t + ALPHA3 * h, yt, p, ft, none)
    for i in range(n):
        rh[i] = ft[i] + (C31 * u1[i] + C32 * u2[i]) / h
    _solve_stage(rh, u3, hg, lu, piv, x)
    # stage 4
    for i in range(n):
        yt[i] = y[i] + A41 * u1[i] + A42 * u2[i] + A43 * u3[i]
    evaluate(t + ALPHA4 * h, yt, p, ft, none)
    for i in range(n):
        rh[i] = ft[i] + (C41 * u1[i] + C42 * u2[i] + C43 * u3[i]) / h
    _solve_stage(rh, u4, hg, lu, piv, x)
    stats[0] += 3
    for i in range(n):
        y_new[i] = y[i] + M1 * u1[i] + M2 * u2[i] + M3 * u3[i] + M4 * u4[i]
        err[i] = E1 * u1[i] + E2 * u2[i] + E3 * u3[i] + E4 * u4[i]


@numba.njit(cache=True)
def _accept(ws, t_new, y_new, f_new, p, stats, fresh):
    """f_new = f(t_new, y_new) unless `fresh` (the energy audit left it there); a W-method keeps
    its order with a stale Jacobian: refresh it every `jac_every` steps."""
    jac_state, none = ws[-2], ws[-1]
    if not fresh:
        evaluate(t_new, y_new, p, f_new, none)
        stats[0] += 1
    jac_state[JAC_AGE] += 1
    jac_state[NEED_JAC] = jac_state[JAC_AGE] >= jac_state[JAC_EVERY]


@numba.njit(cache=True)
def _reject(ws):
    """A rejection with a stale Jacobian: refresh it before retrying."""
    jac_state = ws[-2]
    jac_state[NEED_JAC] = jac_state[JAC_AGE] > 0


@numba.njit(cache=True)
def _interpolate(ws, s, h, y, f0, y_new, f_new, out):
    """The cubic Hermite interpolant of (y, f) at both ends of the step, at t + s·h."""
    h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s)
    h10 = s * (1.0 - s) * (1.0 - s)
    h01 = s * s * (3.0 - 2.0 * s)
    h11 = s * s * (s - 1.0)
    for i in range(y.shape[0]):
        out[i] = h00 * y[i] + h10 * h * f0[i] + h01 * y_new[i] + h11 * h * f_new[i]


@numba.njit(cache=True)
def rosw_chunk(args):
    """stepping.step_loop with the Rosenbrock-W step (args: see there): a fresh Jacobian at the
    start, then every `jac_every` accepted steps and after a rejection with a stale one."""
    n = args[1].shape[0]
    jac_state = np.array([1, 0, args[-1]], dtype=np.int64)
    blocks = (N_BEARINGS, NS, NS)
    ws = (
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(blocks),
        np.empty(blocks),
        np.empty((N_BEARINGS, NS), dtype=np.int64),
        np.empty(NS),
        jac_state,
        np.zeros(0),
    )
    return step_loop(_attempt, _accept, _reject, _interpolate, energy_audit, 2, ws, args)
