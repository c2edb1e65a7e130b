"""The right-hand side, written once as plain scalar numba code.

`evaluate(t, state, p, dy, obs)` fills the state derivative `dy` and, when `obs` is non-empty,
the observables of one output sample (forces, penetrations, ball loads, energies). Both come
from the same lines, so what is plotted is what was integrated. It is a pure function of its
arrays: layouts in `layout.py`, parameters built by `model.py`, equations in docs/model.md
§2–10. Under NUMBA_DISABLE_JIT=1 the same code runs uncompiled (the benchmark baseline;
tests/test_validation.py runs it uncompiled in-process as the reference); `evaluate.py_func`
alone runs only evaluate's own lines uncompiled and calls its parts compiled.

It is read in parts, each a function inlined into `evaluate` (`inline="always"`: one compiled
body) that returns tuples of scalars (no allocation). Per bearing: `ring_state`, then
`bore_contact` (§5.1) and `face_contact` (§5.2), which share the friction rule
`contact_friction` and `add_point_load` (§5.3); the support, `ball_support` or
`lumped_support` (§8); `ring_spin` and `ring_translation` (§7); `housing_motion` (§9). Then
the rotor (§2) with `amb_load` (§4) and `unbalance_load` (§2.1). Running sums (the rotor's
load, the energies) are handed through the parts and returned, so every sum adds its terms in
the same order as before the split (the results are bit-identical to the one-function
kernel). The contacts' and the lumped support's elastic potentials are summed only when
observing: the derivative does not use them, and their powers were 15 % of its time in a
whirl. Hertz exponents 1.5 and 2.5 go through a square root (`laws.power`), not pow.

Numba gives every array handed to an inlined part a reference-count pair (an atomic
increment and decrement). It prunes the pair when the part is done with the array before it
loops or branches around a call; otherwise the pair stays, ~1 % of the right-hand side's
time per pair on the presets. So the parts read their parameters first where they can, the
support dispatch stays in `evaluate`, and only the two contact loops (which read their law
blocks per element) keep a pair each.

Kinematics (docs/model.md §5.3): each contact is one spatial point; the rotor's material point
there moves at v + ω_r × r, r the arm from the CoM and ω_r = (θ̇x, θ̇y, 0) + Ω ê₃ the rotor's
whole angular velocity about its tilted spin axis ê₃ = (θy, −θx, 1); the ring's at
v_b + ω_b ẑ × q, q from the ring centre. Forces take their moments with the same arms, and the
spin is driven by the moment about ê₃. The pad's elastic force is the gradient of the
penetration field's potential (no spin work); its damping and all friction act at the
material points. So every contact's power is exactly F·(relative velocity) and the energy
audit closes to integration accuracy (docs/model.md §5.4).

Tuples handed between the parts (SI units):
  pose        rotor (x, y, z, θx, θy)
  motion      rotor (vx, vy, vz, ω_r,x, ω_r,y, Ω): its velocity and whole angular velocity
  ring        inner ring (x_b, y_b, z_b, vx_b, vy_b, vz_b, ω_b), frozen DOFs read as zero
  rotor_load  on the rotor: the resultant (Fx, Fy, Fz), its moment (Mx, My) about the CoM and
              the moment M·ê₃ about the spin axis
  ring_load   the contacts' force (Fx, Fy, Fz) on the ring and their z torque about its centre
  seen        observed sums of one bearing: normal force on the ring (x, y from the bore, z
              from the pad), friction force on the rotor (x, y, z), Σ F_n·|slip|
  tally       one contact of one bearing: (damping power, friction power, deepest penetration)
"""

import math

import numba
import numpy as np

from ..physics.ballset import ball_set_load
from ..physics.laws import (
    contact_force_block,
    contact_potential_block,
    friction_coefficient_block,
    power,
)

