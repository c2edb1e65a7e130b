"""Quasi-static Jones–Harris ball set (docs/model.md §8, docs/bearings.md §1): rigid rings, no ball inertia, one
Hertz term per ball. A compiled scalar kernel; no Python objects inside.

A deep-groove set is one loop over its balls. An angular-contact set, whose balls each take
two square roots and three divisions, runs in three passes so that the middle one compiles to
SIMD instructions: the ball azimuths by rotation; each row's per-ball terms, with no branch
and no dependence between balls (unloaded balls masked); then the sums in ball order (ball j,
then its rows), the single loop's order. Its results are bit-identical to that loop's
(tests/test_ballset.py keeps it as the reference), in about 0.75 of its time (docs/solver.md §3).
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: rows of the angular set's work array: the azimuths' cosine and sine, then per row
#: (ROW_TERMS rows from 2 + row · ROW_TERMS) each ball's Q, V, P_damp, P_kin, force x, y, z
#: and loaded mask
COS, SIN = 0, 1
Q_, V_, PD_, PK_, FX_, FY_, FZ_, LOADED = range(8)
ROW_TERMS = 8

#: a part of a loop over the balls, compiled into it
inlined = numba.njit(cache=True, inline="always")


@inlined
def rotate(cp, sp, c_step, s_step):
    """(cos, sin) of the next ball's azimuth from this one's (two trig calls per bearing, not
    per ball)."""
    return cp * c_step - sp * s_step, sp * c_step + cp * s_step


@inlined
def ball_load(delta, delta_dot, K_n, c_ball):
    """A loaded ball's (Q, K_n δ^1.5): Q = max(K_n δ^1.5 + c δ̇, 0), since a ball cannot pull
    and its damping may not make the load tensile."""
    q_el = K_n * delta * math.sqrt(delta)
    Q = q_el + c_ball * delta_dot
    if Q < 0.0:
        Q = 0.0
    return Q, q_el


@numba.njit(cache=True)
def ball_set_load(
    dx,
    dy,
    dz,
    vx,
    vy,
    vz,
    psi_c,
    psi_dot,
    Z,
    A,
    alpha0,
    K_n,
    c_ball,
    P_d,
    preload,
    two_rows,
    angular,
    q_out,
):
    """Ball forces on the inner ring of one bearing (one or two rows).

    Inputs (SI):
      dx, dy, dz [m], vx, vy, vz [m/s]: inner-ring displacement relative to the outer ring and
        its rate (z up).
      psi_c [rad], psi_dot [rad/s]: ball-train angle and rate; ball j sits at
        ψ_j = psi_c + 2πj/Z (both rows at the same azimuths).
      Z: balls per row (int). A = (f_i + f_o − 1) D_w [m]. alpha0: nominal contact angle [rad].
      K_n: combined Hertz constant [N/m^1.5]. c_ball: ball damping [N s/m].
      P_d: radial internal clearance [m] (deep groove only).
      preload: axial compression per row [m], added to A1 (angular contact only).
      two_rows: 0 single row, 1 face-to-face pair of identical rows.
      angular: 1 angular-contact (variable contact angle, axial force), 0 deep-groove radial.
      q_out: float64 array; if non-empty, receives Q_j [N] at index row*Z + j.

    Row sign s: row 0 has s = −1 (loaded when the inner ring moves down), row 1 s = +1.

    Returns (fx, fy, fz [N], V [J], P_damp [W], P_kin [W], P_rows [N], q_max [N]):
      force on the inner ring Σ −Q_j (cos α_j cos ψ_j, cos α_j sin ψ_j, s sin α_j);
      V = Σ K_n δ_j^2.5/2.5 (elastic potential);
      P_damp = Σ (Q_j − K_n δ_j^1.5) δ̇_j (power dissipated by the ball damping, ≥ 0);
      P_kin = ∂V/∂ψ_c · psi_dot (power the kinematic ball-train state puts into V);
      P_rows = Σ over rows of |row resultant force| (for the friction torque);
      q_max = largest Q_j.
    """
    n_rows = 2 if two_rows != 0 else 1
    if angular != 0:
        return angular_set(
            dx,
            dy,
            dz,
            vx,
            vy,
            vz,
            psi_c,
            psi_dot,
            Z,
            A,
            alpha0,
            K_n,
            c_ball,
            preload,
            n_rows,
            q_out,
        )
    return radial_set(dx, dy, vx, vy, psi_c, psi_dot, Z, K_n, c_ball, P_d, n_rows, q_out)


@numba.njit(cache=True)
def radial_set(dx, dy, vx, vy, psi_c, psi_dot, Z, K_n, c_ball, P_d, n_rows, q_out):
    """ball_set_load of a deep-groove set: radial contact beyond half the radial clearance
    (both rows alike, the force has no z component)."""
    store = q_out.shape[0] > 0
    V = P_damp = P_kin = q_max = 0.0
    rx0 = ry0 = rx1 = ry1 = 0.0  # row resultants
    step = 2.0 * math.pi / Z
    c_step, s_step = math.cos(step), math.sin(step)
    cp, sp = math.cos(psi_c), math.sin(psi_c)
    for j in range(Z):
        if j > 0:
            cp, sp = rotate(cp, sp, c_step, s_step)
        delta = dx * cp + dy * sp - 0.5 * P_d
        for row in range(n_rows):
            if delta <= 0.0:
                if store:
                    q_out[row * Z + j] = 0.0
                continue
            delta_dot = vx * cp + vy * sp
            Q, q_el = ball_load(delta, delta_dot, K_n, c_ball)
            V += q_el * delta / 2.5
            P_damp += (Q - q_el) * delta_dot
            P_kin += q_el * (-dx * sp + dy * cp) * psi_dot
            if row == 0:
                rx0 += -Q * cp
                ry0 += -Q * sp
            else:
                rx1 += -Q * cp
                ry1 += -Q * sp
            q_max = max(q_max, Q)
            if store:
                q_out[row * Z + j] = Q
    p_rows = math.sqrt(rx0 * rx0 + ry0 * ry0) + math.sqrt(rx1 * rx1 + ry1 * ry1)
    return rx0 + rx1, ry0 + ry1, 0.0, V, P_damp, P_kin, p_rows, q_max


@numba.njit(cache=True, error_model="numpy")
def angular_set(
    dx, dy, dz, vx, vy, vz, psi_c, psi_dot, Z, A, alpha0, K_n, c_ball, preload, n_rows, q_out
):
    """ball_set_load of an angular-contact set: the contact angle α_j from the groove
    centres' distance. The error model without division checks lets its middle loop
    vectorise (module docstring)."""
    w = np.empty((2 + n_rows * ROW_TERMS, Z))
    step = 2.0 * math.pi / Z
    c_step, s_step = math.cos(step), math.sin(step)
    cp, sp = math.cos(psi_c), math.sin(psi_c)
    for j in range(Z):
        if j > 0:
            cp, sp = rotate(cp, sp, c_step, s_step)
        w[COS, j] = cp
        w[SIN, j] = sp
    sin0, cos0 = math.sin(alpha0), math.cos(alpha0)
    for row in range(n_rows):
        s = -1.0 if row == 0 else 1.0
        b = 2 + row * ROW_TERMS
        a_ax = s * dz + preload
        A1 = A * sin0 + a_ax
        for j in range(Z):
            cp = w[COS, j]
            sp = w[SIN, j]
            d_r = dx * cp + dy * sp
            # δ = dist − A without the cancellation of two nearly equal lengths (µm against
            # A ≈ 0.4 mm): dist² − A² = 2A(a sin α0 + δ_r cos α0) + a² + δ_r², whose sign is
            # δ's
            excess = 2.0 * A * (a_ax * sin0 + d_r * cos0) + a_ax * a_ax + d_r * d_r
            A2 = A * cos0 + d_r
            # > 0 wherever the ball is loaded; the floor only keeps the masked lanes finite
            dist = max(math.sqrt(A1 * A1 + A2 * A2), 1e-300)
            delta = excess / (dist + A)
            loaded = excess > 0.0 and delta > 0.0
            sin_a = A1 / dist
            cos_a = A2 / dist
            # rate of the ring-to-ring groove-centre distance from the ring velocity
            delta_dot = sin_a * s * vz + cos_a * (vx * cp + vy * sp)
            Q, q_el = ball_load(delta if loaded else 0.0, delta_dot, K_n, c_ball)
            if not loaded:
                Q = 0.0
            w[b + Q_, j] = Q
            w[b + V_, j] = q_el * delta / 2.5
            w[b + PD_, j] = (Q - q_el) * delta_dot
            w[b + PK_, j] = q_el * (cos_a * (-dx * sp + dy * cp)) * psi_dot
            w[b + FX_, j] = -Q * cos_a * cp
            w[b + FY_, j] = -Q * cos_a * sp
            w[b + FZ_, j] = -Q * s * sin_a
            w[b + LOADED, j] = 1.0 if loaded else 0.0
    return angular_sums(w, Z, n_rows, q_out)


@numba.njit(cache=True)
def angular_sums(w, Z, n_rows, q_out):
    """angular_set's per-ball terms summed in ball order (ball j, then its rows); Q_j into
    q_out if it is non-empty."""
    store = q_out.shape[0] > 0
    V = P_damp = P_kin = q_max = 0.0
    rx0 = ry0 = rz0 = rx1 = ry1 = rz1 = 0.0  # row resultants
    for j in range(Z):
        for row in range(n_rows):
            b = 2 + row * ROW_TERMS
            Q = w[b + Q_, j]
            if store:
                q_out[row * Z + j] = Q
            if w[b + LOADED, j] == 0.0:
                continue
            V += w[b + V_, j]
            P_damp += w[b + PD_, j]
            P_kin += w[b + PK_, j]
            if row == 0:
                rx0 += w[b + FX_, j]
                ry0 += w[b + FY_, j]
                rz0 += w[b + FZ_, j]
            else:
                rx1 += w[b + FX_, j]
                ry1 += w[b + FY_, j]
                rz1 += w[b + FZ_, j]
            q_max = max(q_max, Q)
    p_rows = math.sqrt(rx0 * rx0 + ry0 * ry0 + rz0 * rz0) + math.sqrt(
        rx1 * rx1 + ry1 * ry1 + rz1 * rz1
    )
    return rx0 + rx1, ry0 + ry1, rz0 + rz1, V, P_damp, P_kin, p_rows, q_max
