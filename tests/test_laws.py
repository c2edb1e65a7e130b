"""Physics checks of the scalar contact and friction laws (rotordrop.physics.laws)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotordrop.physics import laws as L

# Impact case of docs/data.md §3.2: 45 kg rotor, 0.2 mm free fall.
M = 45.0
V0 = 0.0626  # m/s, sqrt(2 g 0.2 mm)
K_HERTZ = 3.0e9  # N/m^1.5
N_HERTZ = 1.5

ALL_CONTACT = sorted(L.CONTACT_LAWS.values())
RESTITUTION_LAWS = {
    "hunt_crossley": lambda e: 1.5 * (1.0 - e),
    "lankarani_nikravesh": lambda e: 0.75 * (1.0 - e * e),
    "flores": lambda e: 1.6 * (1.0 - e) / e,
}


def _params(law):
    """(k, n, c, e, v_ref, d_max) typical for the law."""
    if law == L.CONTACT_KELVIN:
        return 1.0e8, 1.0, 2.0e4, 0.8, V0, 1e-4
    if law == L.CONTACT_PALMGREN_LINE:
        return L.palmgren_line_stiffness(3.5e-3), L.PALMGREN_EXPONENT, 7.0e4, 0.8, V0, 1e-4
    return K_HERTZ, N_HERTZ, 7.0e4, 0.8, V0, 1e-4


def single_impact(law, k, n, c=0.0, e=1.0, v_ref=V0, d_max=1e-4, m=M, v0=V0):
    """Mass m hits a rigid wall at v0 (no gravity). Returns dict with exit restitution,
    peak penetration, peak force and contact duration, integrated with DOP853."""
    f = L.contact_force

    def rhs(t, y):
        F, _ = f(law, y[0], y[1], k, n, c, e, v_ref, d_max)
        return [y[1], -F / m]

    def exit_(t, y):
        return y[0]

    exit_.terminal = True
    exit_.direction = -1

    def turn(t, y):
        return y[1]

    turn.direction = -1

    # rough contact time scale from the undamped Hertz estimate
    dm = ((n + 1.0) * m * v0**2 / (2.0 * k)) ** (1.0 / (n + 1.0))
    t_end = 50.0 * dm / v0
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        [0.0, v0],
        method="DOP853",
        rtol=1e-12,
        atol=[1e-12 * dm, 1e-12 * v0],
        events=[exit_, turn],
    )
    assert sol.status == 1, "no rebound found"
    t_exit, y_exit = sol.t_events[0][0], sol.y_events[0][0]
    y_turn = sol.y_events[1][0]
    d_peak = y_turn[0]
    F_peak = max(f(law, yy[0], yy[1], k, n, c, e, v_ref, d_max)[0] for yy in sol.y.T)
    return {
        "e": -y_exit[1] / v0,
        "delta_max": d_peak,
        "F_turn": f(law, d_peak, 0.0, k, n, c, e, v_ref, d_max)[0],
        "F_peak_samples": F_peak,
        "t_contact": t_exit,
    }


# ----------------------------------------------------------------- contact: basics
@pytest.mark.parametrize("law", ALL_CONTACT)
def test_zero_force_without_penetration(law):
    k, n, c, e, v_ref, d_max = _params(law)
    for delta in (0.0, -1e-9, -1e-4, -1.0):
        for dd in (-10.0, -0.1, 0.0, 0.1, 10.0):
            F, Fe = L.contact_force(law, delta, dd, k, n, c, e, v_ref, d_max)
            assert F == 0.0 and Fe == 0.0
            assert L.contact_potential(law, delta, k, n) == 0.0


@pytest.mark.parametrize("law", ALL_CONTACT)
def test_force_non_negative_and_elastic_part(law):
    k, n, c, e, v_ref, d_max = _params(law)
    rng = np.random.default_rng(1)
    for delta, dd in zip(rng.uniform(1e-9, 3e-4, 400), rng.uniform(-2.0, 2.0, 400)):
        F, Fe = L.contact_force(law, delta, dd, k, n, c, e, v_ref, d_max)
        expected_fe = k * delta if law == L.CONTACT_KELVIN else k * delta**n
        assert Fe == pytest.approx(expected_fe, rel=1e-14)
        assert F >= 0.0
        # no damping at rest: the total is the elastic force
        F0, _ = L.contact_force(law, delta, 0.0, k, n, c, e, v_ref, d_max)
        assert F0 == pytest.approx(Fe, rel=1e-14)
        # damping opposes the motion: more force approaching, less separating
        if dd > 0:
            assert F > Fe
        elif dd < 0:
            assert F < Fe


def test_strong_rebound_is_clipped_not_adhesive():
    k, n, c, e, v_ref, d_max = _params(L.CONTACT_HUNT_CROSSLEY)
    for law in ALL_CONTACT:
        F, Fe = L.contact_force(law, 2e-4, -1e3, k, n, c, 0.5, v_ref, d_max)
        assert F == 0.0 and Fe > 0.0


@pytest.mark.parametrize("law", [L.CONTACT_IMPACT, L.CONTACT_PALMGREN_LINE])
def test_impact_damping_step_and_continuity(law):
    k, n, c, e, v_ref, d_max = _params(law)
    dd = 0.5
    # continuous at delta = 0 even when approaching fast (cubic step starts at 0)
    for tiny in (1e-12, 1e-10, 1e-9):
        F, Fe = L.contact_force(law, tiny, dd, k, n, c, e, v_ref, d_max)
        assert F - Fe == pytest.approx(c * dd * (3 * (tiny / d_max) ** 2 - 2 * (tiny / d_max) ** 3), rel=1e-9)
    F, _ = L.contact_force(law, 1e-12, dd, k, n, c, e, v_ref, d_max)
    assert F < 1e-9 * c * dd
    # half the damping at d_max/2, full damping from d_max on
    F, Fe = L.contact_force(law, 0.5 * d_max, dd, k, n, c, e, v_ref, d_max)
    assert F - Fe == pytest.approx(0.5 * c * dd, rel=1e-12)
    for delta in (d_max, 2 * d_max):
        F, Fe = L.contact_force(law, delta, dd, k, n, c, e, v_ref, d_max)
        assert F - Fe == pytest.approx(c * dd, rel=1e-12)


@pytest.mark.parametrize(
    "law",
    [L.CONTACT_HUNT_CROSSLEY, L.CONTACT_LANKARANI_NIKRAVESH, L.CONTACT_FLORES, L.CONTACT_GONTHIER, L.CONTACT_POWER],
)
def test_hysteresis_laws_continuous_at_contact_onset(law):
    k, n, c, e, v_ref, d_max = _params(law)
    if law == L.CONTACT_POWER:
        c = 0.0  # a power law with c > 0 jumps by c*delta_dot at onset, like kelvin
    F, _ = L.contact_force(law, 1e-12, 1.0, k, n, c, e, v_ref, d_max)
    assert F < 1e-6


def test_kelvin_jumps_by_c_delta_dot_at_onset():
    k, n, c, e, v_ref, d_max = _params(L.CONTACT_KELVIN)
    F, Fe = L.contact_force(L.CONTACT_KELVIN, 1e-15, 0.1, k, n, c, e, v_ref, d_max)
    assert F == pytest.approx(c * 0.1, rel=1e-6)


@pytest.mark.parametrize("law", ALL_CONTACT)
def test_potential_is_integral_of_elastic_force(law):
    k, n, *_ = _params(law)
    for delta in (1e-6, 3e-5, 1e-4):
        h = 1e-4 * delta
        dV = (L.contact_potential(law, delta + h, k, n) - L.contact_potential(law, delta - h, k, n)) / (2 * h)
        _, Fe = L.contact_force(law, delta, 0.0, k, n, 0.0, 1.0, V0, 1e-4)
        assert dV == pytest.approx(Fe, rel=1e-7)


@pytest.mark.parametrize("n", [1.0, 1.5, 2.5, L.PALMGREN_EXPONENT, 1.0 + L.PALMGREN_EXPONENT])
def test_power_is_pow_to_rounding(n):
    """laws.power takes the Hertz exponents through a square root: equal to ** within one
    rounding, and exactly ** for every other exponent."""
    delta = np.geomspace(1e-12, 1e-2, 997)
    got = np.array([L.power(d, n) for d in delta])
    want = np.array([float(d) ** n for d in delta])  # libm's pow, as the compiled kernel's
    if n in (1.5, 2.5):
        np.testing.assert_allclose(got, want, rtol=4.5e-16, atol=0.0)
    else:
        np.testing.assert_array_equal(got, want)


def test_unknown_law_raises():
    with pytest.raises(ValueError):
        L.contact_force.py_func(99, 1e-5, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError):
        L.friction_coefficient.py_func(99, 0.1, 0.1, 0.3, 1e-4, 1e-2, 1e-2, 5e-2)


# ----------------------------------------------------------------- palmgren
def test_palmgren_line_stiffness_reproduces_palmgren_formula():
    for l_m in (2e-3, 3.5e-3, 10e-3):
        k = L.palmgren_line_stiffness(l_m)
        for Q in (10.0, 500.0, 5000.0):
            delta_m = (Q / k) ** (1.0 / L.PALMGREN_EXPONENT)
            delta_mm_palmgren = 3.84e-5 * Q**0.9 / (l_m * 1e3) ** 0.8
            assert delta_m * 1e3 == pytest.approx(delta_mm_palmgren, rel=1e-12)
            F, _ = L.contact_force(L.CONTACT_PALMGREN_LINE, delta_m, 0.0, k, L.PALMGREN_EXPONENT, 0.0, 1, V0, 1e-4)
            assert F == pytest.approx(Q, rel=1e-12)


def test_palmgren_3p5mm_vs_seed_k1():
    k = L.palmgren_line_stiffness(3.5e-3)
    assert k == pytest.approx(5.2875e8, rel=1e-4)  # 1.57 x the seed's k1 = 3.378e8
    # the seed's k1 corresponds to l ~ 2.11 mm
    assert L.palmgren_line_stiffness(2.1142e-3) == pytest.approx(3.378e8, rel=1e-4)
    with pytest.raises(ValueError):
        L.palmgren_line_stiffness(0.0)


# ----------------------------------------------------------------- step
def test_step_cubic():
    assert L.step(-1.0, 0.0, 2.0, 1.0, 5.0) == 2.0
    assert L.step(0.0, 0.0, 2.0, 1.0, 5.0) == 2.0
    assert L.step(0.5, 0.0, 2.0, 1.0, 5.0) == pytest.approx(3.5)
    assert L.step(0.25, 0.0, 0.0, 1.0, 1.0) == pytest.approx(0.25**2 * (3 - 0.5))
    assert L.step(1.0, 0.0, 2.0, 1.0, 5.0) == 5.0
    assert L.step(3.0, 0.0, 2.0, 1.0, 5.0) == 5.0
    # C1: zero slope at both ends
    h = 1e-7
    assert (L.step(h, 0.0, 0.0, 1.0, 1.0) - 0.0) / h < 1e-6
    assert (1.0 - L.step(1.0 - h, 0.0, 0.0, 1.0, 1.0)) / h < 1e-6
    assert L.impact_speed(9.80665, 2e-4) == pytest.approx(0.0626, abs=1e-4)
    assert L.impact_speed(9.80665, 0.0) == 0.0


# ----------------------------------------------------------------- restitution
def test_exact_restitution_relation():
    # chi -> 0: e -> 1 - 2 chi/3 (first order), which is what Hunt-Crossley's 1.5 alpha encodes
    for chi in (1e-3, 1e-2):
        assert L.restitution_from_hysteresis(chi) == pytest.approx(1 - 2 * chi / 3, abs=chi**2)
    assert L.restitution_from_hysteresis(0.0) == 1.0


# Accuracy each hysteresis-damping law is known for (derived as approximations):
#   hunt_crossley and lankarani_nikravesh are first order in (1 - e): accurate only near
#   e = 1 (within 0.5 % for e >= 0.95) and they dissipate too little at lower e;
#   flores (8(1-e)/(5e)) is meant for the whole range: within 0.5 % at e = 0.95, 1.5 % at
#   e = 0.8, 6 % at 0.5 (it dissipates slightly too much: e obtained < e target).
ACCURACY = {
    ("hunt_crossley", 0.95): 0.005,
    ("lankarani_nikravesh", 0.95): 0.005,
    ("flores", 0.95): 0.005,
    ("flores", 0.8): 0.015,
    ("flores", 0.5): 0.06,
}


@pytest.mark.parametrize("name", list(RESTITUTION_LAWS))
@pytest.mark.parametrize("e_target", [0.5, 0.8, 0.95])
def test_single_impact_restitution(name, e_target):
    law = L.CONTACT_LAWS[name]
    r = single_impact(law, K_HERTZ, N_HERTZ, e=e_target, v_ref=V0)
    e_num = r["e"]
    # 1) the integration agrees with the exact closed-form restitution of the law
    e_exact = L.restitution_from_hysteresis(RESTITUTION_LAWS[name](e_target))
    assert e_num == pytest.approx(e_exact, abs=1e-7)
    # 2) the law returns the chosen e to within its known accuracy
    tol = ACCURACY.get((name, e_target))
    if tol is not None:
        assert abs(e_num - e_target) <= tol * e_target
    else:
        # outside its range (e well below 1) the first-order law under-dissipates
        assert e_num > e_target + 0.02
    if name == "flores":
        assert e_num < e_target  # over-dissipates slightly, all e
    else:
        assert e_num > e_target


# Gonthier et al. (2004): chi = (1 - e^2)/e. Measured against the exact relation (docs/laws.md
# §4): e obtained 0.48774 / 0.76800 / 0.93593 for e = 0.5 / 0.8 / 0.95, i.e. -2.5 % / -4.0 % /
# -1.5 %; it over-dissipates in mid-range (chi -> 2(1 - e) near e = 1, where the exact first
# order is 1.5(1 - e)) and stays valid (no clipping, chi e = 1 - e^2 < 1) for every e.
GONTHIER_OBTAINED = {0.5: 0.48774, 0.8: 0.76800, 0.95: 0.93593}


@pytest.mark.parametrize("e_target", sorted(GONTHIER_OBTAINED))
def test_gonthier_single_impact_restitution(e_target):
    r = single_impact(L.CONTACT_GONTHIER, K_HERTZ, N_HERTZ, e=e_target, v_ref=V0)
    chi = (1.0 - e_target**2) / e_target
    # the law integrates to the exact restitution of its chi, to the integration's precision
    assert r["e"] == pytest.approx(L.restitution_from_hysteresis(chi), abs=1e-7)
    # and that e is the documented one (docs/laws.md §4), below the target
    assert r["e"] == pytest.approx(GONTHIER_OBTAINED[e_target], abs=5e-6)
    assert r["e"] < e_target


def test_flores_most_accurate_at_low_e():
    errs = {}
    for name in RESTITUTION_LAWS:
        r = single_impact(L.CONTACT_LAWS[name], K_HERTZ, N_HERTZ, e=0.5, v_ref=V0)
        errs[name] = abs(r["e"] - 0.5)
    assert errs["flores"] < errs["hunt_crossley"] < errs["lankarani_nikravesh"]


def test_restitution_independent_of_stiffness_and_mass_when_vref_is_impact_speed():
    base = single_impact(L.CONTACT_FLORES, K_HERTZ, N_HERTZ, e=0.8)["e"]
    other = single_impact(L.CONTACT_FLORES, 8.0e9, N_HERTZ, e=0.8, m=5.0, v0=0.2, v_ref=0.2)["e"]
    assert other == pytest.approx(base, abs=1e-7)


def test_kelvin_restitution():
    k = 1.0e8
    elastic = single_impact(L.CONTACT_KELVIN, k, 1.0, c=0.0)
    assert elastic["e"] == pytest.approx(1.0, abs=1e-8)
    # undamped linear oscillator: half period
    assert elastic["t_contact"] == pytest.approx(math.pi * math.sqrt(M / k), rel=1e-8)
    prev = 1.0
    for zeta in (0.05, 0.1, 0.3):
        c = 2 * zeta * math.sqrt(k * M)
        e = single_impact(L.CONTACT_KELVIN, k, 1.0, c=c)["e"]
        assert 0.0 < e < prev
        # the clipped (no-adhesion) Kelvin-Voigt contact separates before delta = 0 and
        # returns more than the unclipped oscillator exp(-zeta pi / sqrt(1 - zeta^2))
        assert e > math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
        prev = e
    assert single_impact(L.CONTACT_POWER, K_HERTZ, N_HERTZ, c=0.0)["e"] == pytest.approx(1.0, abs=1e-8)
    assert single_impact(L.CONTACT_POWER, K_HERTZ, N_HERTZ, c=2e4)["e"] < 0.999


# ----------------------------------------------------------------- undamped Hertz
def test_undamped_hertz_impact_closed_form():
    r = single_impact(L.CONTACT_POWER, K_HERTZ, N_HERTZ, c=0.0)
    n = N_HERTZ
    d_max = ((n + 1) * M * V0**2 / (2 * K_HERTZ)) ** (1 / (n + 1))
    F_max = K_HERTZ ** (2 / 5) * (5 * M * V0**2 / 4) ** (3 / 5)
    assert r["delta_max"] == pytest.approx(d_max, rel=5e-3)
    assert r["F_turn"] == pytest.approx(F_max, rel=5e-3)
    assert r["F_peak_samples"] <= F_max * (1 + 1e-9)
    assert r["t_contact"] == pytest.approx(2.943 * d_max / V0, rel=5e-3)
    # exact coefficient 2 sqrt(pi) Gamma(1.4)/Gamma(0.9) = 2.9432
    coef = 2 * math.sqrt(math.pi) * math.gamma(1 + 1 / 2.5) / math.gamma(0.5 + 1 / 2.5)
    assert r["t_contact"] == pytest.approx(coef * d_max / V0, rel=1e-7)
    assert r["e"] == pytest.approx(1.0, abs=1e-8)


def test_impact_law_seed_parameters_dissipate():
    # Pang2023 axial reading: k = 3.162e9 N/m^1.5, c_max = 7e4 N s/m, d_max = 0.1 mm
    r = single_impact(L.CONTACT_IMPACT, 3.162e9, 1.5, c=7e4, d_max=1e-4)
    assert 0.0 < r["e"] < 1.0


# ----------------------------------------------------------------- friction
MU_D, MU_S, V_EPS, V_S, V_ST, V_TR = 0.1, 0.3, 1e-5, 1e-2, 1e-2, 5e-2
ALL_FRICTION = sorted(L.FRICTION_LAWS.values())


def mu(law, v):
    return L.friction_coefficient(law, v, MU_D, MU_S, V_EPS, V_S, V_ST, V_TR)


@pytest.mark.parametrize("law", ALL_FRICTION)
def test_friction_zero_at_rest_and_dynamic_at_speed(law):
    assert mu(law, 0.0) == 0.0
    assert abs(mu(law, 1e-9)) < 1e-3  # continuous through zero slip
    for v in (1.0, 10.0, 100.0):
        assert mu(law, v) == pytest.approx(MU_D, rel=1e-9)
    assert mu(law, -0.5) == mu(law, 0.5)  # uses the magnitude


def test_coulomb_monotonic():
    v = np.linspace(0.0, 1e-3, 2001)
    m_ = np.array([mu(L.FRICTION_COULOMB, x) for x in v])
    assert np.all(np.diff(m_) >= 0)
    assert mu(L.FRICTION_COULOMB, V_EPS) == pytest.approx(MU_D * math.tanh(1.0))


def test_stribeck_peak_near_static():
    # v >> v_eps but << v_s: mu close to mu_s
    assert mu(L.FRICTION_STRIBECK, 1e-3) == pytest.approx(MU_S, rel=0.01)
    v = np.geomspace(1e-8, 1.0, 4000)
    m_ = np.array([mu(L.FRICTION_STRIBECK, x) for x in v])
    i = int(np.argmax(m_))
    assert m_[i] <= MU_S and m_[i] > 0.99 * MU_S
    assert V_EPS < v[i] < V_S
    assert np.all(np.diff(m_[: i + 1]) >= 0)  # rising to the peak
    assert np.all(np.diff(m_[i:]) <= 0)  # Stribeck fall to mu_d
    assert mu(L.FRICTION_STRIBECK, V_S) == pytest.approx(MU_D + (MU_S - MU_D) / math.e, rel=1e-6)


def _cubic_step(x, x0, h0, x1, h1):
    """MSC Adams STEP, written out independently of the package."""
    if x <= x0:
        return h0
    if x >= x1:
        return h1
    d = (x - x0) / (x1 - x0)
    return h0 + (h1 - h0) * (3 * d**2 - 2 * d**3)


def _adams_signed(v):
    """MSC Adams contact friction as a signed function of the slip v (docs/laws.md)."""
    a = abs(v)
    if a <= V_ST:
        return _cubic_step(v, -V_ST, -MU_S, V_ST, MU_S)
    return math.copysign(_cubic_step(a, V_ST, MU_S, V_TR, MU_D), v)


def test_adams_friction_is_the_msc_adams_law_point_by_point():
    A = L.FRICTION_ADAMS
    for v in np.concatenate([np.linspace(-2 * V_TR, 2 * V_TR, 801), [0.1 * V_ST, -0.1 * V_ST]]):
        assert math.copysign(mu(A, v), v) == pytest.approx(_adams_signed(v), abs=1e-14)
    # the odd cubic through zero: not flat at zero slip
    assert mu(A, 0.1 * V_ST) == pytest.approx(0.04485, rel=1e-12)
    slope = (mu(A, 1e-9 * V_ST)) / (1e-9 * V_ST)
    assert slope == pytest.approx(1.5 * MU_S / V_ST, rel=1e-6)
    assert mu(A, V_ST) == pytest.approx(MU_S, rel=1e-12)
    assert mu(A, V_TR) == MU_D
    assert mu(A, 2 * V_TR) == MU_D
    assert mu(A, 0.5 * (V_ST + V_TR)) == pytest.approx(0.5 * (MU_S + MU_D))


def test_adams_reference_is_odd():
    for v in np.linspace(0.0, 2 * V_TR, 201):
        assert _adams_signed(-v) == pytest.approx(-_adams_signed(v), abs=1e-15)


def test_adams_friction_shape():
    A = L.FRICTION_ADAMS
    up = np.array([mu(A, x) for x in np.linspace(0, V_ST, 500)])
    down = np.array([mu(A, x) for x in np.linspace(V_ST, V_TR, 500)])
    assert np.all(np.diff(up) >= 0) and np.all(np.diff(down) <= 0)
    # continuous across the two transition speeds
    for vt in (V_ST, V_TR):
        assert mu(A, vt * (1 - 1e-9)) == pytest.approx(mu(A, vt * (1 + 1e-9)), abs=1e-8)


# ----------------------------------------------------------------- compiled == python
def test_compiled_equals_py_func():
    rng = np.random.default_rng(7)
    deltas = np.concatenate([[-1e-4, 0.0, 1e-12], rng.uniform(-1e-5, 3e-4, 60)])
    rates = np.concatenate([[0.0, -5.0, 5.0], rng.uniform(-1.0, 1.0, 60)])
    for law in ALL_CONTACT:
        k, n, c, e, v_ref, d_max = _params(law)
        for d, dd in zip(deltas, rates):
            args = (law, float(d), float(dd), k, n, c, e, v_ref, d_max)
            assert L.contact_force(*args) == L.contact_force.py_func(*args)
            assert L.contact_potential(law, float(d), k, n) == L.contact_potential.py_func(law, float(d), k, n)
    for law in ALL_FRICTION:
        for v in np.concatenate([[0.0, V_ST, V_TR], rng.uniform(0, 0.1, 80), rng.uniform(0, 1e-4, 40)]):
            args = (law, float(v), MU_D, MU_S, V_EPS, V_S, V_ST, V_TR)
            assert L.friction_coefficient(*args) == L.friction_coefficient.py_func(*args)
    for x in np.linspace(-0.5, 1.5, 41):
        assert L.step(float(x), 0.0, 1.0, 1.0, 3.0) == L.step.py_func(float(x), 0.0, 1.0, 1.0, 3.0)
    assert L.impact_speed(9.81, 2e-4) == L.impact_speed.py_func(9.81, 2e-4)


def test_law_tables():
    # the ids are compiled into the kernel and stored in parameter vectors: stable
    assert L.CONTACT_LAWS == {
        "kelvin": 0, "power": 1, "hunt_crossley": 2, "lankarani_nikravesh": 3,
        "flores": 4, "impact": 5, "palmgren_line": 6, "gonthier": 7,
    }
    assert L.FRICTION_LAWS == {"coulomb": 0, "stribeck": 1, "adams": 2}


def test_registries_drive_the_schema_and_the_layout():
    import inspect
    import typing

    from rotordrop.scenario.schema import ContactLaw, FrictionLaw
    from rotordrop.solve import layout

    # the schema's allowed names are the registry's, in its order
    assert typing.get_args(ContactLaw.model_fields["law"].annotation) == L.CONTACT.names
    assert typing.get_args(FrictionLaw.model_fields["law"].annotation) == L.FRICTION.names
    assert tuple(L.CONTACT_LAWS) == L.CONTACT.names and tuple(L.FRICTION_LAWS) == L.FRICTION.names
    # a block is the id then the parameters, in the order of the law function's arguments
    assert tuple(inspect.signature(L.contact_force.py_func).parameters)[3:] == L.CONTACT.params
    assert tuple(inspect.signature(L.friction_coefficient.py_func).parameters)[2:] == L.FRICTION.params
    assert layout.CONTACT_WIDTH == L.CONTACT.width == 1 + len(L.CONTACT.params)
    assert layout.FRICTION_WIDTH == L.FRICTION.width == 1 + len(L.FRICTION.params)
    # the block readers pass the block to the law unchanged
    k, n, c, e, v_ref, d_max = _params(L.CONTACT_FLORES)
    p = np.array([0.0, 0.0] + L.CONTACT.block("flores", k=k, n=n, c=c, e=e, v_ref=v_ref, d_max=d_max))
    assert L.contact_force_block(p, 2, 5e-5, 0.03) == L.contact_force(L.CONTACT_FLORES, 5e-5, 0.03, k, n, c, e, v_ref, d_max)
    assert L.contact_potential_block(p, 2, 5e-5) == L.contact_potential(L.CONTACT_FLORES, 5e-5, k, n)
    q = np.array(L.FRICTION.block("stribeck", mu_d=MU_D, mu_s=MU_S, v_eps=V_EPS, v_s=V_S, v_st=V_ST, v_tr=V_TR))
    assert L.friction_coefficient_block(q, 0, 3e-3) == mu(L.FRICTION_STRIBECK, 3e-3)
    with pytest.raises(ValueError, match="missing"):
        L.CONTACT.block("flores", k=k)


def test_allocator_blocks_are_disjoint_and_cover_the_bearing_block():
    from rotordrop.solve import layout

    a = layout.Allocator()
    assert (a.block(3), a.fields(2), a.block(), a.size) == (0, (3, 4), 5, 6)
    with pytest.raises(ValueError):
        a.block(0)
    starts = {k: v for k, v in vars(layout).items() if k.startswith("B_") and isinstance(v, int)}
    widths = {"B_HS": layout.MAX_SLICES, "B_RR": layout.MAX_RINGS, "B_RW": layout.MAX_RINGS,
              "B_RC": layout.CONTACT_WIDTH, "B_AC": layout.CONTACT_WIDTH,
              "B_RF": layout.FRICTION_WIDTH, "B_AF": layout.FRICTION_WIDTH}
    used = sorted(i for k, s in starts.items() for i in range(s, s + widths.get(k, 1)))
    assert used == list(range(layout.NPB))
