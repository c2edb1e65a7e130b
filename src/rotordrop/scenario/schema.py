"""The scenario schema: the single source of parameter names, units and plausible ranges.

Every quantity is stored in SI. A field accepts a plain number (already SI) or a string with a
unit ("45 kg", "20000 rpm", "0.2 mm", "0.05 deg"), converted strictly at this edge (`units.py`:
one number, one unit expression). Dotted paths of this schema (`rotor.mass`, `drop.speed`,
`upper.clearance.axial`, ...) are the names used by the CLI's `--set`, by studies and by the docs.

Every numeric field declares its range in its definition: a sign constraint where physics
demands one (`Positive`, `NonNegative`) and a `Plausible(lo, hi)` range in SI, outside of which a
value is taken for an input mistake (a mass of 1e300 kg, a clearance of 1 km). Cross-field
checks (stop speed below the drop speed, output size, step counts) are in `checks.py`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal, get_args

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError, core_schema

from ..errors import InputError
from ..physics.laws import CONTACT, FRICTION
from ..units import to_si


@dataclass(frozen=True)
class Quantity:
    """Field metadata: the value is converted to the SI unit `unit` ("" = dimensionless)."""

    unit: str

    def __get_pydantic_core_schema__(self, source, handler):
        return core_schema.no_info_before_validator_function(self.convert, handler(source))

    def convert(self, value):
        try:
            return to_si(value, self.unit, "value")
        except InputError as exc:
            raise PydanticCustomError("quantity", exc.allowed) from None


@dataclass(frozen=True)
class Plausible:
    """Field metadata: the plausible range [lo, hi] of the value, in SI."""

    lo: float
    hi: float

    def __get_pydantic_core_schema__(self, source, handler):
        return core_schema.no_info_after_validator_function(self.check, handler(source))

    def check(self, value):
        if not self.lo <= value <= self.hi:
            raise PydanticCustomError("plausible_range", "outside the plausible range {lo} to {hi} (SI)",
                                      {"lo": f"{self.lo:g}", "hi": f"{self.hi:g}"})
        return value


def _whole_number(value):
    """Counts: an int, or a float with no fraction (TOML's 1e6); not a bool, not a string."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PydanticCustomError("whole_number", "expected a whole number, e.g. 12")
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        raise PydanticCustomError("whole_number", "expected a finite whole number, e.g. 12")
    return int(value)


Length = Annotated[float, Quantity("m")]
Mass = Annotated[float, Quantity("kg")]
Time = Annotated[float, Quantity("s")]
Angle = Annotated[float, Quantity("rad")]
AngularSpeed = Annotated[float, Quantity("rad/s")]
Rate = Annotated[float, Quantity("1/s")]
Force = Annotated[float, Quantity("N")]
Torque = Annotated[float, Quantity("N*m")]
Inertia = Annotated[float, Quantity("kg*m**2")]
Stiffness = Annotated[float, Quantity("N/m")]
HertzStiffness = Annotated[float, Quantity("N/m**1.5")]
Damping = Annotated[float, Quantity("N*s/m")]
RotationalDamping = Annotated[float, Quantity("N*m*s")]
DragCoefficient = Annotated[float, Quantity("N*m*s**2")]
Speed = Annotated[float, Quantity("m/s")]
Acceleration = Annotated[float, Quantity("m/s**2")]
Number = Annotated[float, Quantity("")]
Pressure = Annotated[float, Quantity("Pa")]
Temperature = Annotated[float, Quantity("K")]  # "150 degC" is 423.15 K
Conductance = Annotated[float, Quantity("W/K")]
HeatTransferCoefficient = Annotated[float, Quantity("W/(m**2*K)")]
SpecificHeat = Annotated[float, Quantity("J/(kg*K)")]
Area = Annotated[float, Quantity("m**2")]
Expansion = Annotated[float, Quantity("1/K")]
Count = Annotated[int, BeforeValidator(_whole_number)]

Positive = Field(gt=0)
NonNegative = Field(ge=0)

PHASE = Plausible(-1e3, 1e3)  # rad: any angle, within what sin/cos resolve
POSITION = Plausible(-10.0, 10.0)  # m: heights above the CoM


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)

    @model_validator(mode="before")
    @classmethod
    def _none_words(cls, data):
        """An optional field (one whose default may be absent, e.g. `solver.energy_rtol`) takes
        the word "none" for "absent", in TOML (which has no null) and on the command line."""
        if isinstance(data, dict):
            optional = {n for n, f in cls.model_fields.items() if _allows_none(f.annotation)}
            return {k: None if k in optional and _is_none_word(v) else v for k, v in data.items()}
        return data


