"""Whirl regime per sample, runaway and severity (docs/assessment.md, "Whirl regime"): the
classifier on synthetic orbits with known answers, the runaway rule, and one real short drop."""

import math

import numpy as np
import pytest

from rotordrop.analysis.metrics import summarize
from rotordrop.assess import whirl
from rotordrop.assess.whirl import (
    BACKWARD,
    BOUNCING,
    FORWARD,
    FREE,
    LOCKED,
    REGIMES,
    RUB,
    classify,
    runaway,
)
from rotordrop.scenario import load_scenario
from rotordrop.simulate import simulate

C = 2e-4  # m, radial clearance
SPIN = 2000.0  # rad/s
WINDOW = whirl.WINDOW_TURNS * 2 * math.pi / SPIN
T = np.arange(0.0, 0.2, 5e-5)
INSIDE = (T > WINDOW) & (T < T[-1] - WINDOW)  # samples whose window lies in the record


def _circle(rate, slip=1.0):
    x, y = C * np.cos(rate * T), C * np.sin(rate * T)
    return classify(T, x, y, SPIN, np.ones(T.size), np.full(T.size, slip), C, WINDOW, 0.01)


@pytest.mark.parametrize(
    "rate, slip, expected",
    [
        (0.3 * SPIN, 1.0, FORWARD),
        (-0.3 * SPIN, 1.0, BACKWARD),
        (0.3 * SPIN, 0.0, LOCKED),
        (-5 * SPIN, 0.0, BACKWARD),
    ],
)
def test_a_circle_in_contact_whirls_with_its_direction(rate, slip, expected):
    """A steady circular orbit on the bore: forward or backward by its sense against the spin;
    forward with no slip is locked to the ring (backward whirl stays backward)."""
    assert np.all(_circle(rate, slip)[INSIDE] == expected)


def test_an_orbit_turning_about_a_rotor_that_does_not_spin_has_no_direction():
    """drop.speed = 0: the spin is rounding (8e-9 rad/s); the orbit's rate over it would be a
    ratio of ~1e10, a backward whirl. Below MIN_SPIN it is rub, as an orbit that does not turn."""
    x, y = C * np.cos(-300.0 * T), C * np.sin(-300.0 * T)
    code = classify(T, x, y, 8e-9, np.ones(T.size), np.ones(T.size), C, WINDOW, 0.01)
    assert np.all(code == RUB)


def test_a_resting_contact_that_does_not_turn_is_rub():
    rng = np.random.default_rng(1)
    x, y = C + 1e-7 * rng.standard_normal(T.size), 1e-7 * rng.standard_normal(T.size)
    code = classify(T, x, y, SPIN, np.ones(T.size), np.ones(T.size), C, WINDOW, 0.01)
    assert np.all(code == RUB)


def test_short_contacts_are_bouncing_and_no_contact_is_free_flight():
    """Contacts 20 % of the time (1 ms in 5) at the bottom: bouncing; the same orbit without
    contact: free flight."""
    contact = (np.floor(T / 1e-3) % 5 == 0).astype(float)
    x, y = -C * np.ones(T.size), 1e-6 * np.sin(300 * T)
    assert np.all(
        classify(T, x, y, SPIN, contact, np.ones(T.size), C, WINDOW, 0.01)[INSIDE] == BOUNCING
    )
    free = classify(T, 0.5 * x, y, SPIN, np.zeros(T.size), np.zeros(T.size), C, WINDOW, 0.01)
    assert np.all(free == FREE)


def test_a_fall_onto_the_bore_turns_from_free_flight_to_bouncing_at_its_first_contact():
    """The regime changes within half a window of the first contact."""
    t_hit = 0.1
    contact = ((T >= t_hit) & (np.floor(T / 1e-3) % 4 == 0)).astype(float)
    code = classify(T, -C * np.ones(T.size), 0 * T, SPIN, contact, np.ones(T.size), C, WINDOW, 0.01)
    first_contact = T[np.argmax(contact > 0)]
    assert np.all(code[T < first_contact - WINDOW / 2] == FREE)
    assert np.all(code[(T >= first_contact) & INSIDE] == BOUNCING)


def _growing(t, start, growth):
    """Force and orbit that exceed their limits from `start` and grow by `growth` per second."""
    force = np.where(t >= start, 1000.0 * (1 + growth * (t - start)), 100.0)
    radius = np.where(t >= start, 2.0 * C, 0.5 * C)
    return force, radius


def test_a_growing_excursion_beyond_the_limits_is_a_runaway():
    force, radius = _growing(T, 0.05, 10.0)
    flag = runaway(T, radius, np.full(T.size, -C), force, 1.5 * C, 5e-5, WINDOW)
    onset = T[np.argmax(flag)]
    assert flag.any() and 0.05 - WINDOW <= onset <= 0.05 + WINDOW
    assert np.all(flag[T >= onset] == 1) and np.all(flag[T < onset] == 0)


def test_a_single_deep_impact_or_steady_forces_are_no_runaway():
    force, radius = _growing(T, 0.05, 0.0)  # beyond the orbit limit, steady force
    assert not runaway(T, radius, np.full(T.size, -C), force, 1.5 * C, 5e-5, WINDOW).any()
    pen = np.where((T > 0.01) & (T < 0.012), 8e-5, -C)  # one impact beyond the penetration limit
    impact = np.where(pen > 0, 5000.0, 0.0)
    assert not runaway(T, np.zeros(T.size), pen, impact, 1.5 * C, 5e-5, WINDOW).any()


@pytest.fixture(scope="module")
def real_drop():
    """The tilted drop's first 80 ms (three whirl windows and more): the first impacts on both bores."""
    sc = load_scenario("Pang2023", {"drop.duration": 0.08})
    ds = simulate(sc).dataset
    return sc, ds.assign(whirl.derive(ds, sc))


def test_a_real_drop_is_classified_and_summarised(real_drop):
    sc, ds = real_drop
    regime = ds["whirl_regime"]
    assert regime.dims == ("time", "bearing") and regime.dtype == np.int8
    assert regime.attrs["flag_meanings"].split() == list(REGIMES)
    assert list(regime.attrs["flag_values"]) == list(range(len(REGIMES)))
    contact = ds["contact_radial"].values > 0.5
    for b in range(2):
        # a contact sample is never free flight; before the first contact within half a window, free
        assert not np.any(regime.values[contact[:, b], b] == FREE)
        assert np.all(np.isin(regime.values[:, b], list(range(len(REGIMES)))))
    s = summarize(ds)
    for b in ("upper", "lower"):
        fractions = [s[f"whirl_fraction_{name}_{b}"] for name in REGIMES]
        assert sum(fractions) == pytest.approx(1.0)
        assert s[f"whirl_dominant_{b}"] == REGIMES[int(np.argmax(fractions))]
        assert s[f"whirl_runaway_{b}"] is False  # the first impacts go beyond 50 µm but do not grow
        assert s[f"whirl_severity_{b}"] >= 0
    assert [c.passed for c in whirl.checks(ds, sc)] == [True, True]


def test_the_summary_has_no_whirl_regime_metrics_without_the_verdict(real_drop):
    _, ds = real_drop
    s = summarize(ds.drop_vars(["whirl_regime", "whirl_runaway"]))
    assert s["whirl_dominant_upper"] is None and s["whirl_runaway_upper"] is None
