"""Static bearing calculator: inner-ring equilibrium of a catalogue bearing under an external
axial and radial load, solved with the same ball-set kernel the simulator uses.

Loads on the inner ring: axial `axial_N` downward (−z) positive, radial `radial_N` along +x.
The outer ring is fixed; the ball train stands at ψ_c = 0 (ball 0 on the +x axis, in line with
the radial load). Results are SI, keys carry their unit.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import root

from ..errors import InputError
from ..physics.ballset import ball_set_load
from .catalogue import ISO76_PRESSURE_LIMIT, BearingData, get_bearing

ARRANGEMENTS = ("single", "pair")

# ISO 76 Table 1, angular-contact ball bearings: nominal contact angle [deg] -> Y_0 of a single
# row (a double row, as which a face-to-face pair is rated, has twice this Y_0 and X_0 = 1).
_ISO76_Y0_SINGLE = ((15.0, 0.46), (20.0, 0.42), (25.0, 0.38), (30.0, 0.33), (35.0, 0.29),
                    (40.0, 0.26), (45.0, 0.22))


def _ring_force(b: BearingData, d, two_rows: int, q_out=None):
    """Ball-set force on the inner ring (fx, fy, fz) [N] at displacement d = (dx, dy, dz) [m]."""
    q = np.zeros(0) if q_out is None else q_out
    preload = b.preload if two_rows else 0.0
    r = ball_set_load(float(d[0]), float(d[1]), float(d[2]), 0.0, 0.0, 0.0, 0.0, 0.0, b.Z, b.A,
                      b.alpha0, b.K_n, 0.0, b.P_d, preload, two_rows, 1 if b.angular else 0, q)
    return np.array(r[:3]), r


def iso76_factors(b: BearingData, arrangement: str) -> tuple[float, float, float]:
    """ISO 76 radial and axial factors X_0, Y_0 and the static rating C_0 [N] of bearing `b`
    (docs/assessment.md §2.2): deep groove X_0 = 0.6, Y_0 = 0.5; angular contact one row
    X_0 = 0.5, Y_0 from the contact angle; a face-to-face pair is rated as a double-row bearing,
    X_0 = 1, twice the single row's Y_0 and 2 C_0r."""
    if not b.angular:
        return 0.6, 0.5, b.C_0r
    ang, y0 = zip(*_ISO76_Y0_SINGLE)
    Y0 = float(np.interp(math.degrees(b.alpha0), ang, y0))
    if arrangement == "pair":
        return 1.0, 2.0 * Y0, 2.0 * b.C_0r
    return 0.5, Y0, b.C_0r


def equivalent_static_load(b: BearingData, axial_N, radial_N, arrangement: str):
    """ISO 76 equivalent static radial load P_0 = max(X_0 F_r + Y_0 F_a, F_r) [N] (scalars or
    arrays) and the static rating C_0 [N] it is compared with (2 C_0r for a face-to-face
    pair, rated as a double-row bearing)."""
    X0, Y0, C0 = iso76_factors(b, arrangement)
    return iso76_equivalent_load(X0, Y0, radial_N, axial_N), C0


def iso76_equivalent_load(X0, Y0, radial_N, axial_N):
    """P_0 = max(X_0 F_r + Y_0 F_a, F_r) [N]; numbers, numpy or xarray arrays."""
    return np.maximum(X0 * radial_N + Y0 * axial_N, radial_N)


MAX_LOAD_N = 1e9


def _check_load(field: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "expected a load in N") from None
    if not math.isfinite(x) or x < 0.0:
        raise InputError(field, value, "expected a finite load >= 0 N (axial: downward; radial: along +x)")
    if x > MAX_LOAD_N:  # the ball-set equilibrium turns to NaN far beyond any rating
        raise InputError(field, value, f"outside the plausible range 0 to {MAX_LOAD_N:g} N")
    return x