def _is_none_word(value) -> bool:
    return isinstance(value, str) and value.strip().lower() == "none"


def _allows_none(annotation) -> bool:
    return annotation is type(None) or type(None) in get_args(annotation)


class Unbalance(_Model):
    """Residual unbalance of the rotor."""

    balance_grade: Annotated[Speed, NonNegative, Plausible(0.0, 1.0)] = Field(
        0.0025, description="ISO 21940-11 balance grade G (m/s); e_u = G / Ω_nominal")
    eccentricity: Annotated[Length, NonNegative, Plausible(0.0, 1e-2)] | None = Field(
        None, description="static mass eccentricity e_u (m); overrides balance_grade")
    phase: Annotated[Angle, PHASE] = Field(0.0, description="angle of the static unbalance at t = 0 (rad)")
    couple_angle: Annotated[Angle, NonNegative, Plausible(0.0, 0.1)] = Field(
        0.0, description="inclination χ of the principal axis from the geometric axis (rad)")
    couple_phase: Annotated[Angle, PHASE] = Field(0.0, description="phase of the couple unbalance at t = 0 (rad)")


class Rotor(_Model):
    mass: Annotated[Mass, Positive, Plausible(1e-2, 1e5)] = Field(45.0, description="rotor mass (kg)")
    polar_inertia: Annotated[Inertia, Positive, Plausible(1e-6, 1e4)] = Field(0.14, description="Jp (kg m²)")
    transverse_inertia: Annotated[Inertia, Positive, Plausible(1e-6, 1e4)] = Field(
        0.52, description="Jt about a transverse axis through the CoM (kg m²)")
    unbalance: Unbalance = Unbalance()


class Drop(_Model):
    speed: Annotated[AngularSpeed, NonNegative, Plausible(0.0, 1e5)] = Field(
        2094.3951023931954, description="spin speed at the drop (rad/s)")
    # up to a day: an unassisted spin-down of a flywheel takes hours (docs/coastdown.md)
    duration: Annotated[Time, Positive, Plausible(1e-6, 1e5)] = Field(
        0.5, description="simulated time after the drop (s)")
    stop_speed: Annotated[AngularSpeed, NonNegative, Plausible(0.0, 1e5)] = Field(
        0.0, description="stop early once the rotor spins slower than this (rad/s); 0 = never")
    initial_state: Literal["amb_steady_state", "centered", "prescribed"] = Field(
        "amb_steady_state", description="the rotor's state at the drop: its synchronous orbit in the AMB, "
        "the unbalance orbit about the centre line, or the [prescribed] table (docs/model.md §3.1)")
    amb_decay_time: Annotated[Time, NonNegative, Plausible(0.0, 10.0)] = Field(
        0.0, description="τ of the AMB force decay F(0)·exp(−t/τ) (s); 0 = instant failure")
    drive_torque: Annotated[Torque, Plausible(-1e4, 1e4)] = Field(0.0, description="motor torque after the drop (N m)")
    drag_coefficient: Annotated[DragCoefficient, NonNegative, Plausible(0.0, 1.0)] = Field(
        0.0, description="aerodynamic spin drag c_d in −c_d Ω|Ω| (N m s²)")


class Eccentric(_Model):
    """The seed's eccentric angle ζ and how it is read (docs/model.md §3)."""

    angle: Annotated[Angle, NonNegative, Plausible(0.0, 0.1)] = Field(0.0, description="eccentric angle ζ (rad)")
    reading: Literal["inclined_axis", "couple_unbalance"] = Field(
        "inclined_axis", description="ζ as the geometric axis held inclined and whirling at t = 0, or as "
        "a principal axis inclined by ζ, a sustained couple (docs/model.md §3)")
    phase: Annotated[Angle, PHASE] = Field(0.0, description="azimuth of the inclination at t = 0 (rad)")


class AMB(_Model):
    stiffness: Annotated[Stiffness, NonNegative, Plausible(0.0, 1e10)] = Field(
        1.0e6, description="radial AMB stiffness, each (N/m)")
    damping: Annotated[Damping, NonNegative, Plausible(0.0, 1e7)] = Field(
        1.0e3, description="radial AMB damping, each (N s/m)")
    upper_position: Annotated[Length, POSITION] = Field(
        0.06, description="height of the upper radial AMB above the CoM (m)")
    lower_position: Annotated[Length, POSITION] = Field(
        -0.06, description="height of the lower radial AMB above the CoM (m)")


