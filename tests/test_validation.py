"""Closed-form checks of the whole model (docs/data.md §3) and the energy audit on real drops."""

import math

import numpy as np
import pytest

from rotordrop.physics.laws import restitution_from_hysteresis
from rotordrop.simulate import simulate

G = 9.80665


def test_free_fall_to_first_contact(quiet_drop):
    sc = quiet_drop(**{"drop.duration": 0.01})
    r = simulate(sc)
    gap = sc.upper.clearance.axial
    expected = math.sqrt(2 * gap / G)  # 6.386 ms for 0.2 mm
    assert r.summary["first_axial_contact_time_s"] == pytest.approx(expected, rel=1e-3)
    # the fall itself is the parabola −g t²/2 until the pad touches
    ds = r.dataset
    before = ds.where(ds.time < expected * 0.999, drop=True)
    t = before.time.values
    assert np.allclose(before.rotor_z.values, -0.5 * G * t**2, rtol=0, atol=1e-9)


def test_undamped_hertz_impact_on_rigid_support(quiet_drop):
    """F_max from K δ^(n+1)/(n+1) = m v²/2 + m g δ (gravity on during the contact)."""
    k, n = 3.1623e9, 1.5
    sc = quiet_drop(**{"drop.duration": 0.012, "upper.support": "rigid", "lower.support": "rigid",
                       "upper.contact.axial.law": "power", "upper.contact.axial.stiffness": k,
                       "upper.contact.axial.damping": 0.0, "upper.friction.axial.mu_dynamic": 0.0,
                       "upper.friction.axial.mu_static": 0.0})
    r = simulate(sc)
    m, gap = sc.rotor.mass, sc.upper.clearance.axial
    from scipy.optimize import brentq

    d = brentq(lambda d: k * d ** (n + 1) / (n + 1) - m * G * gap - m * G * d, 1e-7, 1e-3)
    assert k * d ** n == pytest.approx(3264, rel=2e-3)  # docs/data.md §3.2
    assert r.summary["peak_axial_force_N"] == pytest.approx(k * d ** n, rel=5e-3)
    assert r.summary["max_penetration_axial_upper_m"] == pytest.approx(d, rel=5e-3)


@pytest.mark.parametrize("law, e", [("flores", 0.8), ("hunt_crossley", 0.9), ("lankarani_nikravesh", 0.9)])
def test_restitution_single_impact(law, e):
    """No gravity, rigid ring, the rotor thrown at the ring face at v_ref: exit speed = e_model v."""
    from rotordrop.scenario import load_scenario

    v0 = 0.05
    sc = load_scenario("Pang2023", {
        "environment.gravity": 0.0, "drop.initial_state": "prescribed", "prescribed.vz": -v0,
        "drop.speed": 0.0, "eccentric.angle": 0.0, "rotor.unbalance.balance_grade": 0.0,
        "drop.duration": 0.012, "upper.support": "rigid", "lower.support": "rigid",
        "upper.contact.axial.law": law, "upper.contact.axial.stiffness": 3.1623e9,
        "upper.contact.axial.restitution": e, "upper.contact.axial.reference_speed": v0,
        "upper.friction.axial.mu_dynamic": 0.0, "upper.friction.axial.mu_static": 0.0,
        "solver.rtol": 1e-9, "solver.atol": 1e-12})
    r = simulate(sc)
    vz = r.dataset.rotor_z.differentiate("time").values
    chi = {"flores": 1.6 * (1 - e) / e, "hunt_crossley": 1.5 * (1 - e),
           "lankarani_nikravesh": 0.75 * (1 - e * e)}[law]
    assert r.summary["peak_axial_force_N"] > 0
    assert vz[-1] / v0 == pytest.approx(restitution_from_hysteresis(chi), rel=2e-3)


def test_static_rest_carries_the_weight(quiet_drop):
    sc = quiet_drop(**{"drop.duration": 0.25})
    r = simulate(sc)
    assert r.summary["settled_axial_force_N"] == pytest.approx(sc.rotor.mass * G, rel=2e-3)
    # ring and housing see the weight too (fixed housing: rotor + inner rings)
    ds = r.dataset
    assert float(ds.radial_force.max()) < 1.0


def _free_rotor(**extra):
    from rotordrop.scenario import load_scenario

    base = {"environment.gravity": 0.0, "rotor.unbalance.balance_grade": 0.0, "eccentric.angle": 0.0,
            "drop.duration": 0.05, "solver.rtol": 1e-9, "solver.atol": 1e-12}
    base.update(extra)
    return simulate(load_scenario("Pang2023", base))


def test_free_rotor_nutates_forward_at_jp_omega_over_jt():
    omega = 2000.0
    r = _free_rotor(**{"drop.speed": omega, "drop.initial_state": "prescribed",
                       "prescribed.omega_x": 1e-3})
    ds = r.dataset
    sc_jp, sc_jt = 0.14, 0.52
    th = ds.rotor_theta_x.values + 1j * ds.rotor_theta_y.values
    # Θ = A e^{iωt} + B: its rate turns at ω about the origin
    rate = np.diff(np.unwrap(np.angle(np.gradient(th, ds.time.values)))) / np.diff(ds.time.values)
    assert np.median(rate) == pytest.approx(sc_jp * omega / sc_jt, rel=1e-3)  # forward: positive


