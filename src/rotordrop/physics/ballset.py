"""Quasi-static Jones–Harris ball set (docs/model.md §8, docs/bearings.md §1): rigid rings, no ball inertia, one
Hertz term per ball. A compiled scalar kernel; no Python objects inside.
"""

from __future__ import annotations

import math

import numba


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
    fx = 0.0
    fy = 0.0
    fz = 0.0
    V = 0.0
    P_damp = 0.0
    P_kin = 0.0
    P_rows = 0.0
    q_max = 0.0
    n_rows = 2 if two_rows != 0 else 1
    store = q_out.shape[0] > 0
    sin0 = math.sin(alpha0)
    cos0 = math.cos(alpha0)
    step = 2.0 * math.pi / Z
    # ball azimuths by rotation (two trig calls per bearing, not per ball)
    c_step = math.cos(step)
    s_step = math.sin(step)
    cp = math.cos(psi_c)
    sp = math.sin(psi_c)
    # row resultants (row 0, row 1)
    rx0 = 0.0
    ry0 = 0.0
    rz0 = 0.0
    rx1 = 0.0
    ry1 = 0.0
    rz1 = 0.0
    for j in range(Z):
        if j > 0:
            c_new = cp * c_step - sp * s_step
            sp = sp * c_step + cp * s_step
            cp = c_new
        d_r = dx * cp + dy * sp
        d_r_dot = vx * cp + vy * sp
        d_r_psi = -dx * sp + dy * cp  # ∂δ_r/∂ψ
        for row in range(n_rows):
            s = -1.0 if row == 0 else 1.0
            if angular != 0:
                a_ax = s * dz + preload
                # δ = dist − A without the cancellation of two nearly equal lengths (µm
                # against A ≈ 0.4 mm): dist² − A² = 2A(a sin α0 + δ_r cos α0) + a² + δ_r²,
                # whose sign is δ's (an unloaded ball costs no square root)
                excess = 2.0 * A * (a_ax * sin0 + d_r * cos0) + a_ax * a_ax + d_r * d_r
                delta = 0.0
                if excess > 0.0:
                    A1 = A * sin0 + a_ax
                    A2 = A * cos0 + d_r
                    dist = math.sqrt(A1 * A1 + A2 * A2)
                    delta = excess / (dist + A)
                if delta <= 0.0:
                    if store:
                        q_out[row * Z + j] = 0.0
                    continue
                sin_a = A1 / dist
                cos_a = A2 / dist
                # rate of the ring-to-ring groove-centre distance from the ring velocity
                delta_dot = sin_a * s * vz + cos_a * d_r_dot
                delta_psi = cos_a * d_r_psi
            else:
                delta = d_r - 0.5 * P_d
                if delta <= 0.0:
                    if store:
                        q_out[row * Z + j] = 0.0
                    continue
                sin_a = 0.0
                cos_a = 1.0
                delta_dot = d_r_dot
                delta_psi = d_r_psi
            root = math.sqrt(delta)
            q_el = K_n * delta * root
            Q = q_el + c_ball * delta_dot
            if Q < 0.0:  # a ball cannot pull: damping may not make the load tensile
                Q = 0.0
            V += q_el * delta / 2.5
            P_damp += (Q - q_el) * delta_dot
            P_kin += q_el * delta_psi * psi_dot
            qx = -Q * cos_a * cp
            qy = -Q * cos_a * sp
            qz = -Q * s * sin_a
            if row == 0:
                rx0 += qx
                ry0 += qy
                rz0 += qz
            else:
                rx1 += qx
                ry1 += qy
                rz1 += qz
            if Q > q_max:
                q_max = Q
            if store:
                q_out[row * Z + j] = Q
    fx = rx0 + rx1
    fy = ry0 + ry1
    fz = rz0 + rz1
    P_rows = math.sqrt(rx0 * rx0 + ry0 * ry0 + rz0 * rz0) + math.sqrt(
        rx1 * rx1 + ry1 * ry1 + rz1 * rz1
    )
    return fx, fy, fz, V, P_damp, P_kin, P_rows, q_max