PrescribedLength = Annotated[Length, Plausible(-0.1, 0.1)]
PrescribedAngle = Annotated[Angle, Plausible(-0.1, 0.1)]
PrescribedSpeed = Annotated[Speed, Plausible(-100.0, 100.0)]
PrescribedRate = Annotated[AngularSpeed, Plausible(-1e4, 1e4)]


class Prescribed(_Model):
    """Initial state for drop.initial_state = "prescribed" (geometric axis, SI)."""

    x: PrescribedLength = Field(0.0, description="x of the geometric axis at the CoM height, from levitation (m)")
    y: PrescribedLength = Field(0.0, description="y of the geometric axis at the CoM height, from levitation (m)")
    z: PrescribedLength = Field(0.0, description="z of the rotor, up from its levitated height (m)")
    theta_x: PrescribedAngle = Field(0.0, description="tilt θx of the geometric axis about x (rad)")
    theta_y: PrescribedAngle = Field(0.0, description="tilt θy of the geometric axis about y (rad)")
    vx: PrescribedSpeed = Field(0.0, description="ẋ (m/s)")
    vy: PrescribedSpeed = Field(0.0, description="ẏ (m/s)")
    vz: PrescribedSpeed = Field(0.0, description="ż (m/s)")
    omega_x: PrescribedRate = Field(0.0, description="tilt rate θ̇x (rad/s)")
    omega_y: PrescribedRate = Field(0.0, description="tilt rate θ̇y (rad/s)")


class Environment(_Model):
    gravity: Annotated[Acceleration, NonNegative, Plausible(0.0, 1e3)] = Field(
        9.80665, description="gravity magnitude (m/s²)")
    gravity_direction: tuple[Annotated[Number, Plausible(-1e3, 1e3)], Annotated[Number, Plausible(-1e3, 1e3)],
                             Annotated[Number, Plausible(-1e3, 1e3)]] = Field(
        (0.0, 0.0, -1.0), description="direction of gravity in the frame (z up); (0, -1, 0) for a horizontal rotor")

    @field_validator("gravity_direction")
    @classmethod
    def _non_zero(cls, v):
        if math.hypot(*v) == 0.0:
            raise PydanticCustomError("direction", "a non-zero vector, e.g. [0, 0, -1]")
        return v


class ContactLaw(_Model):
    law: Literal[CONTACT.names] = Field(  # the registry's names (physics/laws.py)
        "impact", description="normal-force law F(δ, δ̇) of this contact (docs/laws.md §3)")
    exponent: Annotated[Number, Positive, Plausible(1.0, 3.0)] = Field(1.5, description="n")
    # after law and exponent: the unit of k (N/m^n) depends on n (kelvin: n = 1)
    stiffness: Annotated[float, Positive, Plausible(1e3, 1e18)] | None = Field(
        None, description="k of F = k δⁿ (N/m^n), a number in SI or a string such as '1e5 N/mm**1.5'; "
        "palmgren_line computes it from the contact length when omitted")
    damping: Annotated[Damping, NonNegative, Plausible(0.0, 1e8)] = Field(
        0.0, description="c (kelvin, power) or c_max (impact, palmgren_line) (N s/m)")
    restitution: Annotated[Number, Field(gt=0, le=1)] = Field(
        0.9, description="coefficient of restitution e (hunt_crossley, lankarani_nikravesh, flores, gonthier)")
    reference_speed: Annotated[Speed, Positive, Plausible(1e-4, 100.0)] | None = Field(
        None, description="v_ref of the restitution laws (m/s); default √(2 g Δa)")
    damping_depth: Annotated[Length, Positive, Plausible(1e-9, 1e-2)] = Field(
        1.0e-4, description="d_max, penetration at which the impact damping reaches c_max (m)")

    @field_validator("stiffness", mode="before")
    @classmethod
    def _stiffness_in_si(cls, v, info: ValidationInfo):
        if v is None:
            return None
        n = 1.0 if info.data.get("law") == "kelvin" else info.data.get("exponent")
        if n is None:
            raise PydanticCustomError("quantity", "needs a valid law and exponent to read its unit (N/m^n)")
        try:
            return to_si(v, f"N/m**{n!r}", "value")
        except InputError as exc:
            raise PydanticCustomError("quantity", f"{exc.allowed} (N/m^n with n = {n:g})") from None