def test_couple_unbalance_keeps_geometric_axis_on_its_cone():
    """A free rotor spinning about its principal axis: |θ| stays χ (sign check of docs/model.md §2.1)."""
    chi = 5e-4
    r = _free_rotor(**{"drop.speed": 2000.0, "drop.initial_state": "centered",
                       "rotor.unbalance.couple_angle": chi})
    th = np.hypot(r.dataset.rotor_theta_x.values, r.dataset.rotor_theta_y.values)
    assert np.allclose(th, chi, rtol=1e-5)
    # with the opposite sign of the forcing the cone would not hold: flip the start and see it drift
    r2 = _free_rotor(**{"drop.speed": 2000.0, "drop.initial_state": "prescribed",
                        "rotor.unbalance.couple_angle": chi, "prescribed.theta_x": 0.0,
                        "prescribed.theta_y": chi})
    th2 = np.hypot(r2.dataset.rotor_theta_x.values, r2.dataset.rotor_theta_y.values)
    assert np.ptp(th2) > 0.5 * chi


def test_static_unbalance_centered_keeps_com_still():
    e_u = 2e-6
    r = _free_rotor(**{"drop.speed": 2000.0, "drop.initial_state": "centered",
                       "rotor.unbalance.eccentricity": e_u})
    rr = np.hypot(r.dataset.rotor_x.values, r.dataset.rotor_y.values)
    assert np.allclose(rr, e_u, rtol=1e-5)


REFERENCE = {"solver.method": "dopri5", "solver.atol": 1e-9}


def test_energy_audit_closes_on_a_real_drop():
    """The model conserves energy: with the reference integrator the audit closes to 1e-5 of
    the energy dissipated over an impact, bore rubbing and the ring spin-up."""
    from rotordrop.scenario import load_scenario

    r = simulate(load_scenario("Pang2023", {"drop.duration": 0.05, **REFERENCE}))
    s = r.summary
    assert s["energy_dissipated_J"] > 10.0  # the impact and the spin-up dissipate
    assert s["energy_residual_relative"] < 1e-5


TIGHT = {"solver.method": "dopri5", "solver.rtol": 1e-8, "solver.atol": 1e-10}


@pytest.mark.parametrize("over", [
    {"eccentric.angle": "0.09 deg"},  # inclined axis, whirling synchronously at the drop
    {"eccentric.angle": 0.0, "drop.initial_state": "prescribed", "prescribed.theta_x": 5e-4,
     "prescribed.theta_y": -3e-4, "prescribed.x": 5e-5},  # a static tilt: nutation
], ids=["synchronous tilt", "static tilt"])
def test_energy_audit_closes_on_tilted_drops(over):
    """With the slip of the whole angular velocity and the spin driven by the moment about
    the tilted axis (docs/model.md §5.4), tilted drops close the audit to integration error."""
    from rotordrop.scenario import load_scenario

    s = simulate(load_scenario("Pang2023", {"drop.duration": 0.1, **over, **TIGHT})).summary
    assert s["energy_dissipated_J"] > 100.0
    assert s["energy_residual_relative"] < 1e-8


def test_energy_audit_per_step_holds_the_fast_tiers_residual():
    """The rosw tier's energy audit per step (solver.energy_rtol, docs/solver.md §5.1) bounds
    what the steps add to the residual: held at 2e-4, the first 0.1 s of the eccentric drop
    (impact, rubbing, spin-up) closes to 1.2e-5 of the dissipated energy, 10x better than
    without it (measured). At atol 1e-8, the long runs' tolerance, where the truncation error
    the audit holds is large enough to see; at the drops' 1e-10 the norm alone closes it to
    2.1e-5 (1.0e-5 held)."""
    from rotordrop.scenario import load_scenario

    def residual(energy_rtol):
        over = {"drop.duration": 0.1, "solver.energy_rtol": energy_rtol, "solver.atol": 1e-8}
        return simulate(load_scenario("Pang2023", over)).summary["energy_residual_relative"]

    held, free = residual(2e-4), residual(None)
    assert held < 2e-4 / 5
    assert free > 5 * held


