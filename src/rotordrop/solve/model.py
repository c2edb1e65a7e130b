"""Scenario -> Model: flat parameter array, initial state and tolerances for the kernel.

Everything geometric and physical is resolved here once (catalogue data, Hertz constants,
contact-law stiffness, ring rest positions, the initial state); the kernel only reads numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, root

from ..bearings.catalogue import BearingData
from ..errors import InputError
from ..physics.laws import CONTACT, FRICTION, impact_speed, palmgren_line_stiffness
from ..physics.rotor import amb_force_at_drop, initial_rotor_state
from ..scenario.checks import check_scenario
from ..scenario.schema import ContactLaw, FrictionLaw, Scenario, TouchdownBearing
from . import layout as L
from .kernel import EMPTY, evaluate


@dataclass
class BearingGeometry:
    """Resolved geometry of one touchdown bearing (SI), for outputs and checks."""

    name: str
    data: BearingData
    rows: int
    height: float
    pad_height: float
    radial_clearance: float
    axial_clearance: float
    slice_heights: np.ndarray
    balls: int


@dataclass
class Model:
    scenario: Scenario
    p: np.ndarray
    y0: np.ndarray
    atol: np.ndarray
    rtol: np.ndarray
    bearings: list[BearingGeometry] = field(default_factory=list)

    @property
    def gravity(self) -> np.ndarray:
        return self.p[[L.P_GX, L.P_GY, L.P_GZ]]


def _contact_params(law: ContactLaw, field_name: str, default_length: float, v_ref_default: float):
    n = 1.0 if law.law == "kelvin" else law.exponent
    if law.stiffness is None:
        if law.law != "palmgren_line":
            raise InputError(f"{field_name}.stiffness", None, f"required for the '{law.law}' law (N/m^{n:g})")
        k = palmgren_line_stiffness(default_length)
    else:  # in SI: the schema converted a string with its exponent-dependent unit
        k = float(law.stiffness)
    v_ref = law.reference_speed if law.reference_speed is not None else v_ref_default
    return CONTACT.block(law.law, k=k, n=n, c=law.damping, e=law.restitution, v_ref=v_ref,
                         d_max=law.damping_depth)


def _friction_params(f: FrictionLaw):
    return FRICTION.block(f.law, mu_d=f.mu_dynamic, mu_s=f.mu_static, v_eps=f.regularisation_speed,
                          v_s=f.stribeck_speed, v_st=f.stiction_speed, v_tr=f.transition_speed)


def _bearing_params(p, b: int, tb: TouchdownBearing, where: str, g: float) -> BearingGeometry:
    """Fill bearing b's parameter block (layout.B_*) from its scenario section."""
    o = L.pb(b)
    data = tb.data
    rows = 2 if tb.arrangement == "pair" else 1
    width = rows * data.B
    if tb.axial_contact and not data.angular and tb.support == "balls":
        raise InputError(f"{where}.axial_contact", True,
                         f"a deep-groove bearing ({tb.bearing}) carries no axial load on the ball-set model; "
                         "use an angular-contact bearing or axial_contact = false")
    p[o + L.B_AXIAL] = 1.0 if tb.axial_contact else 0.0
    p[o + L.B_SUPPORT] = L.SUPPORTS[tb.support]
    p[o + L.B_MB] = tb.ring_mass if tb.ring_mass is not None else rows * data.ring_mass
    p[o + L.B_JB] = tb.ring_inertia if tb.ring_inertia is not None else rows * (data.ring_inertia + data.ball_train_inertia)
    v_ref = impact_speed(g, tb.clearance.axial) if g > 0 else 0.1
    length = tb.contact_length if tb.contact_length is not None else width
    heights = _bore_params(p, o, tb, where, data, width, length, v_ref)
    pad = _face_params(p, o, tb, where, data, width, length, v_ref)
    _ball_set_params(p, o, tb, where, data, rows)
    _support_params(p, o, tb)
    return BearingGeometry(tb.bearing, data, rows, tb.position, pad, tb.clearance.radial,
                           tb.clearance.axial, heights, rows * data.Z)