Mu = Annotated[Number, NonNegative, Plausible(0.0, 2.0)]
SlipSpeed = Annotated[Speed, Positive, Plausible(1e-6, 10.0)]


class FrictionLaw(_Model):
    law: Literal[FRICTION.names] = Field("adams", description="friction coefficient μ(slip) (docs/laws.md §7)")
    mu_dynamic: Mu = Field(0.1, description="μ_d, the sliding friction coefficient")
    mu_static: Mu = Field(0.3, description="μ_s, the static (peak) friction coefficient (stribeck, adams)")
    regularisation_speed: SlipSpeed = Field(0.01, description="v_ε of tanh(v/v_ε) (coulomb, stribeck) (m/s)")
    stribeck_speed: SlipSpeed = Field(0.05, description="v_s (m/s)")
    stiction_speed: SlipSpeed = Field(0.01, description="adams stiction transition speed (m/s)")
    transition_speed: SlipSpeed = Field(0.05, description="adams friction transition speed (m/s)")


class Contacts(_Model):
    radial: ContactLaw = ContactLaw()
    axial: ContactLaw = ContactLaw()


class Frictions(_Model):
    radial: FrictionLaw = FrictionLaw()
    axial: FrictionLaw = FrictionLaw()


ClearanceLength = Annotated[Length, Positive, Plausible(1e-6, 1e-2)]


class Clearance(_Model):
    radial: ClearanceLength = Field(2.0e-4, description="radial protection clearance c_r (m)")
    axial: ClearanceLength = Field(2.0e-4, description="axial protection clearance Δa (m)")


SupportDamping = Annotated[Damping, NonNegative, Plausible(0.0, 1e8)]


class Lumped(_Model):
    """Inner ring on a nonlinear spring-damper F = K δ^1.5 + C δ̇."""

    radial_stiffness: Annotated[HertzStiffness, Positive, Plausible(1e3, 1e15)] = Field(
        2.0e10, description="K radial (N/m^1.5)")
    radial_damping: SupportDamping = Field(200.0, description="C radial (N s/m)")
    axial_stiffness: Annotated[HertzStiffness, Positive, Plausible(1e3, 1e15)] = Field(
        1.0e10, description="K axial (N/m^1.5)")
    axial_damping: SupportDamping = Field(200.0, description="C axial (N s/m)")


HousingStiffness = Annotated[Stiffness, Positive, Plausible(1e2, 1e12)]


class Housing(_Model):
    fixed: bool = Field(True, description="the outer ring is fixed; false: a housing mass on springs "
                        "(docs/model.md §9)")
    mass: Annotated[Mass, Positive, Plausible(1e-3, 1e5)] = Field(2.0, description="housing mass on its support (kg)")
    radial_stiffness: HousingStiffness = Field(5.0e7, description="K_w, the housing's radial spring (N/m)")
    radial_damping: SupportDamping = Field(2.0e3, description="C_w, the housing's radial damping (N s/m)")
    axial_stiffness: HousingStiffness = Field(5.0e7, description="the housing's axial spring (N/m)")
    axial_damping: SupportDamping = Field(2.0e3, description="the housing's axial damping (N s/m)")