# fmt: off
from .layout import (
    B_A, B_AC, B_AF, B_ALPHA0, B_ANGULAR, B_AXIAL, B_CBALL, B_CP, B_CR, B_CVISC, B_CWA, B_CWR,
    B_DA, B_DBORE, B_GAMMA, B_HFIXED, B_HPAD, B_HS, B_JB, B_KN, B_KWA, B_KWR, B_LCA, B_LCR, B_LKA,
    B_LKR, B_MB, B_MH, B_MUB, B_NRING, B_NS, B_NSEG, B_PD, B_PRELOAD, B_RC, B_RESTX, B_RESTY,
    B_RESTZ, B_RF, B_RJ, B_RR, B_RW, B_SEGPHASE, B_SUPPORT, B_TWOROWS, B_Z, D_CONTACT_AXIAL,
    D_CONTACT_RADIAL, D_DRAG, D_FRICTION_AXIAL, D_FRICTION_RADIAL, D_SUPPORT, MAX_BALLS,
    N_BEARINGS, NOB, NPB, NPG, NQB, NSB, O_BALLS, O_CAX, O_CRAD, O_FAX, O_FFRIC, O_FFZ, O_FRAD,
    O_HAX, O_HRAD, O_KE, O_PE, O_PENAX, O_PENRAD, O_PFRIC, O_PMAX, O_QMAX, O_SLIP, O_SUPA, O_SUPR,
    OMEGA, P_AMB_FX, P_AMB_FY, P_AMB_FZ, P_AMB_MX, P_AMB_MY, P_AMB_TAU, P_CHI, P_DRAG, P_DRIVE, P_EU, P_GX, P_GY,
    P_GZ, P_JP, P_JT, P_MASS, P_PHICHI, P_PHIU, PHI, PSIC, Q0, S0, SUPPORT_BALLS, SUPPORT_LUMPED,
    SUPPORT_RIGID, THX, THY, VX, VXB, VXH, VY, VYB, VYH, VZ, VZB, VZH, W_AMB, W_BALLTRAIN,
    W_DRIVE, W_UNBALANCE, WB, WX, WY, XB, XH, YB, YH, ZB, ZH, X, Y, Z,
)
# fmt: on

TWO_PI = 2.0 * math.pi
SPIN_REGULARISATION = 1.0  # rad/s: tanh width of the bearing drag torque's sign
NO_CONTACT = -1.0e9  # deepest penetration before any element is looked at
EMPTY = np.zeros(0)  # for Python callers; compiled code makes its own (globals are read-only)

#: a part of `evaluate`: compiled into its caller's body
inlined = numba.njit(cache=True, inline="always")


# ---- geometry ------------------------------------------------------------------------------
@inlined
def cross(ax, ay, az, bx, by, bz):
    """a × b."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@inlined
def rotor_point_velocity(motion, rx, ry, rz):
    """Velocity of the rotor's material point at arm r from the CoM: v + ω_r × r, with the
    rotor's whole angular velocity ω_r (docs/model.md §5.3)."""
    vx, vy, vz, owx, owy, om = motion
    cx, cy, cz = cross(owx, owy, om, rx, ry, rz)
    return vx + cx, vy + cy, vz + cz


@inlined
def spin_moment(thx, thy, mx, my, mz):
    """Component of the moment M along the tilted spin axis ê₃ = (θy, −θx, 1): what drives Ω."""
    return thy * mx - thx * my + mz


# ---- one contact point (docs/model.md §5.3) ------------------------------------------------
@inlined
def contact_friction(p, law, fn, sx, sy, sz):
    """Friction at one contact point: μ(|s|) of the friction law block at p[law] and the force
    −μ F_n s/|s| on the rotor (zero for |s| ≤ 1e-15 m/s; the ring takes the opposite), s the
    tangential slip of the rotor's material point over the ring's. Returns (fx, fy, fz, |s|, μ)."""
    slip = math.sqrt(sx * sx + sy * sy + sz * sz)
    mu = friction_coefficient_block(p, law, slip)
    if slip > 1.0e-15:
        g = -mu * fn / slip
        return g * sx, g * sy, g * sz, slip, mu
    return 0.0, 0.0, 0.0, slip, mu


@inlined
def add_point_load(
    rotor_load, ring_load, force, moment, elastic_mx, elastic_my, thx, thy, ring_torque
):
    """One contact point's `force` on the rotor into both bodies' loads: the rotor takes it with
    its `moment` about the CoM (plus, for the pad, the elastic moment −∂V/∂θ, which does no
    spin work), the ring takes −force and the z torque `ring_torque` about its centre."""
    fx, fy, fz = force
    mx, my, mz = moment
    rfx, rfy, rfz, rmx, rmy, rms = rotor_load
    bfx, bfy, bfz, bmz = ring_load
    return (
        (
            rfx + fx,
            rfy + fy,
            rfz + fz,
            rmx + elastic_mx + mx,
            rmy + elastic_my + my,
            rms + spin_moment(thx, thy, mx, my, mz),
        ),
        (bfx - fx, bfy - fy, bfz - fz, bmz + ring_torque),
    )


@inlined
def add_seen(seen, nx, ny, nz, ffx, ffy, ffz, slip_weight):
    """`seen` plus one contact point's observed terms (see the module docstring)."""
    s_nx, s_ny, s_nz, s_fx, s_fy, s_fz, s_slip = seen
    return s_nx + nx, s_ny + ny, s_nz + nz, s_fx + ffx, s_fy + ffy, s_fz + ffz, s_slip + slip_weight