def equilibrium(bearing: BearingData, axial_N: float, radial_x_N: float, radial_y_N: float = 0.0,
                two_rows: int = 0) -> np.ndarray:
    """Inner-ring displacement (dx, dy, dz) [m] that balances the external load
    (radial_x_N, radial_y_N, −axial_N) [N] (signed; no input checking). For a deep-groove
    bearing dz stays 0 and the axial load is ignored (radial-only model)."""
    b = bearing
    F_ext = np.array([radial_x_N, radial_y_N, -axial_N if b.angular else 0.0])
    n = 3 if b.angular else 2
    preloaded = b.angular and two_rows and b.preload > 0.0
    if not np.any(F_ext):
        # unloaded: the centred ring balances (the only equilibrium when preloaded; with
        # clearance or no preload any position inside the free play would do)
        return np.zeros(3)
    # Displacement scale from one row of Z balls sharing the load at the nominal angle.
    F = float(np.linalg.norm(F_ext))
    Q_guess = F / (0.25 * b.Z)
    delta_n = (Q_guess / b.K_n) ** (2.0 / 3.0)
    scale = max(delta_n, 1e-7)
    # guess: ring moves along the load; a radial gap P_d/2 is crossed first
    direction = F_ext / F
    guess = direction * delta_n / max(math.sin(b.alpha0), 0.2) if b.angular else direction * (delta_n + 0.5 * b.P_d)
    F_scale = max(F, 1.0)

    def residual(u):
        d = np.zeros(3)
        d[:n] = u * scale
        f, _ = _ring_force(b, d, two_rows)
        return (f + F_ext)[:n] / F_scale

    best = None
    for method in ("hybr", "lm"):
        sol = root(residual, guess[:n] / scale, method=method, options={} if method == "hybr" else {"xtol": 1e-14})
        err = float(np.max(np.abs(residual(sol.x))))
        if best is None or err < best[1]:
            best = (sol.x, err)
        if err < 1e-9:
            break
    if best[1] > 1e-6:
        raise RuntimeError(f"bearing equilibrium not found for {b.name}: residual {best[1] * F_scale:.3g} N"
                           + (" (preloaded pair)" if preloaded else ""))
    d = np.zeros(3)
    d[:n] = best[0] * scale
    # a component at rounding level of the largest (1e-21 m across a 13 µm axial shift) is the
    # solver's noise where symmetry makes it zero: report it as the zero it is
    d[np.abs(d) < 1e-9 * np.max(np.abs(d))] = 0.0
    return d


def stiffness_matrix(bearing: BearingData, d, two_rows: int = 0, h: float = 1e-9) -> np.ndarray:
    """K = −∂f/∂d [N/m] (3×3, x y z) of the ball set at displacement d [m], central differences
    with step h [m]."""
    K = np.zeros((3, 3))
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fp, _ = _ring_force(bearing, np.asarray(d) + e, two_rows)
        fm, _ = _ring_force(bearing, np.asarray(d) - e, two_rows)
        K[:, k] = -(fp - fm) / (2.0 * h)
    return K


def _ball_state(b: BearingData, d, two_rows: int):
    """Per-ball loads [N] and contact angles [rad], shape (rows, Z), and ball azimuths [rad]."""
    rows = 2 if two_rows else 1
    q = np.zeros(rows * b.Z)
    _, r = _ring_force(b, d, two_rows, q)
    psi = 2.0 * np.pi * np.arange(b.Z) / b.Z
    angles = np.zeros((rows, b.Z))
    if b.angular:
        preload = b.preload if two_rows else 0.0
        d_r = d[0] * np.cos(psi) + d[1] * np.sin(psi)
        for row in range(rows):
            s = -1.0 if row == 0 else 1.0
            A1 = b.A * math.sin(b.alpha0) + s * d[2] + preload
            A2 = b.A * math.cos(b.alpha0) + d_r
            angles[row] = np.arctan2(A1, A2)
    return q.reshape(rows, b.Z), angles, psi, r