def _bore_params(p, o, tb, where, data, width, length, v_ref) -> np.ndarray:
    """The radial bore contact (docs/model.md §5.1): clearance, journal radius, slice heights
    (returned) and the contact and friction law blocks."""
    cr = tb.clearance.radial
    p[o + L.B_CR] = cr
    p[o + L.B_RJ] = 0.5 * data.d - cr
    p[o + L.B_NS] = tb.slices
    heights = tb.position - 0.5 * width + (np.arange(tb.slices) + 0.5) * width / tb.slices
    p[o + L.B_HS:o + L.B_HS + tb.slices] = heights
    p[o + L.B_RC:o + L.B_RC + L.CONTACT_WIDTH] = _contact_params(tb.contact.radial, f"{where}.contact.radial", length, v_ref)
    p[o + L.B_RF:o + L.B_RF + L.FRICTION_WIDTH] = _friction_params(tb.friction.radial)
    return heights


def _face_params(p, o, tb, where, data, width, length, v_ref) -> float:
    """The pad on the ring face (docs/model.md §5.2): pad height (returned), gap, segments and
    the rings' friction-equivalent radii and weights, and the law blocks."""
    pad = tb.pad_height if tb.pad_height is not None else tb.position + 0.5 * width
    p[o + L.B_HPAD] = pad
    p[o + L.B_DA] = tb.clearance.axial
    p[o + L.B_NSEG] = tb.segments
    p[o + L.B_NRING] = tb.rings
    p[o + L.B_SEGPHASE] = tb.segment_phase
    r_i = 0.5 * data.d
    r_o = 0.5 * (tb.rib_diameter if tb.rib_diameter is not None else data.d1)
    if r_o <= r_i:
        raise InputError(f"{where}.rib_diameter", 2 * r_o, f"must exceed the bore {data.d} m")
    edges = np.linspace(r_i, r_o, tb.rings + 1)
    area = r_o**2 - r_i**2
    for m_ in range(tb.rings):
        a, c = edges[m_], edges[m_ + 1]
        # friction-equivalent radius of each sub-annulus, weighted by its area share
        p[o + L.B_RR + m_] = (2.0 / 3.0) * (c**3 - a**3) / (c**2 - a**2)
        p[o + L.B_RW + m_] = (c**2 - a**2) / area / tb.segments
    if tb.axial_contact:
        p[o + L.B_AC:o + L.B_AC + L.CONTACT_WIDTH] = _contact_params(tb.contact.axial, f"{where}.contact.axial", length, v_ref)
    p[o + L.B_AF:o + L.B_AF + L.FRICTION_WIDTH] = _friction_params(tb.friction.axial)
    return pad


def _ball_set_params(p, o, tb, where, data, rows) -> None:
    """The ball set (docs/model.md §8, docs/bearings.md) and the bearing drag torque (§7)."""
    if rows * data.Z > L.MAX_BALLS:
        raise InputError(f"{where}.bearing", tb.bearing, f"at most {L.MAX_BALLS} balls per bearing")
    p[o + L.B_Z] = data.Z
    p[o + L.B_A] = data.A
    p[o + L.B_ALPHA0] = data.alpha0
    p[o + L.B_KN] = data.K_n
    p[o + L.B_CBALL] = tb.ball_damping
    p[o + L.B_PD] = tb.internal_clearance if tb.internal_clearance is not None else data.P_d
    p[o + L.B_PRELOAD] = (tb.preload if tb.preload is not None else data.preload) if rows == 2 else 0.0
    p[o + L.B_TWOROWS] = 1.0 if rows == 2 else 0.0
    p[o + L.B_ANGULAR] = 1.0 if data.angular else 0.0
    p[o + L.B_GAMMA] = data.gamma
    p[o + L.B_CP] = data.C_p
    p[o + L.B_MUB] = tb.bearing_friction if tb.bearing_friction is not None else data.mu
    p[o + L.B_DBORE] = data.d
    p[o + L.B_CVISC] = tb.viscous_torque


def _support_params(p, o, tb) -> None:
    """The lumped support (docs/model.md §8) and the housing (§9)."""
    p[o + L.B_LKR] = tb.lumped.radial_stiffness
    p[o + L.B_LCR] = tb.lumped.radial_damping
    p[o + L.B_LKA] = tb.lumped.axial_stiffness
    p[o + L.B_LCA] = tb.lumped.axial_damping
    p[o + L.B_HFIXED] = 1.0 if tb.housing.fixed else 0.0
    p[o + L.B_MH] = tb.housing.mass
    p[o + L.B_KWR] = tb.housing.radial_stiffness
    p[o + L.B_CWR] = tb.housing.radial_damping
    p[o + L.B_KWA] = tb.housing.axial_stiffness
    p[o + L.B_CWA] = tb.housing.axial_damping