class TouchdownBearing(_Model):
    bearing: str = Field("71913C", description="catalogue name")
    arrangement: Literal["single", "pair"] = Field(
        "pair", description="one bearing or a face-to-face (DF) pair with clamped inner rings")
    position: Annotated[Length, POSITION] = Field(0.1, description="height of the bearing centre above the rotor CoM (m)")
    support: Literal["balls", "lumped", "rigid"] = Field(
        "balls", description="what carries the inner ring: the per-ball set, the [lumped] spring-damper, "
        "or nothing (rigid: the ring only spins) (docs/model.md §8)")
    axial_contact: bool = Field(True, description="the collision pad hits this bearing's inner-ring face")
    pad_height: Annotated[Length, POSITION] | None = Field(
        None, description="height of the pad face above the CoM (m); default: top face of the inner rings")
    clearance: Clearance = Clearance()
    segments: Annotated[Count, Field(ge=4, le=72)] = Field(
        36, description="azimuthal segments N_ψ of the pad face (36: converged, docs/model.md §5.5)")
    segment_phase: Annotated[Number, NonNegative, Plausible(0.0, 1.0)] = Field(
        0.0, description="azimuth of the first pad segment, in segments (0.5 = shifted by half a segment)")
    rings: Annotated[Count, Field(ge=1, le=4)] = Field(1, description="radial rings of pad segments")
    slices: Annotated[Count, Field(ge=1, le=8)] = Field(
        4, description="axial slices N_s of the bore contact (4: converged, docs/model.md §5.5)")
    contact_length: Annotated[Length, Positive, Plausible(1e-4, 1.0)] | None = Field(
        None, description="journal–bore line-contact length l (m); default: the ring width")
    rib_diameter: Annotated[Length, Positive, Plausible(1e-3, 10.0)] | None = Field(
        None, description="outer diameter of the axial contact annulus (m); default: catalogue d1")
    contact: Contacts = Contacts()
    friction: Frictions = Frictions()
    ring_mass: Annotated[Mass, Positive, Plausible(1e-4, 1e4)] | None = Field(
        None, description="inner-ring body mass (kg); default from the catalogue")
    ring_inertia: Annotated[Inertia, Positive, Plausible(1e-9, 1e3)] | None = Field(
        None, description="inner-ring body polar inertia incl. ball train (kg m²); default from the catalogue")
    bearing_friction: Annotated[Number, NonNegative, Plausible(0.0, 1.0)] | None = Field(
        None, description="μ of the bearing friction torque μ·P·d/2; default from the catalogue")
    viscous_torque: Annotated[RotationalDamping, NonNegative, Plausible(0.0, 1e3)] = Field(
        0.0, description="viscous bearing torque coefficient (N m s)")
    preload: Annotated[Length, NonNegative, Plausible(0.0, 1e-3)] | None = Field(
        None, description="axial preload compression per row of a pair (m); default from the catalogue")
    internal_clearance: Annotated[Length, NonNegative, Plausible(0.0, 1e-3)] | None = Field(
        None, description="radial internal clearance P_d (m); default from the catalogue")
    ball_damping: Annotated[Damping, NonNegative, Plausible(0.0, 1e7)] = Field(
        50.0, description="damping per ball contact (N s/m)")
    lumped: Lumped = Lumped()
    housing: Housing = Housing()
    # the bearing's record, set where the scenario's own catalogue is known (load.py)
    _data: object = PrivateAttr(default=None)

    @property
    def data(self):
        """The bearing's catalogue record (BearingData): the scenario's own `[catalogue]` entry
        of that name, or the built-in one (InputError if neither has it)."""
        if self._data is not None and self._data.name == self.bearing:
            return self._data
        from ..bearings.catalogue import get_bearing

        return get_bearing(self.bearing)


def _upper_default() -> TouchdownBearing:
    return TouchdownBearing()


def _lower_default() -> TouchdownBearing:
    return TouchdownBearing(bearing="61809", arrangement="single", position=-0.1, axial_contact=False)


class Averaging(_Model):
    """Whirl-cycle averaging of a steady rub (projective integration, docs/coastdown.md, "Whirl-cycle averaging"):
    resolved bursts of a few revolutions measure the slow rates — the rotor's deceleration, every
    bearing's heat and losses — and, while they stay steady, the run jumps ahead on them, the
    spins scaled so the energy audit stays closed, the samples in between replayed from the
    burst. Off by default: a drop is resolved throughout."""

    enabled: bool = Field(False, description="average steady stretches of a long run (spin-downs)")
    start: Annotated[Time, NonNegative, Plausible(0.0, 1e4)] = Field(
        1.0, description="resolve everything before this time (s): the drop and its transient")
    revolutions: Annotated[Number, Positive, Plausible(1.0, 1e4)] = Field(
        20.0, description="length of a measured burst, in revolutions of the rotor (halved burst "
        "by burst, down to a quarter, while a whirl locked to the spin is four times steadier "
        "than steady_tol asks)")
    settle_revolutions: Annotated[Number, NonNegative, Plausible(0.0, 1e4)] = Field(
        5.0, description="revolutions resolved after each jump before the next burst is measured")
    speed_step: Annotated[Number, Positive, Plausible(1e-4, 0.5)] = Field(
        0.05, description="largest relative change of the spin speed in one jump (half of it in a "
        "whirl locked to the spin, whose forces go as the spin squared)")
    max_jump: Annotated[Time, Positive, Plausible(1e-3, 1e4)] = Field(
        2.0, description="longest jump (s)")
    steady_tol: Annotated[Number, Positive, Plausible(1e-4, 0.5)] = Field(
        0.03, description="a burst is steady when each bearing's losses and the drag agree in its "
        "two halves within this share of its dissipated power")