def calculate(name: str | BearingData, axial_N: float, radial_N: float, arrangement: str = "single") -> dict:
    """Static equilibrium of bearing `name` (a catalogue name or a BearingData) under axial_N [N] (downward, ≥ 0) and radial_N [N]
    (along +x, ≥ 0); arrangement "single" or "pair" (face-to-face pair with the catalogue
    preload, angular contact only).

    Returns a dict: bearing, arrangement, loads, ring displacement ring_dx_m / ring_dy_m /
    ring_dz_m, ball_azimuth_rad (Z), ball_load_N and contact_angle_rad (rows × Z),
    max_ball_load_N, contact_angle_max_ball_rad, max_hertz_pressure_Pa, hertz_limit_Pa
    (ISO 76, 4200 MPa), hertz_ok, equivalent_static_load_N (ISO 76 P_0), static_rating_N,
    static_safety_factor (C_0 / P_0), axial_stiffness_N_per_m, radial_stiffness_N_per_m,
    stiffness_matrix_N_per_m (3 × 3). Bad input raises InputError.
    """
    b = name if isinstance(name, BearingData) else get_bearing(name)
    if arrangement not in ARRANGEMENTS:
        raise InputError("arrangement", arrangement, "one of: " + ", ".join(ARRANGEMENTS))
    Fa = _check_load("axial_N", axial_N)
    Fr = _check_load("radial_N", radial_N)
    if not b.angular:
        if Fa > 0.0:
            raise InputError("axial_N", axial_N, f"{b.name} is modelled as radial-only (deep groove): give 0")
        if arrangement == "pair":
            raise InputError("arrangement", arrangement, f"{b.name} is a deep-groove bearing: only 'single'")
    two_rows = 1 if arrangement == "pair" else 0
    d = equilibrium(b, Fa, Fr, 0.0, two_rows)
    q, angles, psi, r = _ball_state(b, d, two_rows)
    K = stiffness_matrix(b, d, two_rows)
    i_max = np.unravel_index(int(np.argmax(q)), q.shape)
    q_max = float(q[i_max])
    p_max = b.C_p * q_max ** (1.0 / 3.0)
    P0, C0 = equivalent_static_load(b, Fa, Fr, arrangement)
    return {
        "bearing": b.name,
        "arrangement": arrangement,
        "axial_load_N": Fa,
        "radial_load_N": Fr,
        "ring_dx_m": float(d[0]),
        "ring_dy_m": float(d[1]),
        "ring_dz_m": float(d[2]),
        "ball_azimuth_rad": psi,
        "ball_load_N": q,
        "contact_angle_rad": angles,
        "max_ball_load_N": q_max,
        "contact_angle_max_ball_rad": float(angles[i_max]),
        "max_hertz_pressure_Pa": p_max,
        "hertz_limit_Pa": ISO76_PRESSURE_LIMIT,
        "hertz_ok": bool(p_max <= ISO76_PRESSURE_LIMIT),
        "equivalent_static_load_N": float(P0),
        "static_rating_N": C0,
        "static_safety_factor": float(C0 / P0) if P0 > 0.0 else math.inf,
        "axial_stiffness_N_per_m": float(K[2, 2]) if b.angular else None,  # radial-only model
        "radial_stiffness_N_per_m": float(K[0, 0]),
        "stiffness_matrix_N_per_m": K,
        "balls_loaded": int(np.count_nonzero(q > 0.0)),
    }


def _per_micron(stiffness):
    """N/m in N/µm; a stiffness the model does not have (a deep groove's axial) as text."""
    return "— (radial-only model)" if stiffness is None else stiffness * 1e-6


def format_table(result: dict):
    """A rich Table of a `calculate` result, in engineering units."""
    from rich.table import Table

    t = Table(title=f"{result['bearing']} ({result['arrangement']}): "
                    f"axial {result['axial_load_N']:.6g} N, radial {result['radial_load_N']:.6g} N")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_column("unit")
    rows = [
        ("ring displacement x", result["ring_dx_m"] * 1e6, "µm"),
        ("ring displacement z (up)", result["ring_dz_m"] * 1e6, "µm"),
        ("balls loaded", result["balls_loaded"], ""),
        ("max ball load", result["max_ball_load_N"], "N"),
        ("contact angle (max-loaded ball)", math.degrees(result["contact_angle_max_ball_rad"]), "°"),
        ("max Hertz pressure", result["max_hertz_pressure_Pa"] * 1e-6, "MPa"),
        ("ISO 76 limit", result["hertz_limit_Pa"] * 1e-6, "MPa"),
        ("equivalent static load P0", result["equivalent_static_load_N"], "N"),
        ("static safety factor C0/P0", result["static_safety_factor"], ""),
        ("axial stiffness", _per_micron(result["axial_stiffness_N_per_m"]), "N/µm"),
        ("radial stiffness", _per_micron(result["radial_stiffness_N_per_m"]), "N/µm"),
    ]
    for label, value, unit in rows:
        if isinstance(value, str):  # a quantity the model does not have: no unit
            t.add_row(label, value, "")
        else:
            t.add_row(label, f"{value + 0.0:.4g}", unit)  # + 0.0: a zero is never "-0"
    status = "[green]ok[/green]" if result["hertz_ok"] else "[red]over the ISO 76 limit[/red]"
    t.add_row("Hertz check", status, "")
    return t