def test_fast_tier_matches_the_reference():
    """The shipped solver settings (rosw, atol 1e-10, stale Jacobians) against the reference
    over the hard part of the eccentric drop (impact, rubbing, mid spin-up at 0.1 s).

    Measured (docs/solver.md): peak forces within 0.03 %, the rotor speed within 1e-5, the
    ring speeds during the spin-up within 1.6 % — the stick-slip under the falling Adams
    friction curve is only resolved on average by the implicit steps (the dopri5 reference
    itself scatters by 0.5 % with its tolerances there)."""
    from rotordrop.scenario import load_scenario

    over = {"drop.duration": 0.1}
    fast = simulate(load_scenario("Pang2023", over)).summary
    ref = simulate(load_scenario("Pang2023", {**over, **REFERENCE, "solver.rtol": 1e-8})).summary
    assert fast["solver_method"] == "rosw"
    for key in ("peak_axial_force_N", "peak_radial_force_upper_N", "peak_radial_force_lower_N",
                "orbit_max_radius_upper_m", "max_ball_load_upper_N"):
        assert fast[key] == pytest.approx(ref[key], rel=5e-3), key
    assert fast["rotor_speed_end_rad_s"] == pytest.approx(ref["rotor_speed_end_rad_s"], rel=1e-4)
    for key in ("ring_speed_end_upper_rad_s", "ring_speed_end_lower_rad_s"):
        assert fast[key] == pytest.approx(ref[key], rel=0.025), key


def _uncompiled_kernel():
    """solve/kernel.py run again with `numba.njit` as the identity: `evaluate` and all its
    inlined parts in plain Python (`evaluate.py_func` would call the parts compiled). The laws
    and the ball set it calls stay compiled; their own tests compare them with `.py_func`."""
    import importlib.util
    from unittest import mock

    import numba

    from rotordrop.solve import kernel

    spec = importlib.util.spec_from_file_location("rotordrop.solve._kernel_plain", kernel.__file__)
    plain = importlib.util.module_from_spec(spec)
    with mock.patch.object(numba, "njit", lambda *a, **k: (lambda f: f)):
        spec.loader.exec_module(plain)
    assert not hasattr(plain.evaluate, "py_func") and not hasattr(plain.bore_contact, "py_func")
    return plain


def test_compiled_kernel_equals_uncompiled_reference():
    from rotordrop.scenario import load_scenario
    from rotordrop.solve import layout as L
    from rotordrop.solve.kernel import evaluate
    from rotordrop.solve.model import build_model

    plain = _uncompiled_kernel()

    model = build_model(load_scenario("Pang2023"))
    rng = np.random.default_rng(1)
    for _ in range(5):
        y = model.y0.copy()
        # push the rotor into both bores and onto the pad, rings moving and spinning
        y[[L.X, L.Y]] = 3e-4 * np.array([np.cos(phi := rng.uniform(0, 6.3)), np.sin(phi)])
        y[L.Z] = -2.3e-4
        y[[L.THX, L.THY]] = rng.normal(0, 2e-4, 2)
        y[[L.VX, L.VY, L.VZ, L.WX, L.WY]] = rng.normal(0, 0.05, 5)
        for b in range(2):
            y[L.sb(b) + L.WB] = rng.uniform(0, 2000)
            y[L.sb(b) + L.XB] = rng.normal(0, 1e-6)
        d1, d2 = np.zeros_like(y), np.zeros_like(y)
        o1, o2 = np.zeros(L.N_OBS), np.zeros(L.N_OBS)
        evaluate(0.01, y, model.p, d1, o1)
        plain.evaluate(0.01, y, model.p, d2, o2)
        assert np.allclose(d1, d2, rtol=1e-12, atol=1e-12)
        assert np.allclose(o1, o2, rtol=1e-12, atol=1e-12, equal_nan=True)
        assert o1[L.O_FAX] > 0 and o1[L.O_FRAD] > 0


def test_scipy_backend_agrees_with_compiled_loop():
    from rotordrop.scenario import load_scenario

    over = {"drop.duration": 0.009, "eccentric.angle": 0.0, "solver.atol": 1e-9}
    a = simulate(load_scenario("Pang2023", {**over, "solver.method": "dopri5"}))
    b = simulate(load_scenario("Pang2023", {**over, "solver.method": "LSODA"}))
    assert b.summary["peak_axial_force_N"] == pytest.approx(a.summary["peak_axial_force_N"], rel=1e-3)
    assert float(b.dataset.rotor_z[-1]) == pytest.approx(float(a.dataset.rotor_z[-1]), rel=1e-3)


def test_rosenbrock_w_backend_agrees_with_dormand_prince():
    """The compiled Rosenbrock-W loop (ring velocities implicit) against the DP5 loop over an
    impact, bore contacts and the start of the ring spin-up."""
    from rotordrop.scenario import load_scenario

    over = {"drop.duration": 0.02}
    a = simulate(load_scenario("Pang2023", {**over, **REFERENCE}))
    b = simulate(load_scenario("Pang2023", {**over, "solver.method": "rosw", "solver.rtol": 1e-7,
                                            "solver.atol": 1e-9, "solver.jacobian_reuse": 1}))
    for key in ("peak_axial_force_N", "peak_radial_force_upper_N", "peak_radial_force_lower_N"):
        assert b.summary[key] == pytest.approx(a.summary[key], rel=2e-3)
    for b_ in (0, 1):
        assert float(b.dataset.ring_speed[-1, b_]) == pytest.approx(float(a.dataset.ring_speed[-1, b_]), rel=2e-3)
    assert b.summary["energy_residual_relative"] < 1e-3
