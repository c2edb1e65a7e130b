"""Bearing calculator: docs/data.md §1.6 stiffness, Stribeck, symmetry, ISO 76 checks, bad input."""

import dataclasses
import math

import numpy as np
import pytest

from rotordrop.bearings.calculator import _ball_state, calculate, equilibrium, format_table
from rotordrop.bearings.catalogue import get_bearing
from rotordrop.errors import InputError


def test_axial_stiffness_of_71913C_at_rotor_weight():
    r = calculate("71913C", 441.0, 0.0)
    # docs/data.md §1.6: about 57 N/µm, contact angle 15° -> about 17°
    assert r["axial_stiffness_N_per_m"] == pytest.approx(57e6, rel=0.03)
    assert math.degrees(r["contact_angle_max_ball_rad"]) == pytest.approx(17.0, abs=0.3)
    assert r["balls_loaded"] == 26
    # equal loads, summing to the axial load
    q, a = r["ball_load_N"], r["contact_angle_rad"]
    np.testing.assert_allclose(q, q.max(), rtol=1e-9)
    assert float(np.sum(q * np.sin(a))) == pytest.approx(441.0, rel=1e-8)
    # stiffness = slope of the load–deflection curve
    up = calculate("71913C", 451.0, 0.0)["ring_dz_m"]
    dn = calculate("71913C", 431.0, 0.0)["ring_dz_m"]
    assert 20.0 / (dn - up) == pytest.approx(r["axial_stiffness_N_per_m"], rel=2e-3)
    # ISO 76 single row, 15°: P0 = 0.46 Fa
    assert r["equivalent_static_load_N"] == pytest.approx(0.46 * 441.0)
    assert r["static_safety_factor"] == pytest.approx(21.2e3 / (0.46 * 441.0))
    assert r["hertz_ok"] and r["max_hertz_pressure_Pa"] < r["hertz_limit_Pa"]


def test_a_purely_axial_load_leaves_the_ring_centred():
    # by symmetry exactly; the solver alone leaves ~1e-21 m ("-3.27e-15 µm" in the table)
    d = equilibrium(get_bearing("71913C"), 441.0, 0.0)
    assert d[0] == 0.0 and d[1] == 0.0 and d[2] < -1e-5
    r = calculate("71913C", 441.0, 0.0)
    assert r["ring_dx_m"] == 0.0 and r["ring_dy_m"] == 0.0
    # a radial load moves the ring sideways, and the axial one down, both well above the floor
    d = equilibrium(get_bearing("71913C"), 441.0, 500.0)
    assert d[0] > 1e-7 and d[1] == 0.0 and d[2] < -1e-5


def test_stribeck_radial_load_zero_clearance():
    # zero clearance, rigid rings: δ_j = δ_r cos ψ_j, so Q_j = Q_max cos^1.5 ψ_j and
    # F_r = Q_max Σ cos^2.5 ψ_j (loaded half) -> Q_max = F_r / Σ ≈ 4.37 F_r/Z (Z → ∞);
    # Stribeck's 5 F_r/Z adds an allowance for clearance: expect ~13 % below it.
    b = dataclasses.replace(get_bearing("61809"), P_d=0.0)
    Fr = 1000.0
    r = calculate(b, 0.0, Fr)
    psi = 2 * np.pi * np.arange(b.Z) / b.Z
    c = np.cos(psi)
    expected = Fr / np.sum(np.where(c > 0, c, 0.0) ** 2.5)
    assert r["max_ball_load_N"] == pytest.approx(expected, rel=1e-6)
    assert r["max_ball_load_N"] == pytest.approx(5 * Fr / b.Z, rel=0.15)
    assert r["max_ball_load_N"] * b.Z / Fr == pytest.approx(4.37, abs=0.05)
    # with the catalogue clearance fewer balls carry the load
    rc = calculate("61809", 0.0, Fr)
    assert rc["max_ball_load_N"] > r["max_ball_load_N"] and rc["balls_loaded"] < r["balls_loaded"]