# ---- rotor – inner-ring contacts (docs/model.md §5) ----------------------------------------
@inlined
def bore_contact(p, o, pose, motion, ring, rotor_load, potential, want):
    """Radial bore contact of the bearing at p[o]: N_s slices over the ring width
    (docs/model.md §5.1), each F_n/N_s along −n at one spatial point of the journal surface,
    with its friction in the tangent plane (circumferential and axial). Returns rotor_load,
    ring_load (started here), potential, the bore's tally and its seen sums."""
    x, y, _, thx, thy = pose
    xb, yb, _, vxb, vyb, vzb, wb = ring
    ring_load = (0.0, 0.0, 0.0, 0.0)
    seen = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    p_damping = 0.0
    p_friction = 0.0
    deepest = NO_CONTACT
    slices = int(p[o + B_NS])
    clearance = p[o + B_CR]
    journal_radius = p[o + B_RJ]
    for k in range(slices):
        h = p[o + B_HS + k]
        ex = x + h * thy - xb
        ey = y - h * thx - yb
        r = math.sqrt(ex * ex + ey * ey)
        delta = r - clearance
        if delta > deepest:
            deepest = delta
        if delta <= 0.0:
            continue
        nx = ex / r
        ny = ey / r
        # one spatial contact point on the journal surface (docs/model.md §5.3): from the
        # CoM along the tilted axis to the slice, then R_j n; for the ring the same point
        # is (r + R_j) n from its centre
        arx = h * thy + journal_radius * nx
        ary = -h * thx + journal_radius * ny
        rq = r + journal_radius
        pvx, pvy, pvz = rotor_point_velocity(motion, arx, ary, h)
        svx = pvx - (vxb - wb * rq * ny)
        svy = pvy - (vyb + wb * rq * nx)
        svz = pvz - vzb
        ddot = svx * nx + svy * ny  # the approach rate, = d|e_s|/dt exactly
        fn, fel = contact_force_block(p, o + B_RC, delta, ddot)
        fn /= slices
        fel /= slices
        if want:  # the potential is an observable: unused by the derivative
            potential += contact_potential_block(p, o + B_RC, delta) / slices
        # friction from the tangential slip: circumferential and axial
        ffx, ffy, ffz, slip, mu = contact_friction(
            p, o + B_RF, fn, svx - ddot * nx, svy - ddot * ny, svz
        )
        fx = -fn * nx + ffx
        fy = -fn * ny + ffy
        rotor_load, ring_load = add_point_load(
            rotor_load,
            ring_load,
            (fx, fy, ffz),
            cross(arx, ary, h, fx, fy, ffz),
            0.0,
            0.0,
            thx,
            thy,
            rq * (ny * fx - nx * fy),
        )
        p_damping += (fn - fel) * ddot
        p_friction += mu * fn * slip
        if want:
            seen = add_seen(seen, fn * nx, fn * ny, 0.0, ffx, ffy, ffz, fn * slip)
    return rotor_load, ring_load, potential, (p_damping, p_friction, deepest), seen


@inlined
def face_contact(p, o, pose, motion, ring, rotor_load, ring_load, potential, seen, want):
    """Axial face contact of the bearing at p[o]: the pad on the inner-ring face
    (docs/model.md §5.2), N_ring rings of N_ψ segments. The damping part of each normal force
    and the friction act at the material point; the elastic part is the gradient of the
    penetration field's potential (§5.4). Returns rotor_load, ring_load, potential, the pad's
    tally and `seen` with the pad's terms added."""
    x, y, z, thx, thy = pose
    xb, yb, zb, vxb, vyb, vzb, wb = ring
    p_damping = 0.0
    p_friction = 0.0
    deepest = NO_CONTACT
    pad_height = p[o + B_HPAD]
    gap = p[o + B_DA]
    segments = int(p[o + B_NSEG])
    pcx = x + pad_height * thy - xb  # pad centre relative to the ring centre
    pcy = y - pad_height * thx - yb
    c_step = math.cos(TWO_PI / segments)
    s_step = math.sin(TWO_PI / segments)
    c_first = math.cos(TWO_PI * p[o + B_SEGPHASE] / segments)
    s_first = math.sin(TWO_PI * p[o + B_SEGPHASE] / segments)
    tilt = math.sqrt(thx * thx + thy * thy)
    for i_ring in range(int(p[o + B_NRING])):
        rk = p[o + B_RR + i_ring]
        weight = p[o + B_RW + i_ring]
        # no segment of this ring can touch: skip the loop (not when observing, so
        # the reported gap is the segments' own)
        if not want and zb - z - gap + rk * tilt <= 0.0:
            continue
        cos_k = c_first
        sin_k = s_first
        for k in range(segments):
            if k > 0:  # segment azimuths by rotation, not trig
                cos_next = cos_k * c_step - sin_k * s_step
                sin_k = sin_k * c_step + cos_k * s_step
                cos_k = cos_next
            delta = zb - (z - thy * rk * cos_k + thx * rk * sin_k) - gap
            if delta > deepest:
                deepest = delta
            if delta <= 0.0:
                continue
            # one spatial contact point (docs/model.md §5.3): from the CoM to the pad
            # point, and the same point from the ring centre
            arx = pad_height * thy + rk * cos_k
            ary = -pad_height * thx + rk * sin_k
            arz = pad_height - thy * rk * cos_k + thx * rk * sin_k
            qx = pcx + rk * cos_k
            qy = pcy + rk * sin_k
            pvx, pvy, pvz = rotor_point_velocity(motion, arx, ary, arz)
            # the damping acts on the material approach rate; the elastic force is the
            # gradient of the penetration field's potential (docs/model.md §5.4)
            ddot = vzb - pvz
            fn, fel = contact_force_block(p, o + B_AC, delta, ddot)
            fn *= weight
            fel *= weight
            if want:
                potential += weight * contact_potential_block(p, o + B_AC, delta)
            # friction from the in-plane slip (the normal is z)
            ffx, ffy, _, slip, mu = contact_friction(
                p, o + B_AF, fn, pvx - (vxb - wb * qy), pvy - (vyb + wb * qx), 0.0
            )
            # elastic part: −∂V/∂θ of the penetration field, no spin work; damping and
            # friction: forces at the material point
            rotor_load, ring_load = add_point_load(
                rotor_load,
                ring_load,
                (ffx, ffy, fn),
                cross(arx, ary, arz, ffx, ffy, fn - fel),
                rk * sin_k * fel,
                -rk * cos_k * fel,
                thx,
                thy,
                qy * ffx - qx * ffy,
            )
            p_damping += (fn - fel) * ddot
            p_friction += mu * fn * slip
            if want:
                seen = add_seen(seen, 0.0, 0.0, fn, ffx, ffy, 0.0, fn * slip)
    return rotor_load, ring_load, potential, (p_damping, p_friction, deepest), seen


