"""Whirl-cycle averaging (solver.averaging, docs/coastdown.md, "Whirl-cycle averaging"): the steadiness test, the
energy-closing jump, and a short spin-down against the same run resolved throughout."""

import numpy as np
import pytest

from rotordrop.scenario import load_scenario
from rotordrop.simulate import build_model, simulate
from rotordrop.solve import layout as L
from rotordrop.solve.averaging import FLOWS, Burst, _next_burst, _spin_scale
from rotordrop.solve.kernel import energy_audit


def _burst(first, second):
    """A burst whose flows grow at `first` (W, per flow) in its first 0.1 s, `second` after."""
    y0 = np.zeros(L.N_STATES)
    ym, y1 = y0.copy(), y0.copy()
    ym[FLOWS] = 0.1 * first
    y1[FLOWS] = ym[FLOWS] + 0.1 * second
    return Burst((0.0, 0.1, 0.2), (y0, ym, y1), np.empty(0), np.empty((0, L.N_STATES)))


def _rates(upper_support=300.0, drag=600.0, drive=-1e4):
    r = np.zeros(FLOWS.size)
    r[L.D_SUPPORT] = upper_support
    r[L.NQB + L.D_FRICTION_RADIAL] = 100.0
    r[L.D_DRAG - L.Q0] = drag
    r[L.W_DRIVE - L.Q0] = drive
    return r


def test_a_burst_is_steady_when_its_losses_agree_in_both_halves():
    assert _burst(_rates(), _rates()).unsteadiness() == 0.0
    assert _burst(_rates(), _rates(upper_support=320.0)).unsteadiness() == pytest.approx(20 / 1010)
    # the upper bearing's losses up by 5 % of the ~1 kW dissipated: a transient
    assert not _burst(_rates(), _rates(upper_support=350.0)).steady(0.03)
    assert _burst(_rates(), _rates(upper_support=320.0)).steady(0.03)
    assert not _burst(_rates(), _rates(drag=660.0)).steady(0.03)
    # the drive's work is prescribed (T Ω falls with the speed): not held to it
    assert _burst(_rates(), _rates(drive=-9e3)).steady(0.03)


def _whirling_burst(whirl_over_spin, spin=400.0, radius=2e-4, n=201):
    """A burst of a rotor whose centre orbits at `whirl_over_spin` × its spin."""
    t = np.linspace(0.0, 0.2, n)
    ys = np.zeros((n, L.N_STATES))
    w = whirl_over_spin * spin
    ys[:, L.X], ys[:, L.Y] = radius * np.cos(w * t), radius * np.sin(w * t)
    ys[:, L.VX], ys[:, L.VY] = -radius * w * np.sin(w * t), radius * w * np.cos(w * t)
    ys[:, L.OMEGA] = spin
    ys[:, FLOWS] = t[:, None] * _rates()  # steady losses
    return Burst((0.0, 0.1, 0.2), (ys[0], ys[n // 2], ys[-1]), t, ys)


def test_a_whirl_at_the_spins_rate_is_synchronous():
    assert _whirling_burst(1.0).synchronous and _whirling_burst(0.97).synchronous
    assert not _whirling_burst(0.9).synchronous and not _whirling_burst(0.3).synchronous
    assert not _whirling_burst(-1.0).synchronous  # backward


def test_bursts_shorten_only_in_a_locked_and_far_steadier_whirl():
    avg = load_scenario("Pang2023-spindown-long").solver.averaging  # 20 revolutions, 3 %
    locked, free = _whirling_burst(1.0), _whirling_burst(0.3)
    assert _next_burst(20.0, locked, avg) == 10.0 and _next_burst(10.0, locked, avg) == 5.0
    assert _next_burst(5.0, locked, avg) == 5.0  # at least a quarter
    assert _next_burst(5.0, free, avg) == 20.0  # a free whirl: the full length
    unsteady = _whirling_burst(1.0)
    unsteady.y = (unsteady.y[0], unsteady.y[1], unsteady.y[1].copy())
    unsteady.y[2][FLOWS] += 0.1 * _rates(upper_support=320.0)
    assert 0.25 * avg.steady_tol < unsteady.unsteadiness() <= avg.steady_tol
    assert _next_burst(5.0, unsteady, avg) == 20.0  # steady, but not by the margin


def test_the_jump_scales_the_spins_so_the_energy_audit_closes():
    model = build_model(load_scenario("Pang2023-spindown"))
    y = model.y0.copy()
    work = (np.empty_like(y), np.zeros(L.N_OBS))
    target = energy_audit(0.0, y, model.p, *work)[0]
    flows = y[FLOWS].copy()
    flows[L.D_DRAG - L.Q0] += 3000.0  # 3 kJ more dissipated
    s = _spin_scale(model.p, 0.0, y, flows, target, work)
    jumped = y.copy()
    jumped[FLOWS] = flows
    jumped[[L.OMEGA, L.S0 + L.WB, L.S0 + L.NSB + L.WB]] *= s
    assert energy_audit(0.0, jumped, model.p, *work)[0] == pytest.approx(
        target, rel=1e-12, abs=1e-6
    )
    # the rotor's spin carries nearly all of the kinetic energy: ½ Jp Ω² (1 − s²) ≈ 3 kJ
    jp, omega = model.scenario.rotor.polar_inertia, y[L.OMEGA]
    assert 0.5 * jp * omega**2 * (1 - s * s) == pytest.approx(3000.0, rel=2e-3)


@pytest.fixture(scope="module")
def short_spindowns():
    """3.5 s of the spin-down preset, averaged from 1 s on (the default), and resolved throughout."""
    base = {"drop.duration": 3.5, "solver.stream": False, "solver.output_rate": 2000.0}
    averaged = {**base, "solver.averaging.enabled": True, "solver.averaging.max_jump": 0.5}
    return simulate("Pang2023-spindown", overrides=averaged), simulate(
        "Pang2023-spindown", overrides=base
    )


def test_an_averaged_spindown_follows_the_resolved_one(short_spindowns):
    avg, ref = short_spindowns
    a, r = avg.dataset, ref.dataset
    jumps = a.attrs["averaging_jumps"]
    intervals = np.asarray(a.attrs["averaged_intervals"]).reshape(-1, 2)
    assert jumps == len(intervals) >= 2
    assert np.all(intervals[:, 0] >= 1.0) and np.all(np.diff(intervals.ravel()) > 0)
    assert a.attrs["averaged_s"] == pytest.approx(np.diff(intervals, axis=1).sum())
    assert a.attrs["averaged_s"] > 1.0  # most of the run was projected
    assert avg.summary["solver_steps"] < 0.5 * ref.summary["solver_steps"]
    # every output sample is there, replayed or resolved
    np.testing.assert_array_equal(a.time.values, r.time.values)
    assert np.all(np.isfinite(a.rotor_speed.values))
    # the slow quantities follow the resolved run
    assert float(a.rotor_speed[-1]) == pytest.approx(float(r.rotor_speed[-1]), rel=2e-3)
    for b in ("upper", "lower"):
        ta, tr = (float(d.temperature.sel(bearing=b).max()) - 293.15 for d in (a, r))
        assert ta == pytest.approx(tr, rel=0.03)
    assert abs(avg.summary["energy_residual_relative"]) <= 1e-3


def test_averaging_is_off_by_default():
    assert not load_scenario("Pang2023").solver.averaging.enabled
    assert not load_scenario("Pang2023-spindown").solver.averaging.enabled
    assert load_scenario("Pang2023-spindown-long").solver.averaging.enabled