def _support_force(p, b, d):
    """Support force on the ring of bearing b for a ring displacement d from the housing.

    Read from the kernel itself, so the support laws exist once: with the rotor levitated (far
    from the ring) and nothing moving, the ring's acceleration is F_support / m_b + g."""
    o = L.pb(b)
    s = L.sb(b)
    q = p.copy()
    q[o + L.B_RESTX:o + L.B_RESTZ + 1] = 0.0
    y = np.zeros(L.N_STATES)
    y[s + L.XB:s + L.ZB + 1] = d
    dy = np.zeros_like(y)
    evaluate(0.0, y, q, dy, EMPTY)
    g = q[[L.P_GX, L.P_GY, L.P_GZ]]
    f = q[o + L.B_MB] * (dy[s + L.VXB:s + L.VZB + 1] - g)
    if q[o + L.B_AXIAL] <= 0.5:
        f[2] = 0.0  # no axial ring DOF: its weight goes straight to the housing
    return f


def _ring_rest_offset(p, b, gvec, where: str) -> np.ndarray:
    """Ring displacement at which its support carries its weight (the 'rest position')."""
    o = L.pb(b)
    if int(p[o + L.B_SUPPORT]) == L.SUPPORT_RIGID:
        return np.zeros(3)
    weight = p[o + L.B_MB] * np.asarray(gvec)
    has_axial = p[o + L.B_AXIAL] > 0.5
    if not has_axial:
        weight = weight.copy()
        weight[2] = 0.0
    if np.allclose(weight, 0.0):
        # unloaded ring: its rest is the centre (a preloaded pair is symmetric too)
        return np.zeros(3)
    # along gravity first (a 1-D root: a spring-like support's radial stiffness vanishes at
    # the centre, which stalls a multi-dimensional solver there), then polish in 3-D
    gdir = weight / np.linalg.norm(weight)
    idx = [0, 1, 2] if has_axial else [0, 1]
    scale = max(1.0, np.linalg.norm(weight))

    def along(s_):
        return float(np.dot(_support_force(p, b, s_ * gdir) + weight, gdir))

    lo, hi = 0.0, 0.5 * p[o + L.B_PD] + 1e-6
    while along(hi) > 0.0:
        lo, hi = hi, 2.0 * hi
        if hi > 1e-2:
            raise InputError(f"{where}.support", "", "the inner ring's support cannot carry its weight")
    d = brentq(along, lo, hi, xtol=1e-15) * gdir

    def residual(v):
        dd = np.zeros(3)
        dd[idx] = v
        return (_support_force(p, b, dd) + weight)[idx] / scale

    if np.max(np.abs(residual(d[idx]))) > 1e-9:
        sol = root(residual, d[idx], method="hybr", options={"xtol": 1e-13})
        if sol.success and np.max(np.abs(residual(sol.x))) < np.max(np.abs(residual(d[idx]))):
            d[idx] = sol.x
    if np.max(np.abs(residual(d[idx]))) > 1e-6:
        raise InputError(f"{where}.support", "", "could not find the inner ring's rest position on its support")
    return d