# ---- inner ring, support and housing (docs/model.md §7–9) ----------------------------------
@inlined
def ring_state(state, s, support, has_axial):
    """The ring tuple of the bearing whose state block starts at s. Frozen degrees of freedom
    read as zero whatever the state holds (a solver's finite-difference probe may perturb
    them): all translations on a rigid support, z_b without an axial contact."""
    xb, yb, zb = state[s + XB], state[s + YB], state[s + ZB]
    vxb, vyb, vzb = state[s + VXB], state[s + VYB], state[s + VZB]
    if support == SUPPORT_RIGID:
        xb = yb = zb = vxb = vyb = vzb = 0.0
    elif not has_axial:
        zb = vzb = 0.0
    return xb, yb, zb, vxb, vyb, vzb, state[s + WB]


@inlined
def housing_state(state, s, fixed):
    """The housing's (x_h, y_h, z_h, vx_h, vy_h, vz_h); a fixed one (or a rigid support) reads
    as zero whatever the state holds."""
    xh, yh, zh = state[s + XH], state[s + YH], state[s + ZH]
    vxh, vyh, vzh = state[s + VXH], state[s + VYH], state[s + VZH]
    if fixed:
        xh = yh = zh = vxh = vyh = vzh = 0.0
    return xh, yh, zh, vxh, vyh, vzh


@inlined
def ring_in_housing(p, o, ring, housing):
    """The ring's displacement relative to the housing, from the support's rest position
    (docs/model.md §7), and its rate: where the support is evaluated."""
    rest_x, rest_y, rest_z = p[o + B_RESTX], p[o + B_RESTY], p[o + B_RESTZ]
    xb, yb, zb, vxb, vyb, vzb, _ = ring
    xh, yh, zh, vxh, vyh, vzh = housing
    return (
        xb + rest_x - xh,
        yb + rest_y - yh,
        zb + rest_z - zh,
        vxb - vxh,
        vyb - vyh,
        vzb - vzh,
    )


@inlined
def lumped_support(k_radial, c_radial, k_axial, c_axial, has_axial, rel, potential, want):
    """Nonlinear spring-damper between ring and housing (docs/model.md §8): radial
    F = max(K_r δ^1.5 + C_r δ̇, 0) along the radial displacement, axial
    −sign(δ_z) K_a |δ_z|^1.5 − C_a δ̇_z with an axial DOF; potential K δ^2.5/2.5. `rel` is the
    ring's displacement and velocity relative to the housing. Returns the force on the ring,
    potential, the damping power and |F_radial| + |F_axial| (P of the drag torque)."""
    dxr, dyr, dzr, dvx, dvy, dvz = rel
    fsx = 0.0
    fsy = 0.0
    fsz = 0.0
    p_damping = 0.0
    load = 0.0
    dr = math.sqrt(dxr * dxr + dyr * dyr)
    if dr > 0.0:
        nx = dxr / dr
        ny = dyr / dr
        rdot = dvx * nx + dvy * ny
        fel = k_radial * power(dr, 1.5)
        fr = max(fel + c_radial * rdot, 0.0)
        fsx = -fr * nx
        fsy = -fr * ny
        if want:
            potential += k_radial * power(dr, 2.5) / 2.5
        p_damping += (fr - fel) * rdot
        load += fr
    if has_axial:
        adz = abs(dzr)
        fel = k_axial * power(adz, 1.5)
        fsz = -math.copysign(fel, dzr) - c_axial * dvz
        if want:
            potential += k_axial * power(adz, 2.5) / 2.5
        p_damping += c_axial * dvz * dvz
        load += abs(fsz)
    return fsx, fsy, fsz, potential, p_damping, load