class Solver(_Model):
    method: Literal["rosw", "dopri5", "LSODA", "BDF", "Radau", "RK45"] = Field(
        "rosw", description="rosw: compiled Rosenbrock-W, the inner rings' velocities implicit (fast); "
        "dopri5: compiled Dormand–Prince (the reference: the energy audit closes to ~1e-8); "
        "others: scipy solve_ivp with the compiled RHS")
    rtol: Annotated[Number, Positive, Plausible(1e-12, 0.1)] = Field(1.0e-6, description="relative tolerance")
    slip_atol: Annotated[Speed, Positive, Plausible(1e-12, 1e-2)] | None = Field(
        3.0e-7, description="absolute tolerance of the spins, as the slip speed their error makes at the "
        "contact radius (m/s): a sticking contact's friction is set by slips far below what rtol "
        "allows on a spin of 2000 rad/s; none: rtol like the other states (docs/solver.md §5)")
    energy_rtol: Annotated[Number, Positive, Plausible(1e-6, 0.1)] | None = Field(
        2.0e-3, description="rosw: what a step may add to the energy residual, as a share of the mean power "
        "dissipated so far times the step (the audit then closes to ~0.01-0.5 of it: 2e-3 keeps it "
        "under 1e-3 of the dissipated energy); none: no energy audit per step (docs/solver.md §5.1)")
    atol: Annotated[Number, Positive, Plausible(1e-15, 1e-3)] = Field(
        1.0e-10, description="absolute tolerance on positions (m); angles, rates and spins scaled to match")
    jacobian_reuse: Annotated[Count, Field(ge=1, le=100)] = Field(
        12, description="rosw: steps between Jacobian refreshes (a W-method keeps its order with a stale one)")
    max_step: Annotated[Time, Positive, Plausible(1e-9, 1.0)] = Field(
        2.0e-5, description="longest step (s): 20 µs keeps a step from crossing a contact's onset "
        "from free flight in one (docs/solver.md §5)")
    output_rate: Annotated[Rate, Positive, Plausible(1.0, 1e7)] = Field(
        20000.0, description="samples per second of simulated time (Hz)")
    max_steps: Annotated[Count, Field(ge=1, le=10**10)] = Field(50_000_000, description="give up after this many steps")
    store_ball_loads: bool = Field(False, description="write every ball's load to results.nc (ball_load)")
    stream: bool = Field(False, description="write results.nc chunk by chunk as the run goes (bounded memory: long coast-downs)")
    chunk: Annotated[Time, Positive, Plausible(1e-5, 10.0)] = Field(
        0.005, description="simulated time per compiled call (progress, checks) (s)")
    averaging: Averaging = Averaging()


class Limits(_Model):
    """What a drop must stay within for its bearings to pass (docs/assessment.md §1: the source of
    every default). All user-settable; an optional limit left at none is not checked."""

    hertz_pressure: Annotated[Pressure, Positive, Plausible(1e8, 2e10)] = Field(
        4.2e9, description="largest Hertz pressure of any ball contact, inner or outer raceway (Pa); "
        "ISO 76: 4200 MPa for ball bearings")
    static_safety: Annotated[Number, Positive, Plausible(0.05, 20.0)] = Field(
        1.0, description="smallest static safety factor s0 = C0/P0, P0 the ISO 76 equivalent static load")
    temperature_steel: Annotated[Temperature, Positive, Plausible(250.0, 1500.0)] = Field(
        423.15, description="highest temperature of rings, balls and journal (K): 150 °C, the "
        "dimensional-stability limit of standard bearing steel")
    temperature_grease: Annotated[Temperature, Positive, Plausible(250.0, 1000.0)] | None = Field(
        None, description="highest temperature of a greased bearing's rings (K); none: no grease named")
    orbit_ratio: Annotated[Number, Positive, Plausible(0.1, 100.0)] = Field(
        1.5, description="largest orbit radius at a bearing plane over its radial clearance")
    housing_force_radial: Annotated[Force, Positive, Plausible(1.0, 1e9)] | None = Field(
        None, description="largest radial force into a housing (N); none: not checked")
    housing_force_axial: Annotated[Force, Positive, Plausible(1.0, 1e9)] | None = Field(
        None, description="largest axial force into a housing (N); none: not checked")
    penetration: Annotated[Length, Positive, Plausible(1e-8, 1e-2)] = Field(
        5.0e-5, description="largest contact penetration the contact laws are taken as valid for (m)")
    required_drops: Annotated[Count, Field(ge=1, le=10**9)] = Field(
        10, description="drops a bearing must survive: rolling-contact life (L10) and wear are judged against it")
    clearance_growth: Annotated[Length, Positive, Plausible(1e-7, 1e-2)] = Field(
        5.0e-5, description="radial clearance growth by wear at which the bearing is worn out (m)")