@pytest.mark.parametrize("name, axial", [("61809", 0.0), ("71913C", 441.0)])
def test_reversed_radial_load_mirrors_ball_loads(name, axial):
    b = get_bearing(name)
    two_rows = 0
    d_pos = equilibrium(b, axial, 800.0, 0.0, two_rows)
    d_neg = equilibrium(b, axial, -800.0, 0.0, two_rows)
    np.testing.assert_allclose(d_neg[:2], -d_pos[:2], rtol=1e-7, atol=1e-13)
    assert d_neg[2] == pytest.approx(d_pos[2], rel=1e-7, abs=1e-13)
    q_pos = _ball_state(b, d_pos, two_rows)[0][0]
    q_neg = _ball_state(b, d_neg, two_rows)[0][0]
    # Z even: ball j under −F sees what ball j + Z/2 saw under +F
    np.testing.assert_allclose(q_neg, np.roll(q_pos, -b.Z // 2), rtol=1e-6, atol=1e-9)
    # and the loads are symmetric about the load line
    np.testing.assert_allclose(q_pos[1:], q_pos[1:][::-1], rtol=1e-6, atol=1e-9)
    assert d_pos[1] == pytest.approx(0.0, abs=1e-12)


def test_pair_is_preloaded_and_twice_as_stiff_when_centred():
    b = get_bearing("71913C")
    pair = calculate("71913C", 0.0, 0.0, "pair")
    q = pair["ball_load_N"]
    assert q.shape == (2, b.Z) and np.all(q > 0)
    np.testing.assert_allclose(q[0], q[1], rtol=1e-12)
    # the centred pair: two rows, each as stiff as one row at the preload compression
    from rotordrop.bearings.calculator import stiffness_matrix
    k_row = stiffness_matrix(b, np.array([0.0, 0.0, -b.preload]))[2, 2]
    assert pair["axial_stiffness_N_per_m"] == pytest.approx(2 * k_row, rel=1e-4)
    # under a load that unloads the upper row, the pair behaves as one row shifted by preload
    big = calculate("71913C", 441.0, 0.0, "pair")
    single = calculate("71913C", 441.0, 0.0)
    assert big["ring_dz_m"] == pytest.approx(single["ring_dz_m"] + b.preload, rel=1e-6)
    assert big["equivalent_static_load_N"] == pytest.approx(0.92 * 441.0)
    assert big["static_rating_N"] == 2 * b.C_0r


def test_static_rating_load_is_near_the_iso76_pressure():
    # C_0r is defined (ISO 76) as the load that gives 4200 MPa: the fitted geometry must agree
    for name in ("61809", "71913C"):
        r = calculate(name, 0.0, get_bearing(name).C_0r)
        assert r["max_hertz_pressure_Pa"] == pytest.approx(4.2e9, rel=0.05)
        assert r["static_safety_factor"] == pytest.approx(1.0)


@pytest.mark.parametrize("axial, radial", [(-1.0, 0.0), (0.0, -5.0), (math.nan, 0.0),
                                           (0.0, math.inf), ("heavy", 0.0)])
def test_bad_loads(axial, radial):
    with pytest.raises(InputError):
        calculate("71913C", axial, radial)


def test_bad_names_and_arrangements():
    with pytest.raises(InputError):
        calculate("nope", 1.0, 0.0)
    with pytest.raises(InputError):
        calculate("71913C", 1.0, 0.0, "triple")
    with pytest.raises(InputError):
        calculate("61809", 10.0, 0.0)  # radial-only model
    with pytest.raises(InputError):
        calculate("61809", 0.0, 10.0, "pair")


def test_unloaded_and_table():
    r = calculate("61809", 0.0, 0.0)
    assert r["max_ball_load_N"] == 0.0 and r["static_safety_factor"] == math.inf
    from rich.console import Console
    from rich.table import Table

    t = format_table(calculate("71913C", 441.0, 200.0))
    assert isinstance(t, Table)
    console = Console(record=True, width=100)
    console.print(t)
    text = console.export_text()
    assert "axial stiffness" in text and "N/µm" in text


def test_a_deep_groove_has_no_axial_stiffness_in_its_radial_only_model():
    """The 61809 is modelled radial-only: its axial stiffness is not 0 N/µm (a real one has
    some) but not modelled — None, and the table says so; no zero reads "-0"."""
    from rich.console import Console

    r = calculate("61809", 0.0, 2000.0)
    assert r["axial_stiffness_N_per_m"] is None and r["radial_stiffness_N_per_m"] > 1e8
    console = Console(record=True, width=100)
    console.print(format_table(r))
    text = console.export_text()
    line = next(t for t in text.splitlines() if "axial stiffness" in t)
    assert "radial-only model" in line and "N/µm" not in line
    assert not any(c.strip() == "-0" for t in text.splitlines() for c in t.split("│"))