@inlined
def ball_support(p, o, rel, psi_c, wb, ball_loads):
    """The quasi-static ball set between ring and housing (docs/model.md §8, physics/ballset.py),
    its train at ψ̇_c = ω_b (1 − γ)/2; `ball_loads` receives Q_j (empty: not stored). Returns
    (force on the ring, potential, damping power, ball-train power ∂V/∂ψ_c·ψ̇_c, P of the drag
    torque, largest ball load, ψ̇_c)."""
    psidot = wb * (1.0 - p[o + B_GAMMA]) * 0.5
    dxr, dyr, dzr, dvx, dvy, dvz = rel
    fsx, fsy, fsz, vball, p_damping, p_train, load, qmax = ball_set_load(
        dxr,
        dyr,
        dzr,
        dvx,
        dvy,
        dvz,
        psi_c,
        psidot,
        int(p[o + B_Z]),
        p[o + B_A],
        p[o + B_ALPHA0],
        p[o + B_KN],
        p[o + B_CBALL],
        p[o + B_PD],
        p[o + B_PRELOAD],
        int(p[o + B_TWOROWS]),
        int(p[o + B_ANGULAR]),
        ball_loads,
    )
    return (fsx, fsy, fsz), vball, p_damping, p_train, load, qmax, psidot


@inlined
def bearing_drag_torque(p, o, load, wb):
    """Bearing drag torque μ·P·d/2 (SKF's simplified model; its sign smoothed by a tanh of width
    SPIN_REGULARISATION) plus a viscous part c_visc ω_b (docs/model.md §7)."""
    return (
        p[o + B_MUB] * load * 0.5 * p[o + B_DBORE] * math.tanh(wb / SPIN_REGULARISATION)
        + p[o + B_CVISC] * wb
    )


@inlined
def ring_spin(dy, s, p, o, ring_torque, load, wb, psidot, kinetic):
    """The ring's spin (docs/model.md §7): the contacts' z torque against the drag torque, and
    the ball train's angle. Writes dy; returns the drag power and kinetic."""
    jb = p[o + B_JB]
    mdrag = bearing_drag_torque(p, o, load, wb)
    dy[s + WB] = (ring_torque - mdrag) / jb
    dy[s + PSIC] = psidot
    return mdrag * wb, kinetic + 0.5 * jb * wb * wb


@inlined
def ring_translation(
    dy, s, p, o, support, has_axial, ring, ring_load, support_force, gravity, kinetic, potential
):
    """The ring's translations (docs/model.md §7) into dy. Returns kinetic, potential and the
    force into the housing: on a rigid support the ring is the housing and carries the contact
    forces and its weight straight to it; otherwise the balls push the outer ring with −F_support
    (without an axial ring DOF the axial contact forces go straight through)."""
    xb, yb, zb, vxb, vyb, vzb, _ = ring
    fbx, fby, fbz, _ = ring_load
    fsx, fsy, fsz = support_force
    gx, gy, gz = gravity
    mb = p[o + B_MB]
    if support == SUPPORT_RIGID:
        for i in (XB, YB, ZB, VXB, VYB, VZB):
            dy[s + i] = 0.0
        return kinetic, potential, (fbx + mb * gx, fby + mb * gy, fbz + mb * gz)
    dy[s + XB] = vxb
    dy[s + YB] = vyb
    dy[s + VXB] = (fbx + fsx) / mb + gx
    dy[s + VYB] = (fby + fsy) / mb + gy
    if has_axial:
        dy[s + ZB] = vzb
        dy[s + VZB] = (fbz + fsz) / mb + gz
    else:
        dy[s + ZB] = 0.0
        dy[s + VZB] = 0.0
    kinetic += 0.5 * mb * (vxb * vxb + vyb * vyb + vzb * vzb)
    potential -= mb * (gx * xb + gy * yb + gz * zb)
    return kinetic, potential, (-fsx, -fsy, -fsz if has_axial else fbz + mb * gz)