def build_model(scenario: Scenario) -> Model:
    """Resolve a Scenario into the kernel's arrays (the cross-field checks first)."""
    check_scenario(scenario)
    p = np.zeros(L.N_PARAMS)
    env = scenario.environment
    gdir = np.asarray(env.gravity_direction, dtype=float)  # finite and non-zero (schema)
    gvec = env.gravity * gdir / np.linalg.norm(gdir)
    p[[L.P_GX, L.P_GY, L.P_GZ]] = gvec
    rotor = scenario.rotor
    p[L.P_MASS] = rotor.mass
    p[L.P_JP] = rotor.polar_inertia
    p[L.P_JT] = rotor.transverse_inertia
    bearings = [
        _bearing_params(p, 0, scenario.upper, "upper", env.gravity),
        _bearing_params(p, 1, scenario.lower, "lower", env.gravity),
    ]
    for b, where in enumerate(("upper", "lower")):
        o = L.pb(b)
        p[o + L.B_RESTX:o + L.B_RESTZ + 1] = _ring_rest_offset(p, b, gvec, where)

    state = initial_rotor_state(scenario)
    p[L.P_EU] = state.eccentricity
    p[L.P_PHIU] = rotor.unbalance.phase
    p[L.P_CHI] = state.couple_angle
    p[L.P_PHICHI] = state.couple_phase
    p[L.P_DRAG] = scenario.drop.drag_coefficient
    p[L.P_DRIVE] = scenario.drop.drive_torque
    p[L.P_AMB_TAU] = scenario.drop.amb_decay_time
    p[[L.P_AMB_FX, L.P_AMB_FY, L.P_AMB_FZ, L.P_AMB_MX, L.P_AMB_MY]] = amb_force_at_drop(scenario, state, gvec)

    y0 = np.zeros(L.N_STATES)
    y0[:L.N_ROTOR] = state.y
    _check_no_initial_contact(y0, p, bearings)
    return Model(scenario, p, y0, *_tolerances(scenario, p), bearings)


def _check_no_initial_contact(y0, p, bearings):
    obs = np.zeros(L.N_OBS)
    evaluate(0.0, y0, p, np.zeros_like(y0), obs)
    for b, (name, geo) in enumerate(zip(L.BEARING_NAMES, bearings)):
        pen_r = obs[b * L.NOB + L.O_PENRAD]
        if pen_r >= 0.0:
            raise InputError(
                f"{name}.clearance.radial", geo.radial_clearance,
                f"the rotor already touches the {name} bore at t = 0 (its orbit there reaches "
                f"{(pen_r + geo.radial_clearance) * 1e3:.3f} mm); allowed: a clearance larger than the "
                "initial orbit — reduce eccentric.angle or the unbalance, or move the bearing closer to the CoM")
        pen_a = obs[b * L.NOB + L.O_PENAX]
        if math.isfinite(pen_a) and pen_a >= 0.0:
            raise InputError(f"{name}.clearance.axial", geo.axial_clearance,
                             f"the pad already touches the {name} ring face at t = 0; allowed: a clearance "
                             "larger than the pad's initial tilt drop")


def _contact_radius(p, b: int) -> float:
    """Largest radius from the spin axis at which bearing b's contacts slip (m)."""
    o = L.pb(b)
    pad = p[o + L.B_RR:o + L.B_RR + int(p[o + L.B_NRING])] if p[o + L.B_AXIAL] > 0.5 else []
    return max([p[o + L.B_RJ], *pad])


def _tolerances(scenario: Scenario, p) -> tuple[np.ndarray, np.ndarray]:
    """Absolute and relative tolerance per state: lengths at solver.atol, other states scaled
    to the same size, the spins by the slip their error makes (solver.slip_atol)."""
    a = scenario.solver.atol
    lever = 0.1  # m: an angle error of a/lever moves a bearing plane by about a
    atol = np.empty(L.N_STATES)
    atol[[L.X, L.Y, L.Z]] = a
    atol[[L.THX, L.THY]] = a / lever
    atol[L.PHI] = 1e3 * a / lever
    atol[[L.VX, L.VY, L.VZ]] = a * 1e3
    atol[[L.WX, L.WY]] = a * 1e3 / lever
    for b in range(L.N_BEARINGS):
        s = L.sb(b)
        atol[s + np.array([L.XB, L.YB, L.ZB, L.XH, L.YH, L.ZH])] = a
        atol[s + np.array([L.VXB, L.VYB, L.VZB, L.VXH, L.VYH, L.VZH])] = a * 1e3
        atol[s + L.PSIC] = 1e3 * a / lever
    atol[L.Q0:] = 1.0
    rtol = np.full(L.N_STATES, scenario.solver.rtol)
    spins = [L.OMEGA] + [L.sb(b) + L.WB for b in range(L.N_BEARINGS)]
    slip = scenario.solver.slip_atol
    if slip is None:
        atol[spins] = 1e3 * a / lever
    else:  # absolute, from the slip their error makes at the contact radius (docs/solver.md §5)
        radii = [_contact_radius(p, b) for b in range(L.N_BEARINGS)]
        atol[spins] = [slip / max(radii)] + [slip / r for r in radii]
        rtol[spins] = 0.0
    return atol, rtol
