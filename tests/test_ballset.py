"""Ball-set kernel: compiled = uncompiled = the single loop, force = −∇V, power terms, row signs."""

import math

import numpy as np
import pytest

from rotordrop.bearings.catalogue import get_bearing
from rotordrop.physics.ballset import angular_set, ball_set_load, radial_set

B71 = get_bearing("71913C")
B61 = get_bearing("61809")
EMPTY = np.zeros(0)


def call(
    b,
    d,
    v=(0.0, 0.0, 0.0),
    psi=0.0,
    psi_dot=0.0,
    c_ball=0.0,
    preload=0.0,
    two_rows=0,
    q_out=EMPTY,
    func=ball_set_load,
):
    return func(
        d[0],
        d[1],
        d[2],
        v[0],
        v[1],
        v[2],
        psi,
        psi_dot,
        b.Z,
        b.A,
        b.alpha0,
        b.K_n,
        c_ball,
        b.P_d,
        preload,
        two_rows,
        1 if b.angular else 0,
        q_out,
    )


def test_compiled_and_python_agree():
    rng = np.random.default_rng(1)
    for _ in range(20):
        for b, rows in ((B71, 0), (B71, 1), (B61, 0)):
            d = rng.normal(0, 10e-6, 3)
            v = rng.normal(0, 0.05, 3)
            psi = rng.uniform(0, 2 * math.pi)
            q1 = np.zeros((rows + 1) * b.Z)
            q2 = np.zeros((rows + 1) * b.Z)
            kw = dict(v=v, psi=psi, psi_dot=30.0, c_ball=50.0, preload=3e-6, two_rows=rows)
            r1 = call(b, d, q_out=q1, **kw)
            r2 = call(b, d, q_out=q2, func=uncompiled, **kw)
            np.testing.assert_allclose(r1, r2, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(q1, q2, rtol=1e-12, atol=1e-12)


def uncompiled(*args):
    """ball_set_load with its own set function uncompiled (same arguments)."""
    dx, dy, dz, vx, vy, vz, psi_c, psi_dot, Z, A, alpha0, K_n, c_ball, P_d, preload = args[:15]
    two_rows, angular, q_out = args[15:]
    n_rows = 2 if two_rows else 1
    if angular:
        return angular_set.py_func(*args[:13], preload, n_rows, q_out)
    return radial_set.py_func(dx, dy, vx, vy, psi_c, psi_dot, Z, K_n, c_ball, P_d, n_rows, q_out)


def single_loop(*args):
    """The ball set as one plain loop over balls and rows (docs/model.md §8): the reference
    whose sums the compiled passes must reproduce bit for bit."""
    dx, dy, dz, vx, vy, vz, psi_c, psi_dot, Z, A, alpha0, K_n, c_ball, P_d, preload = args[:15]
    two_rows, angular, q_out = args[15:]
    f = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]  # row resultants
    V = P_damp = P_kin = q_max = 0.0
    c_step, s_step = math.cos(2.0 * math.pi / Z), math.sin(2.0 * math.pi / Z)
    cp, sp = math.cos(psi_c), math.sin(psi_c)
    for j in range(Z):
        if j > 0:
            cp, sp = cp * c_step - sp * s_step, sp * c_step + cp * s_step
        d_r = dx * cp + dy * sp
        for row in range(2 if two_rows else 1):
            s = -1.0 if row == 0 else 1.0
            if angular:
                a_ax = s * dz + preload
                A1 = A * math.sin(alpha0) + a_ax
                A2 = A * math.cos(alpha0) + d_r
                excess = 2.0 * A * (a_ax * math.sin(alpha0) + d_r * math.cos(alpha0))
                excess += a_ax * a_ax
                excess += d_r * d_r
                dist = math.sqrt(A1 * A1 + A2 * A2)
                delta = excess / (dist + A) if excess > 0.0 else 0.0
                sin_a, cos_a = A1 / dist, A2 / dist
            else:
                delta, sin_a, cos_a = d_r - 0.5 * P_d, 0.0, 1.0
            if delta <= 0.0:
                if q_out.size:
                    q_out[row * Z + j] = 0.0
                continue
            delta_dot = sin_a * s * vz + cos_a * (vx * cp + vy * sp)
            q_el = K_n * delta * math.sqrt(delta)
            Q = max(q_el + c_ball * delta_dot, 0.0)
            V += q_el * delta / 2.5
            P_damp += (Q - q_el) * delta_dot
            P_kin += q_el * (cos_a * (-dx * sp + dy * cp)) * psi_dot
            for k, term in enumerate((-Q * cos_a * cp, -Q * cos_a * sp, -Q * s * sin_a)):
                f[row][k] += term
            q_max = max(q_max, Q)
            if q_out.size:
                q_out[row * Z + j] = Q
    rows = [math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) for r in f]
    return (
        f[0][0] + f[1][0],
        f[0][1] + f[1][1],
        f[0][2] + f[1][2],
        V,
        P_damp,
        P_kin,
        rows[0] + rows[1],
        q_max,
    )