@inlined
def housing_motion(dy, s, p, o, fixed, housing, into_housing, gravity, kinetic, potential):
    """The housing (docs/model.md §9): fixed, or a mass m_h on springs K_w, C_w measured from
    its rest position under the weight of housing and ring; its states' derivatives into dy.
    Returns kinetic, potential, the damper power and the force on the foundation (the load
    cell): what goes into a fixed housing, the spring force −S of one on springs."""
    if fixed:
        for i in (XH, YH, ZH, VXH, VYH, VZH):
            dy[s + i] = 0.0
        return kinetic, potential, 0.0, into_housing
    xh, yh, zh, vxh, vyh, vzh = housing
    hfx, hfy, hfz = into_housing
    gx, gy, gz = gravity
    mh = p[o + B_MH]
    mt = mh + p[o + B_MB]
    # spring force on the housing, measured from its rest position under gravity
    sx = -p[o + B_KWR] * xh - p[o + B_CWR] * vxh - mt * gx
    sy = -p[o + B_KWR] * yh - p[o + B_CWR] * vyh - mt * gy
    sz = -p[o + B_KWA] * zh - p[o + B_CWA] * vzh - mt * gz
    dy[s + XH] = vxh
    dy[s + YH] = vyh
    dy[s + ZH] = vzh
    dy[s + VXH] = (hfx + sx) / mh + gx
    dy[s + VYH] = (hfy + sy) / mh + gy
    dy[s + VZH] = (hfz + sz) / mh + gz
    kinetic += 0.5 * mh * (vxh * vxh + vyh * vyh + vzh * vzh)
    potential += (
        0.5 * p[o + B_KWR] * (xh * xh + yh * yh)
        + 0.5 * p[o + B_KWA] * zh * zh
        + mt * (gx * xh + gy * yh + gz * zh)
        - mh * (gx * xh + gy * yh + gz * zh)
    )
    p_damping = p[o + B_CWR] * (vxh * vxh + vyh * vyh) + p[o + B_CWA] * vzh * vzh
    return kinetic, potential, p_damping, (-sx, -sy, -sz)


@inlined
def store_dissipation(dy, q, bore, face, p_support):
    """One bearing's dissipated powers (docs/model.md §10) into its quadratures at dy[q]."""
    dy[q + D_CONTACT_AXIAL] = face[0]
    dy[q + D_CONTACT_RADIAL] = bore[0]
    dy[q + D_FRICTION_AXIAL] = face[1]
    dy[q + D_FRICTION_RADIAL] = bore[1]
    dy[q + D_SUPPORT] = p_support


@inlined
def store_bearing_observables(
    obs, ob, p, o, support, has_axial, bore, face, seen, qmax, foundation, support_force
):
    """One bearing's observables (docs/outputs.md) into obs[ob:ob + NOB]."""
    c_p = p[o + B_CP]  # parameters first: the array is then dead before any branch
    _, p_friction_bore, pen_rad = bore
    _, p_friction_face, pen_ax = face
    nrx, nry, fax, ffx, ffy, ffz, slip_weight = seen
    hfx, hfy, hfz = foundation
    obs[ob + O_FAX] = fax
    obs[ob + O_FRAD] = math.sqrt(nrx * nrx + nry * nry)
    obs[ob + O_FFRIC] = math.sqrt(ffx * ffx + ffy * ffy + ffz * ffz)
    obs[ob + O_FFZ] = ffz
    obs[ob + O_PFRIC] = p_friction_face + p_friction_bore
    total = fax + math.sqrt(nrx * nrx + nry * nry)
    obs[ob + O_SLIP] = slip_weight / total if total > 0.0 else 0.0
    obs[ob + O_CAX] = 1.0 if pen_ax > 0.0 else 0.0
    obs[ob + O_CRAD] = 1.0 if pen_rad > 0.0 else 0.0
    obs[ob + O_PENAX] = pen_ax if has_axial else np.nan
    obs[ob + O_PENRAD] = pen_rad
    obs[ob + O_QMAX] = qmax
    obs[ob + O_PMAX] = c_p * qmax ** (1.0 / 3.0) if support == SUPPORT_BALLS else np.nan
    obs[ob + O_HAX] = -hfz  # positive downward
    obs[ob + O_HRAD] = math.sqrt(hfx * hfx + hfy * hfy)
    # the load the ring puts on its support (the ball set's resultant): ISO 76's P0
    fsx, fsy, fsz = support_force
    if support == SUPPORT_RIGID:
        obs[ob + O_SUPR] = np.nan
        obs[ob + O_SUPA] = np.nan
    else:
        obs[ob + O_SUPR] = math.sqrt(fsx * fsx + fsy * fsy)
        obs[ob + O_SUPA] = fsz  # positive downward