class Uncertainty(_Model):
    """What nobody controls at a drop, drawn by `rotordrop assess --samples N` (docs/assessment.md,
    "The spread: ensembles": what is drawn, from which distribution, and why)."""

    samples: Annotated[Count, Field(ge=1, le=100_000)] = Field(
        64, description="drops in the ensemble (--samples overrides); 59 is the fewest with which "
        "no exceedance can show P(exceed) < 5 % at 90 % confidence")
    seed: Annotated[Count, Field(ge=0, le=2**32 - 1)] = Field(
        0, description="seed of the draws: the same seed and samples give the same drops")
    phases: Literal["independent", "common", "fixed"] = Field(
        "independent", description="independent: the unbalance, couple-unbalance and eccentric "
        "phases each drawn from U[0, 2π) (the rotor's unbalance geometry unknown and the instant of "
        "the drop random); common: one angle from U[0, 2π) added to all three (the geometry known, "
        "only the instant random); fixed: the scenario's phases")
    friction_band: Annotated[Number, NonNegative, Plausible(0.0, 0.9)] = Field(
        0.2, description="b: every friction coefficient (μ_dynamic and μ_static together) is scaled "
        "by a factor from U[1 − b, 1 + b]; 0: not drawn (an assumption, docs/assessment.md)")
    friction_scaling: Literal["per_contact", "common"] = Field(
        "per_contact", description="per_contact: one factor for each bearing's pad and bore "
        "contact; common: one factor for all four")
    verdict: Literal["exceedance", "p95"] = Field(
        "exceedance", description="exceedance: PASS if the upper confidence bound of P(exceed) is "
        "at most the target for every check; p95: PASS if the P95 of every check is within its limit")
    target: Annotated[Number, Positive, Plausible(1e-4, 0.5)] = Field(
        0.05, description="largest acceptable probability that a drop exceeds a limit")
    confidence: Annotated[Number, Positive, Plausible(0.5, 0.999)] = Field(
        0.9, description="two-sided confidence level of the P95 interval and of the exceedance interval")
class Wear(_Model):
    """Archard wear of the touchdown contacts (docs/assessment.md §6): worn volume
    V = K W / H from the sliding work W. Both values are assumptions: set them from test data of
    the actual material pair."""

    coefficient: Annotated[Number, Positive, Plausible(1e-9, 1e-1)] = Field(
        7.0e-5, description="dimensionless Archard wear coefficient K of the pad and journal "
        "against the ring (7e-5 with H = 7 GPa: k = K/H = 1e-5 mm³/(N m), mild dry wear of "
        "hardened steel on steel)")
    hardness: Annotated[Pressure, Positive, Plausible(1e8, 4e10)] = Field(
        7.0e9, description="indentation hardness H of the softer surface (Pa); 7 GPa ≈ 700 HV, "
        "through-hardened bearing steel")


Fraction = Annotated[Number, NonNegative, Plausible(0.0, 1.0)]