def test_passes_are_the_single_loop_bit_for_bit():
    """The compiled passes (SIMD middle pass, sums in ball order) give exactly the single
    loop's floats: partly loaded sets, clipped damping, both rows, both kinds."""
    rng = np.random.default_rng(7)
    partly_loaded = 0
    for _ in range(40):
        for b, rows in ((B71, 0), (B71, 1), (B61, 0), (B61, 1)):
            d = rng.normal(0, 15e-6, 3)
            v = rng.normal(0, 0.3, 3)
            kw = dict(
                v=v,
                psi=rng.uniform(0, 2 * math.pi),
                psi_dot=50.0,
                c_ball=2e3,
                preload=rng.uniform(-5e-6, 5e-6),
                two_rows=rows,
            )
            q1 = np.full((rows + 1) * b.Z, -1.0)
            q2 = np.full((rows + 1) * b.Z, -1.0)
            r1 = call(b, d, q_out=q1, **kw)
            r2 = call(b, d, q_out=q2, func=single_loop, **kw)
            assert r1 == r2
            assert np.array_equal(q1, q2)
            partly_loaded += 0 < np.count_nonzero(q1) < q1.size
    assert partly_loaded > 100  # of 160: the masks are exercised


def test_unloaded_ring():
    assert call(B71, (0.0, 0.0, 0.0)) == (0.0,) * 8
    # deep groove: free inside half the clearance
    r = call(B61, (0.4 * B61.P_d, 0.0, 0.0))
    assert r[0] == 0.0 and r[7] == 0.0


@pytest.mark.parametrize("b, rows", [(B71, 0), (B71, 1), (B61, 0)])
def test_force_is_minus_gradient_of_potential(b, rows):
    d = np.array([12e-6, -5e-6, -9e-6])
    h = 1e-10
    f = np.array(call(b, d, preload=4e-6, two_rows=rows)[:3])
    grad = np.zeros(3)
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        grad[k] = (
            call(b, d + e, preload=4e-6, two_rows=rows)[3]
            - call(b, d - e, preload=4e-6, two_rows=rows)[3]
        ) / (2 * h)
    np.testing.assert_allclose(f, -grad, rtol=1e-5, atol=1e-6 * np.abs(f).max())


@pytest.mark.parametrize("b", [B71, B61])
def test_kinematic_power_is_dV_dpsi(b):
    d = (15e-6, 4e-6, -6e-6)
    psi, h, psi_dot = 0.3, 1e-7, 42.0
    P_kin = call(b, d, psi=psi, psi_dot=psi_dot)[5]
    dV = (call(b, d, psi=psi + h)[3] - call(b, d, psi=psi - h)[3]) / (2 * h)
    assert P_kin == pytest.approx(dV * psi_dot, rel=1e-5)
    assert abs(P_kin) > 0


def test_damping_power():
    d = np.array([10e-6, 3e-6, -12e-6])
    v = np.array([1e-3, -2e-3, 5e-4])  # slow: no clipping
    c = 100.0
    r_el = call(B71, d, v=v)
    r = call(B71, d, v=v, c_ball=c)
    f_damp = np.array(r[:3]) - np.array(r_el[:3])
    assert r[4] > 0.0
    # the damping forces on the ring absorb exactly the booked power
    assert r[4] == pytest.approx(-float(f_damp @ v), rel=1e-9)
    assert r_el[4] == 0.0
    # fast separation: loads clipped at zero, power still non-negative
    r_fast = call(B71, d, v=-100 * v / np.abs(v).max(), c_ball=1e4)
    assert r_fast[4] >= 0.0
    assert r_fast[7] >= 0.0


def test_row_signs_and_pair_symmetry():
    # single row: pushing the ring down loads it and the balls push back up
    r = call(B71, (0.0, 0.0, -10e-6))
    assert r[2] > 0.0 and abs(r[0]) < 1e-9 * r[2]
    assert call(B71, (0.0, 0.0, 10e-6))[2] == 0.0
    # preloaded pair, centred: axial forces cancel, each row pushes with the same magnitude
    q = np.zeros(2 * B71.Z)
    r = call(B71, (0.0, 0.0, 0.0), preload=5e-6, two_rows=1, q_out=q)
    assert abs(r[2]) < 1e-9 * r[6]
    np.testing.assert_allclose(q[: B71.Z], q[B71.Z :], rtol=1e-12)
    single = call(B71, (0.0, 0.0, -5e-6))
    assert r[6] == pytest.approx(2 * single[2], rel=1e-12)
    # moving up loads row 1, which pushes down
    assert call(B71, (0.0, 0.0, 10e-6), two_rows=1)[2] < 0.0


def test_radial_load_and_outputs():
    q = np.zeros(B61.Z)
    d = (B61.P_d / 2 + 10e-6, 0.0, 0.0)
    fx, fy, fz, V, Pd, Pk, Prow, qmax = call(B61, d, q_out=q)
    assert fx < 0.0 and abs(fy) < 1e-9 * abs(fx) and fz == 0.0
    assert qmax == q.max() == pytest.approx(B61.K_n * (10e-6) ** 1.5)
    assert Prow == pytest.approx(abs(fx))
    assert V == pytest.approx(
        np.sum(
            B61.K_n
            * np.maximum(d[0] * np.cos(2 * np.pi * np.arange(B61.Z) / B61.Z) - B61.P_d / 2, 0)
            ** 2.5
            / 2.5
        )
    )