# ---- rotor (docs/model.md §2, §4) ----------------------------------------------------------
@inlined
def amb_load(t, p):
    """AMB force and moment after the failure: F(0)·exp(−t/τ), zero at once for τ = 0
    (docs/model.md §4). Returns (Fx, Fy, Fz, Mx, My)."""
    fx0, fy0, fz0, mx0, my0 = p[P_AMB_FX], p[P_AMB_FY], p[P_AMB_FZ], p[P_AMB_MX], p[P_AMB_MY]
    tau = p[P_AMB_TAU]
    decay = math.exp(-t / tau) if tau > 0.0 else 0.0
    return fx0 * decay, fy0 * decay, fz0 * decay, mx0 * decay, my0 * decay


@inlined
def unbalance_load(p, phi, om, omdot):
    """Static and couple unbalance as forcing on the geometric axis (docs/model.md §2.1), at
    the current spin acceleration. Returns (Fx, Fy, Mx, My)."""
    psi = phi + p[P_PHIU]
    me = p[P_MASS] * p[P_EU]
    fux = me * (om * om * math.cos(psi) + omdot * math.sin(psi))
    fuy = me * (om * om * math.sin(psi) - omdot * math.cos(psi))
    psi_c = phi + p[P_PHICHI]
    kc = (p[P_JT] - p[P_JP]) * p[P_CHI]
    mux = kc * (-om * om * math.sin(psi_c) + omdot * math.cos(psi_c))
    muy = kc * (om * om * math.cos(psi_c) + omdot * math.sin(psi_c))
    return fux, fuy, mux, muy


@numba.njit(cache=True)
def evaluate(t, state, p, dy, obs):
    """dy = d(state)/dt and, when obs is non-empty, the observables (module docstring)."""
    want = obs.shape[0] > 0
    m = p[P_MASS]
    jp = p[P_JP]
    jt = p[P_JT]
    gravity = (p[P_GX], p[P_GY], p[P_GZ])
    gx, gy, gz = gravity
    x, y, z = state[X], state[Y], state[Z]
    thx, thy = state[THX], state[THY]
    vx, vy, vz = state[VX], state[VY], state[VZ]
    wx, wy, om = state[WX], state[WY], state[OMEGA]
    pose = (x, y, z, thx, thy)
    # the rotor's whole angular velocity ω_r = (θ̇x, θ̇y, 0) + Ω ê₃, ê₃ = (θy, −θx, 1)
    motion = (vx, vy, vz, wx + om * thy, wy - om * thx, om)
    # resultant of every contact force on the rotor and its moment about the CoM
    rotor_load = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    kinetic = (
        0.5 * m * (vx * vx + vy * vy + vz * vz)
        + 0.5 * jt * (wx * wx + wy * wy)
        + 0.5 * jp * om * om
    )
    potential = -m * (gx * x + gy * y + gz * z)
    p_train = 0.0
    for b in range(N_BEARINGS):
        o = NPG + b * NPB
        s = S0 + b * NSB
        has_axial = p[o + B_AXIAL] > 0.5
        support = int(p[o + B_SUPPORT])
        ring = ring_state(state, s, support, has_axial)
        wb = ring[6]

        rotor_load, ring_load, potential, bore, seen = bore_contact(
            p, o, pose, motion, ring, rotor_load, potential, want
        )
        face = (0.0, 0.0, NO_CONTACT)
        if has_axial:
            rotor_load, ring_load, potential, face, seen = face_contact(
                p, o, pose, motion, ring, rotor_load, ring_load, potential, seen, want
            )

        fixed = p[o + B_HFIXED] > 0.5 or support == SUPPORT_RIGID
        housing = housing_state(state, s, fixed)
        rel = ring_in_housing(p, o, ring, housing)
        ball_loads = (
            obs[O_BALLS + b * MAX_BALLS : O_BALLS + (b + 1) * MAX_BALLS] if want else obs[0:0]
        )
        # the support model (docs/model.md §8); rigid: the ring is the housing, no support
        # force. The choice is made here, not in a part: an inlined part that takes an array
        # and branches around a call keeps a reference-count pair per call (numba cannot
        # prune it), ~1 % of the right-hand side's time each (module docstring)
        if support == SUPPORT_BALLS:
            support_force, v_balls, p_support, p_bearing_train, load, qmax, psidot = ball_support(
                p, o, rel, state[s + PSIC], wb, ball_loads
            )
            potential += v_balls
        elif support == SUPPORT_LUMPED:
            fsx, fsy, fsz, potential, p_support, load = lumped_support(
                p[o + B_LKR],
                p[o + B_LCR],
                p[o + B_LKA],
                p[o + B_LCA],
                has_axial,
                rel,
                potential,
                want,
            )
            support_force = (fsx, fsy, fsz)
            qmax = math.sqrt(fsx * fsx + fsy * fsy + fsz * fsz)
            p_bearing_train = psidot = 0.0
        else:
            support_force = (0.0, 0.0, 0.0)
            p_support = p_bearing_train = load = qmax = psidot = 0.0

        p_drag, kinetic = ring_spin(dy, s, p, o, ring_load[3], load, wb, psidot, kinetic)
        p_support += p_drag
        kinetic, potential, into_housing = ring_translation(
            dy,
            s,
            p,
            o,
            support,
            has_axial,
            ring,
            ring_load,
            support_force,
            gravity,
            kinetic,
            potential,
        )
        kinetic, potential, p_housing, foundation = housing_motion(
            dy,
            s,
            p,
            o,
            fixed,
            housing,
            into_housing,
            gravity,
            kinetic,
            potential,
        )
        p_support += p_housing

        store_dissipation(dy, Q0 + b * NQB, bore, face, p_support)
        if want:
            store_bearing_observables(
                obs,
                b * NOB,
                p,
                o,
                support,
                has_axial,
                bore,
                face,
                seen,
                qmax,
                foundation,
                support_force,
            )
        p_train += p_bearing_train
    fx, fy, fz, mx, my, m_spin = rotor_load

    # ---- rotor (docs/model.md §2) -----------------------------------------------------------
    omdot = (m_spin + p[P_DRIVE] - p[P_DRAG] * om * abs(om)) / jp
    fx_amb, fy_amb, fz_amb, mx_amb, my_amb = amb_load(t, p)
    fux, fuy, mux, muy = unbalance_load(p, state[PHI], om, omdot)
    dy[X] = vx
    dy[Y] = vy
    dy[Z] = vz
    dy[THX] = wx
    dy[THY] = wy
    dy[PHI] = om
    dy[VX] = (fx + fux + fx_amb) / m + gx
    dy[VY] = (fy + fuy + fy_amb) / m + gy
    dy[VZ] = (fz + fz_amb) / m + gz
    dy[WX] = (mx + mux + mx_amb - jp * om * wy) / jt
    dy[WY] = (my + muy + my_amb + jp * om * wx) / jt
    dy[OMEGA] = omdot
    dy[W_UNBALANCE] = fux * vx + fuy * vy + mux * wx + muy * wy
    dy[W_AMB] = fx_amb * vx + fy_amb * vy + fz_amb * vz + mx_amb * wx + my_amb * wy
    dy[W_BALLTRAIN] = p_train
    dy[W_DRIVE] = p[P_DRIVE] * om
    dy[D_DRAG] = p[P_DRAG] * om * om * abs(om)
    if want:
        obs[O_KE] = kinetic
        obs[O_PE] = potential