class Thermal(_Model):
    """The lumped thermal network of each touchdown bearing (docs/assessment.md §4: the source
    or the reasoning of every default). One block for both bearings; capacities come from each
    bearing's catalogue geometry."""

    ambient: Annotated[Temperature, Positive, Plausible(200.0, 600.0)] = Field(
        293.15, description="ambient and initial temperature of every node (K)")
    specific_heat_steel: Annotated[SpecificHeat, Positive, Plausible(100.0, 2000.0)] = Field(
        475.0, description="specific heat of the bearing steel and the rotor (J/(kg K)); AISI 52100")
    specific_heat_ceramic: Annotated[SpecificHeat, Positive, Plausible(100.0, 2000.0)] = Field(
        690.0, description="specific heat of Si3N4 balls (J/(kg K))")
    journal_length: Annotated[Length, Positive, Plausible(1e-4, 1.0)] | None = Field(
        None, description="axial length of the rotor shell lumped into the journal node (m); "
        "default: the width of the bearing's rings")
    journal_depth: Annotated[Length, Positive, Plausible(1e-4, 0.1)] = Field(
        5.0e-3, description="radial depth of that shell (m): the heat-penetration depth of a "
        "drop of a few seconds")
    housing_mass: Annotated[Mass, Positive, Plausible(1e-3, 1e5)] | None = Field(
        None, description="steel mass of the housing node (kg); default: the bearing's housing.mass")
    journal_ring_conductance: Annotated[Conductance, NonNegative, Plausible(0.0, 1e3)] = Field(
        0.0, description="journal–inner ring conductance through the intermittent contact (W/K)")
    ball_ring_conductance: Annotated[Conductance, Positive, Plausible(1e-4, 1e3)] = Field(
        0.5, description="conductance of the ball set to one ring, per row of balls (W/K)")
    fit_coefficient: Annotated[HeatTransferCoefficient, Positive, Plausible(1.0, 1e6)] = Field(
        3000.0, description="contact heat-transfer coefficient of the outer ring's seat in the "
        "housing, over the ring's outside surface (W/(m² K))")
    housing_area: Annotated[Area, Positive, Plausible(1e-5, 100.0)] = Field(
        0.05, description="housing surface exchanging heat with the ambient (m²)")
    housing_convection: Annotated[HeatTransferCoefficient, NonNegative, Plausible(0.0, 1e4)] = Field(
        10.0, description="heat-transfer coefficient housing–ambient (W/(m² K)); free convection")
    journal_convection: Annotated[HeatTransferCoefficient, NonNegative, Plausible(0.0, 1e4)] = Field(
        50.0, description="heat-transfer coefficient of the journal's surface to the air (W/(m² K))")
    expansion_steel: Annotated[Expansion, Positive, Plausible(1e-7, 1e-4)] = Field(
        12.0e-6, description="linear thermal expansion of the bearing steel (1/K)")
    expansion_ceramic: Annotated[Expansion, Positive, Plausible(1e-7, 1e-4)] = Field(
        3.2e-6, description="linear thermal expansion of Si3N4 balls (1/K)")
    partition_face: Fraction = Field(
        0.5, description="share of the pad-face heat that goes into the journal (the rest: inner ring)")
    partition_bore: Fraction = Field(
        0.5, description="share of the bore-contact heat that goes into the journal (the rest: inner ring)")
    support_inner: Fraction = Field(
        0.25, description="share of the ball set's heat (drag torque, ball damping) into the inner ring")
    support_balls: Fraction = Field(
        0.5, description="share of the ball set's heat into the balls (the rest: outer ring; "
        "support_inner + support_balls ≤ 1)")


class Scenario(_Model):
    name: str = Field("custom", description="the scenario's name, in titles and results.nc's attrs")
    description: str = Field("", description="what the scenario is, in a sentence")
    citation: str = Field("", description="where its data come from")
    assumptions: dict[str, str] = Field(default_factory=dict, description="assumed values and why")
    catalogue: dict[str, dict] = Field(
        default_factory=dict, description="bearings of your own, a [catalogue.\"NAME\"] table each in the "
        "built-in catalogue's format, which upper.bearing and lower.bearing may name (docs/bearings.md §3.1)")
    rotor: Rotor = Rotor()
    drop: Drop = Drop()
    eccentric: Eccentric = Eccentric()
    amb: AMB = AMB()
    prescribed: Prescribed = Prescribed()
    environment: Environment = Environment()
    upper: TouchdownBearing = Field(default_factory=_upper_default)
    lower: TouchdownBearing = Field(default_factory=_lower_default)
    solver: Solver = Solver()
    limits: Limits = Limits()
    uncertainty: Uncertainty = Uncertainty()
    wear: Wear = Wear()
    thermal: Thermal = Thermal()
    #: the dotted-path overrides `load_scenario` applied (path -> value as given), shown in a
    #: run's title and its results' attrs; a record, not a parameter (not in `to_toml`)
    _overrides: dict = PrivateAttr(default_factory=dict)

    @property
    def overrides(self) -> dict:
        """The overrides this scenario was loaded with (path -> value as given)."""
        return dict(self._overrides)
