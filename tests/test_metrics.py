"""Summary metrics, ellipse fit and whirl classification on synthetic data with known answers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from rotordrop.analysis.metrics import (
    METRICS,
    PAPER_METRICS,
    PAPER_ONLY_METRICS,
    REGISTRY,
    metric,
    metric_definitions,
    summarize,
)
from rotordrop.analysis.orbit import fit_ellipse, whirl
from rotordrop.testing import result_dataset

# ---------------------------------------------------------------------------------------
# a synthetic drop with known answers
# ---------------------------------------------------------------------------------------

G = 9.81
M = 45.0
DA = 0.2e-3  # axial clearance
CR = 0.2e-3  # radial clearance, both bearings
DT = 1.0e-5
T_END = 0.6
OMEGA0 = 20000 * 2 * math.pi / 60  # rad/s
TC = math.sqrt(2 * DA / G)  # free-fall time through the axial clearance
A1, A2 = 50e-6, 20e-6  # bounce amplitude before / after t = 0.15 s
F_BOUNCE = G * TC / (2 * math.pi * A1)  # bounce frequency: z is C1 at the impact
P_AX = 2000.0  # axial impact peak
TP = 2e-3  # impact pulse length
B_AX, C_AX = 100.0, 200.0  # late axial force: m g + B sin(2 pi 50 t) + C (t - 0.1)
R_UP = 0.079e-3  # upper orbit: circle of diameter 0.158 mm, forward synchronous
A_LO, B_LO, ANG_LO = 0.225e-3 / 2, 0.200e-3 / 2, 0.5  # lower orbit ellipse (semi-axes)
RATIO_LO = -0.5  # lower orbit: backward whirl at half the spin speed
T_RAD_UP, T_RAD_LO = 0.02, 0.03  # first radial contacts
T_RAMP = 0.05  # upper ring spin-up ramp length


def spin(t):
    return OMEGA0 * (1.0 - 0.1 * t)


def spin_angle(t):
    return OMEGA0 * (t - 0.05 * t * t)


def make_drop(t_end=T_END):
    t = np.round(np.arange(0.0, t_end + DT / 2, DT), 12)
    n = t.size
    tau = t - TC
    after = t >= TC

    # rotor axial motion: free fall, then bounces about the contact level
    amp = np.where(t < 0.15, A1, A2)
    z = np.where(after, -DA - amp * np.sin(2 * math.pi * F_BOUNCE * tau), -0.5 * G * t * t)
    pen_ax_up = -z - DA
    c_ax_up = (pen_ax_up > 0).astype(float)

    # axial force
    fax = np.zeros(n)
    pulse = after & (tau < TP)
    fax[pulse] = P_AX * np.sin(math.pi * tau[pulse] / TP)
    late = after & (tau >= TP)
    fax[late] = M * G + B_AX * np.sin(2 * math.pi * 50 * t[late]) + C_AX * np.clip(t[late] - 0.1, 0, None)

    omega = spin(t)
    phi = spin_angle(t)

    # upper orbit: small circle before the drop, then a forward synchronous circle R_UP
    ux = np.where(after, R_UP * np.cos(phi), 5e-6 * np.cos(phi))
    uy = np.where(after, R_UP * np.sin(phi), 5e-6 * np.sin(phi))
    # lower orbit: a tilted ellipse traversed backward at -0.5 spin, off-centre by (3, -2) um
    psi = RATIO_LO * phi
    ex, ey = A_LO * np.cos(psi), B_LO * np.sin(psi)
    lx = 3e-6 + ex * math.cos(ANG_LO) - ey * math.sin(ANG_LO)
    ly = -2e-6 + ex * math.sin(ANG_LO) + ey * math.cos(ANG_LO)
    lx = np.where(after, lx, 1e-6)
    ly = np.where(after, ly, 0.0)

    c_rad_up = (t >= T_RAD_UP).astype(float)
    c_rad_lo = ((t >= T_RAD_LO) & (np.mod(np.round((t - T_RAD_LO) / DT), 1000) < 800)).astype(float)

    # ring speeds: upper ramps to the rotor speed over T_RAMP after its first contact (TC);
    # lower saturates at 80 % of the rotor speed (never reaches 90 %)
    s_up = np.clip((t - TC) / T_RAMP, 0.0, 1.0)
    ring_up = s_up * omega
    s_lo = np.clip((t - T_RAD_LO) / T_RAMP, 0.0, 0.8)
    ring_lo = s_lo * omega

    def gauss(peak, t0, w):
        return peak * np.exp(-(((t - t0) / w) ** 2))

    t_grid = lambda v: t[int(round(v / DT))]  # noqa: E731 - a time on the grid
    frad_up = gauss(2390.0, t_grid(0.021), 1e-3)
    frad_lo = gauss(1500.0, t_grid(0.031), 1e-3)
    pen_rad_up = gauss(3e-6, t_grid(0.021), 1e-3) - 1e-6
    pen_rad_lo = gauss(5e-6, t_grid(0.031), 1e-3) - 1e-6

    e_diss = 10.0 * t / t[-1]
    e_res = 0.01 * np.sin(2 * math.pi * t / t[-1])  # max |.| = 0.01 at a quarter, the minimum at 3/4
    e_res[np.argmin(e_res)] = -0.02  # the largest excursion is negative

    two = lambda a, b: np.stack([a, b], axis=1)  # noqa: E731
    ds = result_dataset(
        {
            "rotor_x": ux * 0.5,
            "rotor_y": uy * 0.5,
            "rotor_z": z,
            "rotor_speed": omega,
            "orbit_x": two(ux, lx),
            "orbit_y": two(uy, ly),
            "orbit_rel_x": two(ux, lx),
            "orbit_rel_y": two(uy, ly),
            "ring_speed": two(ring_up, ring_lo),
            "axial_force": two(fax, np.zeros(n)),
            "radial_force": two(frad_up, frad_lo),
            "contact_axial": two(c_ax_up, np.zeros(n)),
            "contact_radial": two(c_rad_up, c_rad_lo),
            "penetration_axial": two(pen_ax_up, np.full(n, -DA)),
            "penetration_radial": two(pen_rad_up, pen_rad_lo),
            "max_ball_load": two(gauss(900.0, t_grid(0.01), 1e-3), gauss(400.0, t_grid(0.04), 1e-3)),
            "max_hertz_pressure": two(gauss(2.1e9, t_grid(0.01), 1e-3), gauss(1.4e9, t_grid(0.04), 1e-3)),
            "housing_force_axial": two(fax * 1.01, np.zeros(n)),
            "housing_force_radial": two(frad_up * 0.98, frad_lo * 0.97),
            "friction_energy": two(3.0 * t / t[-1], 1.5 * t / t[-1]),
            "energy_dissipated": e_diss,
            "energy_residual": e_res,
            "radial_clearance": [CR, CR],
        },
        t,
        attrs={
            "rotor_mass_kg": M,
            "gravity_m_s2": G,
            "nominal_speed_rad_s": OMEGA0,
            "axial_clearance_m": DA,
            "solver_method": "LSODA",
            "solver_steps": np.int64(12345),
            "solver_nfev": 67890,
            "solver_rejected": 12,
            "solver_status": 0,
            "wall_time_s": np.float64(4.5),
        },
    )
    return ds


@pytest.fixture(scope="module")
def drop():
    return make_drop()


@pytest.fixture(scope="module")
def summary(drop):
    return summarize(drop)


# ---------------------------------------------------------------------------------------
# summarize
# ---------------------------------------------------------------------------------------


def test_keys_match_definitions_and_units(summary):
    defs = metric_definitions()
    assert list(summary) == list(defs)
    assert all(isinstance(v, str) and v for v in defs.values())
    suffixes = ("_N", "_m", "_s", "_J", "_Pa", "_rad_s", "_K")
    dimensionless = ("whirl_", "whirl_frequency_ratio_", "contact_fraction_", "penetration_suspect_",
                     "energy_residual_relative", "heat_residual_relative", "solver_", "fatigue_", "drops_to_")
    for k in summary:
        assert k.endswith(suffixes) or k.startswith(dimensionless), k


_SUFFIX_UNIT = (("_rad_s", "rad/s"), ("_Pa", "Pa"), ("_N", "N"), ("_J", "J"), ("_m", "m"), ("_s", "s"),
                ("_K", "K"))


def test_registry_units_agree_with_the_key_suffixes():
    for m in METRICS + PAPER_ONLY_METRICS:
        want = next((u for suf, u in _SUFFIX_UNIT if m.key.endswith(suf)), "")
        if m.key.startswith(("whirl_", "contact_fraction_")):
            want = ""
        assert m.unit == want, m.key
        assert m.definition and callable(m.compute)
    assert len(REGISTRY) == len(METRICS) + len(PAPER_ONLY_METRICS)  # keys unique


def test_paper_metrics_are_the_summary_metrics(drop, summary):
    """The paper study reports registry metrics: where it shares a metric with summarize,
    the value is the same (one definition, no second implementation)."""
    from rotordrop.studies.paper import paper_metrics

    paper = paper_metrics(drop)
    assert set(paper) == set(PAPER_METRICS)
    for name, key in PAPER_METRICS.items():
        if key in summary:
            want = summary[key]
            assert (math.isnan(paper[name]) if want is None else paper[name] == want), name
    assert metric("paper.mean_axial_force_late_N").key == "mean_axial_force_after_0p1s_N"
    assert metric("peak_radial_force_N.upper") is None and metric("peak_axial_force_N").unit == "N"


def test_json_serialisable(summary):
    text = json.dumps(summary, allow_nan=False)
    back = json.loads(text)
    assert back == summary
    for v in summary.values():
        assert v is None or isinstance(v, (bool, int, float, str))


def test_first_axial_contact_time_interpolated(drop, summary):
    t = summary["first_axial_contact_time_s"]
    assert t == pytest.approx(TC, abs=0.01 * DT)
    # the plain first sample would be off by up to one step: the interpolation is the point
    i = int(np.argmax(drop["contact_axial"].sel(bearing="upper").values > 0.5))
    assert float(drop.time[i]) >= t


def test_axial_forces(summary):
    # the pulse's crest falls between samples: within (pi dt / 2 TP)^2 / 2 ~ 3e-5
    assert summary["peak_axial_force_N"] == pytest.approx(P_AX, rel=1e-4)
    assert summary["mean_axial_force_after_0p1s_N"] == pytest.approx(M * G + C_AX * 0.25, rel=1e-5)
    assert summary["settled_axial_force_N"] == pytest.approx(M * G + C_AX * 0.47, rel=1e-5)


def test_rotor_axial_motion(summary):
    assert summary["max_rotor_axial_displacement_m"] == pytest.approx(DA + A1, rel=1e-5)
    assert summary["axial_depth_amplitude_0p2_0p5s_m"] == pytest.approx(2 * A2, rel=1e-4)


def test_radial_and_bearing_peaks(summary):
    assert summary["peak_radial_force_upper_N"] == pytest.approx(2390.0, rel=1e-12)
    assert summary["peak_radial_force_lower_N"] == pytest.approx(1500.0, rel=1e-12)
    assert summary["max_ball_load_upper_N"] == pytest.approx(900.0)
    assert summary["max_ball_load_lower_N"] == pytest.approx(400.0)
    assert summary["max_hertz_pressure_upper_Pa"] == pytest.approx(2.1e9)
    assert summary["max_hertz_pressure_lower_Pa"] == pytest.approx(1.4e9)
    assert summary["friction_energy_upper_J"] == pytest.approx(3.0)
    assert summary["friction_energy_lower_J"] == pytest.approx(1.5)
    assert summary["peak_housing_force_axial_upper_N"] == pytest.approx(1.01 * P_AX, rel=1e-4)
    assert summary["peak_housing_force_axial_lower_N"] == pytest.approx(0.0)
    assert summary["peak_housing_force_radial_upper_N"] == pytest.approx(0.98 * 2390.0)
    assert summary["peak_housing_force_radial_lower_N"] == pytest.approx(0.97 * 1500.0)


def test_penetrations_and_flags(drop, summary):
    assert summary["max_penetration_axial_upper_m"] == pytest.approx(A1, rel=1e-5)
    assert summary["max_penetration_axial_lower_m"] == pytest.approx(-DA)
    assert summary["max_penetration_radial_upper_m"] == pytest.approx(2e-6)
    assert summary["max_penetration_radial_lower_m"] == pytest.approx(4e-6)
    # 50 um axial > 10 % of 0.2 mm; lower: 4 um radial < 20 um, no axial contact
    assert summary["penetration_suspect_upper"] is True
    assert summary["penetration_suspect_lower"] is False
    relaxed = drop.copy()
    relaxed.attrs = dict(drop.attrs, axial_clearance_m=1e-3)
    assert summarize(relaxed)["penetration_suspect_upper"] is False
    tight = drop.copy()
    tight["radial_clearance"] = ("bearing", [CR, 30e-6])
    assert summarize(tight)["penetration_suspect_lower"] is True


def test_orbit_size(summary):
    assert summary["orbit_max_radius_upper_m"] == pytest.approx(R_UP, rel=1e-9)
    assert summary["orbit_major_upper_m"] == pytest.approx(2 * R_UP, rel=1e-3)
    assert summary["orbit_minor_upper_m"] == pytest.approx(2 * R_UP, rel=1e-3)
    assert summary["orbit_major_lower_m"] == pytest.approx(2 * A_LO, rel=1e-3)
    assert summary["orbit_minor_lower_m"] == pytest.approx(2 * B_LO, rel=1e-3)
    # max radius of the off-centre ellipse: a bit above the semi-major axis
    assert A_LO < summary["orbit_max_radius_lower_m"] < A_LO + math.hypot(3e-6, 2e-6) + 1e-9


def test_whirl_in_summary(summary):
    assert summary["whirl_upper"] == "forward"
    assert summary["whirl_frequency_ratio_upper"] == pytest.approx(1.0, rel=1e-3)
    assert summary["contact_fraction_upper"] == pytest.approx(1.0)
    assert summary["whirl_lower"] == "backward"
    assert summary["whirl_frequency_ratio_lower"] == pytest.approx(RATIO_LO, rel=1e-3)
    assert summary["contact_fraction_lower"] == pytest.approx(0.8, abs=1e-3)


def test_ring_spinup_and_speeds(summary):
    assert summary["ring_spinup_time_upper_s"] == pytest.approx(0.9 * T_RAMP, abs=1e-8)
    assert summary["ring_spinup_time_lower_s"] is None
    assert summary["ring_speed_end_upper_rad_s"] == pytest.approx(spin(T_END))
    assert summary["ring_speed_end_lower_rad_s"] == pytest.approx(0.8 * spin(T_END))
    assert summary["rotor_speed_end_rad_s"] == pytest.approx(spin(T_END))


def test_no_spinup_of_a_rotor_that_does_not_spin():
    """drop.speed = 0: the rotor's speed is rounding (1e-8 rad/s), the rings' friction noise
    (1e-6 rad/s); 90 % of nothing is reached at once, so spin-up also asks for 1 rad/s."""
    ds = make_drop().copy(deep=True)
    ds["rotor_speed"][:] = 8e-9
    ds["ring_speed"][:] = 2.6e-6
    s = summarize(ds)
    assert s["ring_spinup_time_upper_s"] is None and s["ring_spinup_time_lower_s"] is None


def test_energy_and_solver(summary):
    assert summary["energy_dissipated_J"] == pytest.approx(10.0)
    assert summary["energy_residual_relative"] == pytest.approx(0.02 / 10.0)
    assert summary["solver_method"] == "LSODA"
    assert summary["solver_steps"] == 12345 and isinstance(summary["solver_steps"], int)
    assert summary["solver_nfev"] == 67890
    assert summary["solver_rejected"] == 12
    assert summary["wall_time_s"] == pytest.approx(4.5)


def test_short_runs_give_none():
    short = summarize(make_drop(t_end=0.3))
    assert short["axial_depth_amplitude_0p2_0p5s_m"] is None
    assert short["mean_axial_force_after_0p1s_N"] is not None
    very_short = summarize(make_drop(t_end=0.05))
    assert very_short["mean_axial_force_after_0p1s_N"] is None
    assert very_short["first_axial_contact_time_s"] == pytest.approx(TC, abs=0.01 * DT)
    json.dumps(very_short, allow_nan=False)


def test_no_contact_and_nan():
    ds = make_drop().sel(time=slice(0.0, 0.005)).copy(deep=True)  # ends before the pad is reached
    ds["max_ball_load"][:] = np.nan
    s = summarize(ds)
    assert s["first_axial_contact_time_s"] is None
    assert s["whirl_upper"] == "none" and s["whirl_lower"] == "none"
    assert s["whirl_frequency_ratio_upper"] is None
    assert s["contact_fraction_upper"] == 0.0
    assert s["ring_spinup_time_upper_s"] is None
    assert s["max_ball_load_upper_N"] is None
    json.dumps(s, allow_nan=False)


def test_residual_of_a_run_that_dissipates_nothing_is_scaled_by_the_audits_floor():
    """Before its first contact a drop dissipates ~1e-27 J: the rounding-level residual is
    compared with what the energy audit's floor power (1 W) dissipates over the run, not
    divided by 1e-27 J (which read 4.7e19 and warned)."""
    from rotordrop.analysis.metrics import ENERGY_TARGET
    from rotordrop.solve.stepping import ENERGY_POWER_FLOOR

    ds = make_drop().sel(time=slice(0.0, 0.005)).copy(deep=True)
    span = float(ds.time[-1] - ds.time[0])
    ds["energy_dissipated"][:] = np.linspace(0.0, 2.6e-27, ds.sizes["time"])
    ds["energy_residual"][:] = np.linspace(0.0, 1.2e-7, ds.sizes["time"])
    s = summarize(ds)
    assert s["energy_residual_relative"] == pytest.approx(1.2e-7 / (ENERGY_POWER_FLOOR * span))
    assert s["energy_residual_relative"] < ENERGY_TARGET


def test_missing_variables_give_none(drop):
    s = summarize(drop.drop_vars(["max_hertz_pressure", "energy_residual"]))
    assert s["max_hertz_pressure_upper_Pa"] is None
    assert s["energy_residual_relative"] is None
    assert s["peak_axial_force_N"] == pytest.approx(P_AX, rel=1e-4)


def test_netcdf_round_trip(drop, summary, tmp_path):
    path = tmp_path / "run.nc"
    drop.isel(time=slice(None, None, 1)).to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as back:
        s = summarize(back.load())
    assert s.keys() == summary.keys()
    for k, v in summary.items():
        if isinstance(v, float):
            assert s[k] == pytest.approx(v, rel=1e-12), k
        else:
            assert s[k] == v, k


def test_degenerate_lengths(drop):
    for n in (0, 1, 2):
        s = summarize(drop.isel(time=slice(0, n)))
        json.dumps(s, allow_nan=False)
        assert s["first_axial_contact_time_s"] is None


# ---------------------------------------------------------------------------------------
# fit_ellipse
# ---------------------------------------------------------------------------------------


def _ellipse(a, b, ang, cx=0.0, cy=0.0, n=400, phase=None):
    th = np.linspace(0, 2 * np.pi, n, endpoint=False) if phase is None else phase
    ex, ey = a * np.cos(th), b * np.sin(th)
    return cx + ex * np.cos(ang) - ey * np.sin(ang), cy + ex * np.sin(ang) + ey * np.cos(ang)


@pytest.mark.parametrize("ang", [0.0, 0.5, -1.2, 1.5])
def test_fit_ellipse_recovers_axes(ang):
    x, y = _ellipse(0.225e-3 / 2, 0.200e-3 / 2, ang, 4e-6, -7e-6)
    f = fit_ellipse(x, y)
    assert f["method"] == "direct"
    assert f["major"] == pytest.approx(0.225e-3, rel=1e-6)
    assert f["minor"] == pytest.approx(0.200e-3, rel=1e-6)
    assert f["center_x"] == pytest.approx(4e-6, abs=1e-12)
    assert f["center_y"] == pytest.approx(-7e-6, abs=1e-12)
    d = (f["angle"] - ang + np.pi / 2) % np.pi - np.pi / 2  # axis direction, modulo pi
    assert abs(d) < 1e-6
    assert -np.pi / 2 < f["angle"] <= np.pi / 2


def test_fit_ellipse_noisy_rotating_orbit():
    rng = np.random.default_rng(1)
    th = np.linspace(0, 40 * np.pi, 4000)
    x, y = _ellipse(0.219e-3 / 2, 0.199e-3 / 2, 0.3, phase=th)
    x = x + rng.normal(0, 0.5e-6, x.size)
    y = y + rng.normal(0, 0.5e-6, y.size)
    f = fit_ellipse(x, y)
    assert f["major"] == pytest.approx(0.219e-3, rel=0.01)
    assert f["minor"] == pytest.approx(0.199e-3, rel=0.01)


def test_fit_ellipse_near_circle():
    x, y = _ellipse(0.079e-3, 0.079e-3 * (1 - 1e-7), 0.7)
    f = fit_ellipse(x, y)
    assert f["major"] == pytest.approx(0.158e-3, rel=1e-6)
    assert f["minor"] == pytest.approx(0.158e-3, rel=1e-6)
    x, y = _ellipse(0.079e-3, 0.079e-3, 0.0)
    f = fit_ellipse(x, y)
    assert f["major"] == pytest.approx(0.158e-3, rel=1e-9)
    assert f["minor"] == pytest.approx(0.158e-3, rel=1e-9)
    assert f["angle"] == 0.0


@pytest.mark.parametrize("n", [3, 4, 5])
def test_fit_ellipse_few_points_pca(n):
    x, y = _ellipse(2.0, 1.0, 0.4, 1.0, 2.0, n=n)
    f = fit_ellipse(x, y)
    assert f["method"] == "pca"
    # evenly spaced phases: 2 sqrt(2) sigma is exactly the full axis
    assert f["major"] == pytest.approx(4.0, rel=1e-9)
    assert f["minor"] == pytest.approx(2.0, rel=1e-9)
    assert f["center_x"] == pytest.approx(1.0) and f["center_y"] == pytest.approx(2.0)


def test_fit_ellipse_degenerate():
    f = fit_ellipse(np.linspace(0, 1, 50), np.linspace(0, 2, 50))  # a line
    assert f["method"] == "pca" and f["minor"] == pytest.approx(0.0, abs=1e-12)
    f = fit_ellipse([1.0, np.nan, 1.0], [2.0, 3.0, 2.0])
    assert f["major"] == 0.0 and f["center_x"] == 1.0
    f = fit_ellipse([], [])
    assert math.isnan(f["major"])
    with pytest.raises(ValueError):
        fit_ellipse([1, 2], [1])


# ---------------------------------------------------------------------------------------
# whirl
# ---------------------------------------------------------------------------------------

T = np.arange(0, 0.2, 1e-5)
W = 2000.0


def test_whirl_forward_and_backward_sign():
    for ratio, kind in [(1.0, "forward"), (0.3, "forward"), (-0.5, "backward"), (-3.0, "backward")]:
        x, y = CR * np.cos(ratio * W * T), CR * np.sin(ratio * W * T)
        w = whirl(x, y, T, W, contact=np.ones_like(T), clearance=CR)
        assert w["type"] == kind
        assert w["frequency_ratio"] == pytest.approx(ratio, rel=1e-6)
        assert w["contact_fraction"] == 1.0


def test_whirl_negative_spin():
    # spin about -z; an orbit turning clockwise turns with the spin
    x, y = CR * np.cos(-W * T), CR * np.sin(-W * T)
    w = whirl(x, y, T, -W, contact=np.ones_like(T), clearance=CR)
    assert w["type"] == "forward" and w["frequency_ratio"] == pytest.approx(1.0)
    x, y = CR * np.cos(W * T), CR * np.sin(W * T)
    w = whirl(x, y, T, -W, contact=np.ones_like(T), clearance=CR)
    assert w["type"] == "backward" and w["frequency_ratio"] == pytest.approx(-1.0)


def test_an_orbit_of_a_rotor_that_does_not_spin_has_no_whirl_direction():
    """drop.speed = 0: the spin is rounding (8e-9 rad/s); an orbit turning over it used to get a
    ratio of ~1e10 and a whirl direction."""
    x, y = CR * np.cos(-300.0 * T), CR * np.sin(-300.0 * T)
    w = whirl(x, y, T, 8e-9, contact=np.ones_like(T), clearance=CR)
    assert math.isnan(w["frequency_ratio"]) and w["type"] == "rub"
    slow = whirl(x, y, T, 1.0, contact=np.ones_like(T), clearance=CR)  # 1 rad/s spins
    assert slow["type"] == "backward" and slow["frequency_ratio"] == pytest.approx(-300.0)


def test_whirl_none():
    x, y = 0.5 * CR * np.cos(W * T), 0.5 * CR * np.sin(W * T)
    w = whirl(x, y, T, W, contact=np.zeros_like(T), clearance=CR)
    assert w["type"] == "none" and w["contact_fraction"] == 0.0 and math.isnan(w["frequency_ratio"])
    # contact from the radius when no flag is given: still inside the clearance
    assert whirl(x, y, T, W, clearance=CR)["type"] == "none"


def test_whirl_bouncing():
    # the rotor flies along straight chords between random impact points on the clearance
    # circle (5 ms per flight): brief contacts, no steady sense of rotation
    rng = np.random.default_rng(7)
    n_imp = 41
    ang = rng.uniform(0, 2 * np.pi, n_imp)
    t_imp = np.linspace(0, 0.2, n_imp)
    px, py = CR * np.cos(ang), CR * np.sin(ang)
    x, y = np.interp(T, t_imp, px), np.interp(T, t_imp, py)
    w = whirl(x, y, T, W, clearance=CR * 0.99)
    assert w["type"] == "bouncing"
    assert 0.0 < w["contact_fraction"] < 0.5


def test_whirl_rub():
    # mostly in contact, rocking +-40 deg on the clearance circle: no steady rotation
    a = np.deg2rad(40) * np.sin(2 * np.pi * 25 * T)
    x, y = CR * np.cos(a), CR * np.sin(a)
    contact = (np.mod(T, 0.01) < 0.009).astype(float)
    w = whirl(x, y, T, W, contact=contact, clearance=CR)
    assert w["type"] == "rub"
    assert w["contact_fraction"] == pytest.approx(0.9, abs=0.01)
    assert abs(w["frequency_ratio"]) < 0.01


def test_whirl_window_starts_at_first_contact():
    # backward before contact (free orbit) and forward after it: the window decides
    phase = np.where(T < 0.05, -W * T, -W * 0.05 + W * (T - 0.05))
    x, y = CR * np.cos(phase), CR * np.sin(phase)
    contact = (T >= 0.05).astype(float)
    w = whirl(x, y, T, W, contact=contact, clearance=CR)
    assert w["type"] == "forward" and w["frequency_ratio"] == pytest.approx(1.0, rel=1e-3)
    assert w["contact_fraction"] == pytest.approx(1.0)


def test_whirl_slow_rotation_is_not_steady():
    # in contact, creeping forward by less than one turn over the window -> rub
    x, y = CR * np.cos(20 * T), CR * np.sin(20 * T)
    w = whirl(x, y, T, W, contact=np.ones_like(T), clearance=CR)
    assert w["type"] == "rub"
    assert w["frequency_ratio"] == pytest.approx(0.01, rel=1e-6)