@numba.njit(cache=True)
def energy_audit(t, y, p, dy, obs):
    """The energy audit's total at (t, y) — kinetic + potential + dissipated − external work,
    the sum whose drift is the result's energy_residual (docs/outputs.md) — and the dissipated
    energy (J). Fills dy = f(t, y) and obs on the way."""
    evaluate(t, y, p, dy, obs)
    dissipated, external = _energy_flows(y)
    return obs[O_KE] + obs[O_PE] + dissipated - external, dissipated


@numba.njit(inline="always", cache=True)
def _energy_flows(y):
    """The energy audit's integrated flows in state y: the energy dissipated (every bearing's
    contact, friction and support losses, and the drag) and the external work (unbalance, AMB,
    ball train, drive), J (docs/outputs.md, the energy audit)."""
    dissipated = y[D_DRAG]
    for k in range(Q0, Q0 + N_BEARINGS * NQB):
        dissipated += y[k]
    return dissipated, y[W_UNBALANCE] + y[W_AMB] + y[W_BALLTRAIN] + y[W_DRIVE]


@numba.njit(cache=True)
def energy_flows(ys):
    """`_energy_flows` of every row of ys (output samples): (dissipated, external) arrays."""
    n = ys.shape[0]
    dissipated, external = np.empty(n), np.empty(n)
    for i in range(n):
        dissipated[i], external[i] = _energy_flows(ys[i])
    return dissipated, external


@numba.njit(cache=True)
def rhs(t, y, p):
    """Allocating wrapper for scipy's solve_ivp."""
    dy = np.empty_like(y)
    evaluate(t, y, p, dy, np.zeros(0))
    return dy


@numba.njit(cache=True)
def observe(ts, ys, p, obs_out):
    """Observables of every output sample (rows of ys) into obs_out."""
    dy = np.empty(ys.shape[1])
    for i in range(ts.shape[0]):
        obs_out[i, :] = np.nan
        obs_out[i, O_BALLS:] = np.nan
        evaluate(ts[i], ys[i], p, dy, obs_out[i])
