"""Scalar contact and friction laws (docs/laws.md §3 and §7; docs/model.md §6).

Every law is a plain scalar function compiled with ``numba.njit(cache=True)``; the
uncompiled Python version is reachable as ``.py_func`` and gives the same numbers. The right-hand
side calls three of them per contact element (``contact_force``, ``contact_potential``,
``friction_coefficient``); those are ``inline="always"``, compiled into the contact loops rather
than called, which saves up to 8 % of an evaluation in the default drop (docs/solver.md §3).
All quantities are SI: penetration ``delta`` [m], penetration rate ``delta_dot`` [m/s]
(positive while the bodies approach), stiffness ``k`` [N/m^n], force [N].

Law ids are integers so that they can be passed into compiled right-hand sides. The
registries ``CONTACT`` / ``FRICTION`` (:class:`LawTable`) hold, per kind, the names and ids
and the parameter block (its names in order, its width); ``CONTACT_LAWS`` /
``FRICTION_LAWS`` (name -> id), the schema's allowed names and the layout's block widths all
come from them. Adding a law: docs/dev/extending.md §1.

See ``docs/laws.md`` for the equations, the restitution accuracy of each dissipative law
and the conversion of the seed's parameters.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numba

# --------------------------------------------------------------------------- law ids
CONTACT_KELVIN = 0
CONTACT_POWER = 1
CONTACT_HUNT_CROSSLEY = 2
CONTACT_LANKARANI_NIKRAVESH = 3
CONTACT_FLORES = 4
CONTACT_IMPACT = 5
CONTACT_PALMGREN_LINE = 6
CONTACT_GONTHIER = 7

FRICTION_COULOMB = 0
FRICTION_STRIBECK = 1
FRICTION_ADAMS = 2


@dataclass(frozen=True)
class LawTable:
    """The registry of one kind of law: its names and ids, and its parameter block.

    ``params`` are the block's parameters after the id, in the order of the law function's
    arguments after the state (``contact_force(law, delta, delta_dot, k, n, ...)``); the block
    written into the parameter vector is ``block(name, **values)`` (width ``width``). The ids
    are part of the compiled kernel and of saved parameter vectors: never renumber one.
    """

    kind: str
    params: tuple[str, ...]
    ids: Mapping[str, int]

    def __post_init__(self) -> None:
        object.__setattr__(self, "ids", MappingProxyType(dict(self.ids)))
        if len(set(self.ids.values())) != len(self.ids):
            raise ValueError(f"{self.kind} law ids are not unique: {dict(self.ids)}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.ids)

    @property
    def width(self) -> int:
        return 1 + len(self.params)

    def block(self, name: str, **values: float) -> list[float]:
        """[id, value of each parameter in ``params`` order]; every parameter exactly once."""
        if set(values) != set(self.params):
            missing = sorted(set(self.params) - set(values))
            extra = sorted(set(values) - set(self.params))
            raise ValueError(f"{self.kind} block: missing {missing}, unknown {extra}")
        return [self.ids[name]] + [values[k] for k in self.params]


#: Contact laws: ``contact_force(law, delta, delta_dot, k, n, c, e, v_ref, d_max)``.
CONTACT = LawTable(
    kind="contact",
    params=("k", "n", "c", "e", "v_ref", "d_max"),
    ids={
        "kelvin": CONTACT_KELVIN,
        "power": CONTACT_POWER,
        "hunt_crossley": CONTACT_HUNT_CROSSLEY,
        "lankarani_nikravesh": CONTACT_LANKARANI_NIKRAVESH,
        "flores": CONTACT_FLORES,
        "impact": CONTACT_IMPACT,
        "palmgren_line": CONTACT_PALMGREN_LINE,
        "gonthier": CONTACT_GONTHIER,
    },
)

#: Friction laws: ``friction_coefficient(law, v, mu_d, mu_s, v_eps, v_s, v_st, v_tr)``.
FRICTION = LawTable(
    kind="friction",
    params=("mu_d", "mu_s", "v_eps", "v_s", "v_st", "v_tr"),
    ids={
        "coulomb": FRICTION_COULOMB,
        "stribeck": FRICTION_STRIBECK,
        "adams": FRICTION_ADAMS,
    },
)

#: name -> id, as used by the scenario schema (whose allowed names are these keys)
CONTACT_LAWS = dict(CONTACT.ids)
FRICTION_LAWS = dict(FRICTION.ids)
CONTACT_PARAMS = CONTACT.params
FRICTION_PARAMS = FRICTION.params

#: Palmgren's line-contact exponent (delta ~ Q^0.9, so Q ~ delta^(10/9)).
PALMGREN_EXPONENT = 10.0 / 9.0


# --------------------------------------------------------------------------- helpers
@numba.njit(cache=True)
def step(x, x0, h0, x1, h1):
    """MSC Adams cubic STEP: h0 for x <= x0, h1 for x >= x1, and
    h0 + (h1 - h0) D^2 (3 - 2 D), D = (x - x0)/(x1 - x0), in between.

    With x1 <= x0 it degenerates to a jump at x0 (h0 at and below x0, h1 above).
    """
    if x <= x0:
        return h0
    if x >= x1:
        return h1
    d = (x - x0) / (x1 - x0)
    return h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d)


@numba.njit(cache=True)
def impact_speed(g, gap):
    """Free-fall impact speed sqrt(2 g gap) [m/s] (the default v_ref); 0 for gap <= 0."""
    if gap <= 0.0 or g <= 0.0:
        return 0.0
    return math.sqrt(2.0 * g * gap)


# --------------------------------------------------------------------------- contact
@numba.njit(cache=True, inline="always")
def power(delta, n):
    """delta**n, with the Hertz exponents 1.5 and 2.5 through a square root (pow costs ~4×)."""
    if n == 1.5:
        return delta * math.sqrt(delta)
    if n == 2.5:
        return delta * delta * math.sqrt(delta)
    return delta**n


@numba.njit(cache=True, inline="always")
def contact_force(law, delta, delta_dot, k, n, c, e, v_ref, d_max):
    """Normal contact force of law id ``law``.

    Parameters
    ----------
    law : int        one of the CONTACT_* ids
    delta : float    penetration [m] (contact only for delta > 0)
    delta_dot : float  penetration rate [m/s], positive while approaching
    k : float        stiffness [N/m^n] (kelvin: N/m; palmgren_line: from
                     ``palmgren_line_stiffness``, N/m^(10/9))
    n : float        exponent (ignored by kelvin, which is linear)
    c : float        damping [N s/m]: kelvin and power use c*delta_dot; impact and
                     palmgren_line use c as c_max, reached at penetration d_max
    e : float        restitution coefficient in (0, 1] (hunt_crossley,
                     lankarani_nikravesh, flores, gonthier)
    v_ref : float    reference (impact) speed [m/s] of the restitution laws, > 0
    d_max : float    penetration [m] at which impact/palmgren damping reaches c

    Returns
    -------
    (F, F_elastic) : F >= 0 the total normal force (clipped at 0: no adhesion), and
    F_elastic = k delta^n (kelvin: k delta) the unclipped elastic part. The damping
    actually applied is F - F_elastic, so the dissipated power is (F - F_elastic) *
    delta_dot and the elastic potential is ``contact_potential``.
    Both are 0 for delta <= 0.
    """
    if delta <= 0.0:
        return 0.0, 0.0
    if law == CONTACT_KELVIN:
        fe = k * delta
        f = fe + c * delta_dot
    elif law == CONTACT_POWER:
        fe = k * power(delta, n)
        f = fe + c * delta_dot
    elif law == CONTACT_HUNT_CROSSLEY:
        fe = k * power(delta, n)
        alpha = (1.0 - e) / v_ref
        f = fe * (1.0 + 1.5 * alpha * delta_dot)
    elif law == CONTACT_LANKARANI_NIKRAVESH:
        fe = k * power(delta, n)
        f = fe * (1.0 + 0.75 * (1.0 - e * e) * delta_dot / v_ref)
    elif law == CONTACT_FLORES:
        fe = k * power(delta, n)
        f = fe * (1.0 + 8.0 * (1.0 - e) / (5.0 * e) * delta_dot / v_ref)
    elif law == CONTACT_GONTHIER:
        fe = k * power(delta, n)
        f = fe * (1.0 + (1.0 - e * e) / e * delta_dot / v_ref)
    elif law == CONTACT_IMPACT or law == CONTACT_PALMGREN_LINE:
        fe = k * power(delta, n)
        f = fe + step(delta, 0.0, 0.0, d_max, c) * delta_dot
    else:
        raise ValueError("unknown contact law id")
    if f < 0.0:
        f = 0.0
    return f, fe


@numba.njit(cache=True, inline="always")
def contact_potential(law, delta, k, n):
    """Elastic energy [J] stored in the contact: k delta^(n+1)/(n+1) for delta > 0
    (kelvin: k delta^2/2, whatever n), else 0. Consistent with F_elastic."""
    if delta <= 0.0:
        return 0.0
    if law == CONTACT_KELVIN:
        return 0.5 * k * delta * delta
    return k * power(delta, n + 1.0) / (n + 1.0)


@numba.njit(cache=True, inline="always")
def contact_force_block(p, c0, delta, delta_dot):
    """``contact_force`` with the law and parameters read from the block at ``p[c0]``
    (``CONTACT.block`` order: id, then ``CONTACT.params``)."""
    return contact_force(
        int(p[c0]),
        delta,
        delta_dot,
        p[c0 + 1],
        p[c0 + 2],
        p[c0 + 3],
        p[c0 + 4],
        p[c0 + 5],
        p[c0 + 6],
    )


@numba.njit(cache=True, inline="always")
def contact_potential_block(p, c0, delta):
    """``contact_potential`` of the contact block at ``p[c0]`` (k and n: the first two)."""
    return contact_potential(int(p[c0]), delta, p[c0 + 1], p[c0 + 2])


def palmgren_line_stiffness(length_m):
    """Stiffness k [N/m^(10/9)] of Palmgren's line contact of length ``length_m`` [m].

    Palmgren: delta = 3.84e-5 Q^0.9 / l^0.8 with delta in mm, Q in N, l in mm.
    Inverted: Q = (delta_mm l_mm^0.8 / 3.84e-5)^(10/9); with delta_mm = 1000 delta_m,
    Q = k delta_m^(10/9), k = (1000 l_mm^0.8 / 3.84e-5)^(10/9).
    Use with n = PALMGREN_EXPONENT in ``contact_force``.
    """
    length_m = float(length_m)
    if not length_m > 0.0:
        raise ValueError(f"palmgren_line_stiffness: length must be > 0 m, got {length_m!r}")
    l_mm = 1000.0 * length_m
    return (1000.0 * l_mm**0.8 / 3.84e-5) ** PALMGREN_EXPONENT


def restitution_from_hysteresis(chi):
    """Exact restitution e of a single impact with force k delta^n (1 + chi delta_dot/v0),
    v0 the impact speed (Hunt-Crossley family: hunt_crossley chi = 1.5(1-e),
    lankarani_nikravesh chi = 0.75(1-e^2), flores chi = 1.6(1-e)/e, gonthier
    chi = (1-e^2)/e, with v_ref = v0).

    From m v dv = -k delta^n (1 + D v) d delta integrated over the whole contact
    (the elastic integral vanishes), with chi = D v0 the exit speed -e v0 satisfies
    chi (1 + e) = ln((1 + chi)/(1 - chi e)), independent of n, k and m. Valid while
    chi e < 1 (otherwise the force would go negative before exit and is clipped).
    Solved by bisection (pure Python).
    """
    chi = float(chi)
    if chi <= 0.0:
        return 1.0

    def g(ee):
        return chi * (1.0 + ee) - math.log((1.0 + chi) / (1.0 - chi * ee))

    lo, hi = 0.0, min(1.0, 1.0 / chi) * (1.0 - 1e-15)
    if g(hi) > 0.0:  # no root below the clipping limit
        raise ValueError("restitution_from_hysteresis: chi e >= 1, force clipped before exit")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# --------------------------------------------------------------------------- friction
@numba.njit(cache=True, inline="always")
def friction_coefficient(law, v, mu_d, mu_s, v_eps, v_s, v_st, v_tr):
    """Friction coefficient for slip speed v [m/s] (its magnitude is used).

    coulomb : mu_d tanh(v/v_eps)
    stribeck: (mu_d + (mu_s - mu_d) exp(-(v/v_s)^2)) tanh(v/v_eps)
    adams   : MSC Adams' contact friction: below v_st the odd cubic step through zero,
              step(v, -v_st, -mu_s, v_st, mu_s) (slope 1.5 mu_s/v_st at v = 0, mu_s at
              v_st), then step(v, v_st, mu_s, v_tr, mu_d) up to v_tr, mu_d above (v_st the
              stiction transition speed, about 0.01 m/s; v_tr the friction transition
              speed, about 0.05 m/s).
    mu(0) = 0 for every law, so the friction force is continuous through zero slip.
    """
    if v < 0.0:
        v = -v
    if law == FRICTION_COULOMB:
        return mu_d * math.tanh(v / v_eps)
    elif law == FRICTION_STRIBECK:
        r = v / v_s
        return (mu_d + (mu_s - mu_d) * math.exp(-r * r)) * math.tanh(v / v_eps)
    elif law == FRICTION_ADAMS:
        if v < v_st:
            # step(v, -v_st, -mu_s, v_st, mu_s) written out: exactly odd, 0 at 0, no rounding
            # below zero for tiny v
            x = v / v_st
            return 0.5 * mu_s * x * (3.0 - x * x)
        elif v < v_tr:
            return step(v, v_st, mu_s, v_tr, mu_d)
        return mu_d
    raise ValueError("unknown friction law id")


@numba.njit(cache=True, inline="always")
def friction_coefficient_block(p, f0, v):
    """``friction_coefficient`` with the law and parameters read from the block at ``p[f0]``
    (``FRICTION.block`` order: id, then ``FRICTION.params``)."""
    return friction_coefficient(
        int(p[f0]), v, p[f0 + 1], p[f0 + 2], p[f0 + 3], p[f0 + 4], p[f0 + 5], p[f0 + 6]
    )
