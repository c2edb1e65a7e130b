"""The verdict (docs/assessment.md): stresses against closed forms and hand values, margins and
their sense, the verdict line, `run --check`'s exit status, streamed runs, study margins."""

import json
import math

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from rotordrop.assess import stress
from rotordrop.assess.criteria import Check
from rotordrop.assess.verdict import assess, assessment_block, case_metrics, verdict_line
from rotordrop.bearings.catalogue import get_bearing
from rotordrop.bearings.hertz import race_contact
from rotordrop.cli import app
from rotordrop.scenario import load_scenario
from rotordrop.simulate import simulate
from rotordrop.testing import result_dataset

G = 9.80665


def _dataset(n=5, **values):
    """A two-bearing dataset whose every variable the stress module reads is `values` or 0."""
    t = np.linspace(0.0, 0.04, n)
    names = (
        "max_ball_load",
        "support_load_radial",
        "support_load_axial",
        "penetration_axial",
        "penetration_radial",
        "orbit_x",
        "orbit_y",
        "housing_force_radial",
        "housing_force_axial",
    )
    data = {k: np.broadcast_to(np.asarray(values.get(k, 0.0), float), (n, 2)).copy() for k in names}
    data["radial_clearance"] = np.array([2e-4, 2e-4])
    return result_dataset(data, t)


# ------------------------------------------------------------------ stresses


def test_raceway_pressures_are_hertz_formula_of_the_ball_load():
    """p = 3Q/(2πab) of each raceway's own ellipse (Harris & Kotzalas ch. 6, docs/bearings.md §2),
    and the cube-root law: eight times the load, twice the pressure."""
    sc = load_scenario("Pang2023")
    q = np.array([[100.0, 50.0], [800.0, 400.0]])
    out = stress.derive(_dataset(2, max_ball_load=q), sc)
    for b, name in enumerate(("upper", "lower")):
        data = get_bearing(getattr(sc, name).bearing)
        for race in ("inner", "outer"):
            rc = race_contact(data.D_w, data.d_m, data.alpha0, getattr(data, f"f_{race[0]}"), race)
            a, bb = rc.semi_axes(q[0, b])
            p = out[f"hertz_pressure_{race}"].values[:, b]
            assert p[0] == pytest.approx(3.0 * q[0, b] / (2.0 * math.pi * a * bb), rel=1e-12)
            assert p[1] / p[0] == pytest.approx(2.0, rel=1e-12)
        # the kernel's max_hertz_pressure coefficient is the larger of the two (the outer here)
        assert data.C_p == max(data.hertz.inner.C_p, data.hertz.outer.C_p) == data.hertz.outer.C_p


@pytest.mark.parametrize(
    ("fr", "fa", "p0_upper", "p0_lower"),
    [
        # upper: 71913C-FC face-to-face pair, X0 = 1, Y0 = 2 × 0.46; lower: 61809, X0 = 0.6, Y0 = 0.5
        (1000.0, 0.0, 1000.0, 1000.0),
        (0.0, 1000.0, 920.0, 500.0),
    ],
)
def test_iso76_equivalent_static_load_and_s0_by_hand(fr, fa, p0_upper, p0_lower):
    sc = load_scenario("Pang2023")
    ds = _dataset(support_load_radial=fr, support_load_axial=-fa)  # the sign of Fa does not matter
    ds = ds.assign(stress.derive(ds, sc))
    np.testing.assert_allclose(
        ds.equivalent_static_load.values[0], [p0_upper, p0_lower], rtol=1e-12
    )
    c0 = [2 * 26_900.0, 5_600.0]  # 2 C0r of the pair, C0r (docs/data.md §1.3)
    np.testing.assert_allclose(ds.static_rating.values, c0)
    s0 = {c.bearing: c.value for c in stress.checks(ds, sc) if c.criterion == "static_safety"}
    assert s0 == pytest.approx({"upper": c0[0] / p0_upper, "lower": c0[1] / p0_lower}, rel=1e-12)


def test_single_row_angular_contact_factors():
    """ISO 76 one row: P0 = max(0.5 Fr + 0.46 Fa, Fr) at 15° against C0r."""
    sc = load_scenario("Pang2023", {"upper.arrangement": "single"})
    for fr, fa, p0 in ((1000.0, 0.0, 1000.0), (0.0, 1000.0, 460.0), (1000.0, 2000.0, 1420.0)):
        ds = _dataset(support_load_radial=fr, support_load_axial=fa)
        out = stress.derive(ds, sc)
        assert float(out["equivalent_static_load"].values[0, 0]) == pytest.approx(p0, rel=1e-12)
        assert float(out["static_rating"].values[0]) == 26_900.0


def test_time_above_the_limit():
    sc = load_scenario("Pang2023", {"limits.hertz_pressure": "1000 MPa"})
    c_p = get_bearing(sc.lower.bearing).hertz.outer.C_p
    q_limit = (1e9 / c_p) ** 3
    q = np.zeros((5, 2))
    q[1:3, 1] = 2 * q_limit  # samples 1 and 2 over: two steps of 10 ms
    out = stress.derive(_dataset(max_ball_load=q), sc)
    np.testing.assert_allclose(out["hertz_time_above_limit"].values, [0.0, 0.02])


def test_a_settled_rotor_loads_the_pair_with_its_weight():
    """A real static case: after a drop without spin the rotor rests on the upper pair, whose ball
    set carries (M + m_ring) g axially; P0 = Fr + 0.92 Fa of that load."""
    sc = load_scenario(
        "Pang2023",
        {
            "eccentric.angle": 0.0,
            "rotor.unbalance.balance_grade": 0.0,
            "drop.speed": 0.0,
            "drop.duration": "0.15 s",
        },
    )
    ds = simulate(sc).dataset.isel(time=slice(-200, None)).sel(bearing="upper")
    from rotordrop.solve import layout as L
    from rotordrop.solve.model import build_model

    m_ring = build_model(sc).p[L.pb(0) + L.B_MB]
    fa, fr = ds.support_load_axial.values, ds.support_load_radial.values
    assert np.mean(fa) == pytest.approx((sc.rotor.mass + m_ring) * G, rel=1e-3)
    np.testing.assert_allclose(ds.equivalent_static_load.values, fr + 0.92 * fa, rtol=1e-12)


def test_bearings_without_balls_get_no_stress_checks():
    sc = load_scenario("Pang2023", {"upper.support": "lumped"})
    ds = _dataset(max_ball_load=100.0, penetration_radial=1e-5)
    new, block = assess(ds, sc, modules=(stress,))
    assert np.isnan(new["hertz_pressure_inner"].sel(bearing="upper")).all()
    judged = {(c["criterion"], c["bearing"]) for c in block["checks"]}
    assert ("hertz_pressure_inner", "lower") in judged and ("static_safety", "lower") in judged
    assert not any(
        b == "upper" and (k.startswith("hertz") or k == "static_safety") for k, b in judged
    )
    assert ("penetration_radial", "upper") in judged and ("orbit_ratio", "upper") in judged
    assert block["notes"] == ["upper: support 'lumped' has no balls, no stress checks"]


def test_housing_forces_are_checked_only_when_their_limit_is_set():
    ds = _dataset(housing_force_radial=3000.0, housing_force_axial=-500.0)
    names = {
        c.criterion
        for c in stress.checks(
            ds.assign(stress.derive(ds, load_scenario("Pang2023"))), load_scenario("Pang2023")
        )
    }
    assert not names & {"housing_force_radial", "housing_force_axial"}
    sc = load_scenario(
        "Pang2023", {"limits.housing_force_radial": "2 kN", "limits.housing_force_axial": "1 kN"}
    )
    got = {
        (c.criterion, c.bearing): (c.value, c.passed)
        for c in stress.checks(ds.assign(stress.derive(ds, sc)), sc)
    }
    assert got[("housing_force_radial", "lower")] == (3000.0, False)
    assert got[("housing_force_axial", "upper")] == (500.0, True)


# ------------------------------------------------------------------ margins, order, verdict line


def test_margin_sense_and_unknown_values():
    assert Check("p", "lower", 5e9, 4e9, "Pa").margin == pytest.approx(-0.25)
    assert Check("p", "lower", 3e9, 4e9, "Pa").passed
    s0 = Check("static_safety", "upper", 0.5, 1.0, "1", "min")
    assert s0.margin == pytest.approx(-0.5) and not s0.passed
    assert Check("static_safety", "lower", math.inf, 1.0, "1", "min").passed  # never loaded
    assert not Check("p", "upper", math.nan, 4e9, "Pa").passed


def test_governing_first_and_the_verdict_line():
    checks = [
        Check("orbit_ratio", "upper", 1.2, 1.5, "1"),
        Check("hertz_pressure_outer", "lower", 5.317e9, 4.2e9, "Pa"),
        Check("penetration_radial", "lower", 6e-5, 5e-5, "m"),
    ]
    block = assessment_block(checks)
    assert [c["criterion"] for c in block["checks"]] == [
        "hertz_pressure_outer",
        "penetration_radial",
        "orbit_ratio",
    ]
    assert block["governing"] == block["checks"][0] and block["passed"] is False
    # the governing check, and how many others fail: one line must not read as the only failure
    assert verdict_line(block) == (
        "FAIL: hertz_pressure_outer 5317 MPa vs 4200 MPa (lower); 1 other check fails"
    )
    three = assessment_block([*checks, Check("orbit_ratio", "lower", 1.6, 1.5, "1")])
    assert verdict_line(three).endswith("(lower); 2 other checks fail")
    assert (
        verdict_line(assessment_block([Check("temperature_steel", "upper", 473.15, 423.15, "K")]))
        == "FAIL: temperature_steel 200 °C vs 150 °C (upper)"
    )
    assert (
        verdict_line(
            assessment_block([Check("housing_force_radial", "lower", 12500.0, 10000.0, "N")])
        )
        == "FAIL: housing_force_radial 12.5 kN vs 10 kN (lower)"
    )
    assert (
        verdict_line(assessment_block([Check("static_safety", None, 0.45, 1.0, "1", "min")]))
        == "FAIL: static_safety 0.45 vs 1"
    )
    assert verdict_line(assessment_block(checks[:1])) == "PASS"
    assert assessment_block([])["passed"] is False  # nothing judged is no pass
    assert (
        json.loads(
            json.dumps(
                assessment_block([Check("s", "u", math.inf, 1.0, "1", "min")]), allow_nan=False
            )
        )["checks"][0]["value"]
        is None
    )


def test_case_metrics_are_flat_margins():
    block = assessment_block(
        [
            Check("orbit_ratio", "upper", 1.2, 1.5, "1"),
            Check("hertz_pressure_outer", "lower", 5.317e9, 4.2e9, "Pa"),
        ]
    )
    m = case_metrics(block)
    assert m["passed"] is False and m["governing"] == "hertz_pressure_outer (lower)"
    assert m["margin"] == pytest.approx(-0.266, abs=1e-3)
    assert m["margins"]["orbit_ratio"]["upper"] == pytest.approx(0.2)


# ------------------------------------------------------------------ runs, CLI, streams, studies

SHORT = ["Pang2023-centric", "--set", "drop.duration=0.02 s", "--no-progress", "--no-figures"]


def test_run_check_exit_status(tmp_path):
    runner = CliRunner()
    passing = runner.invoke(
        app,
        [
            "run",
            *SHORT,
            "--out",
            str(tmp_path / "a"),
            "--check",
            "--set",
            "limits.penetration=1 mm",
        ],
    )
    assert passing.exit_code == 0, passing.output
    assert passing.output.rstrip().splitlines()[-1] == "PASS"
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["assessment"]["passed"] is True
    failing = runner.invoke(
        app,
        [
            "run",
            *SHORT,
            "--out",
            str(tmp_path / "b"),
            "--check",
            "--set",
            "limits.penetration=1 mm",
            "--set",
            "limits.hertz_pressure=1000 MPa",
        ],
    )
    assert failing.exit_code == 3, failing.output
    last = failing.output.rstrip().splitlines()[-1]
    assert last.startswith("FAIL: hertz_pressure_")
    assert last.endswith("vs 1000 MPa (upper); 1 other check fails")
    unchecked = runner.invoke(
        app,
        ["run", *SHORT, "--out", str(tmp_path / "c"), "--set", "limits.hertz_pressure=1000 MPa"],
    )
    assert unchecked.exit_code == 0 and "FAIL: hertz_pressure_" in unchecked.output


def test_streamed_run_has_the_derived_variables(tmp_path):
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.01, "solver.store_ball_loads": True})
    a = simulate(sc)
    b = simulate(sc, stream_to=tmp_path / "results.nc")
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as on_disk:
        assert on_disk.attrs["complete"] == 1
        for name in (
            "hertz_pressure_inner",
            "hertz_pressure_outer",
            "ball_hertz_pressure_inner",
            "ball_hertz_pressure_outer",
            "equivalent_static_load",
            "static_rating",
            "hertz_time_above_limit",
        ):
            np.testing.assert_array_equal(on_disk[name].values, a.dataset[name].values)
            assert on_disk[name].attrs["units"] == a.dataset[name].attrs["units"]
        larger = np.fmax(on_disk.hertz_pressure_inner, on_disk.hertz_pressure_outer)
        np.testing.assert_allclose(
            larger, on_disk.max_hertz_pressure, rtol=1e-12
        )  # the kernel's observable
        per_ball = np.fmax(
            on_disk.ball_hertz_pressure_inner, on_disk.ball_hertz_pressure_outer
        ).max("ball")
        np.testing.assert_allclose(per_ball, on_disk.max_hertz_pressure, rtol=1e-12)
    assert b.summary["assessment"] == a.summary["assessment"]


def test_study_case_table_has_margins_and_the_design_map(tmp_path):
    from rotordrop.studies import open_study, run_study

    p = tmp_path / "study.toml"
    p.write_text("""
[study]
name = "tiny-verdict"
base = "Pang2023-centric"
[study.set]
"drop.duration" = "0.003 s"
[[axis]]
path = "rotor.mass"
values = ["45 kg"]
[[axis]]
path = "limits.hertz_pressure"
values = ["1000 MPa", "100 MPa"]
""")
    out = run_study(p, tmp_path / "out", executor="serial", progress=False)
    ds = open_study(out)
    # before the first contact the upper pair's balls carry their preload, ≈ 600 MPa
    np.testing.assert_array_equal(ds["assessment.passed"].values, [[1, 0]])
    assert (ds["assessment.margin"].values[:, 1] < 0).all() and (
        ds["assessment.margin"].values[:, 0] >= 0
    ).all()
    assert "assessment.margins.hertz_pressure_inner.upper" in ds
    assert (out / "figures" / "design_map.png").stat().st_size > 0


def test_a_failed_run_is_judged_on_its_valid_part():
    """After the state turns non-finite a failing integrator's samples are nonsense: the verdict,
    like the metrics, covers only the valid part, and says so."""
    from rotordrop.analysis.status import summarize_run
    from rotordrop.simulate import _assessment

    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.01})
    ds = simulate(sc).dataset.copy(deep=True)
    ds.attrs["solver_status"] = -1
    ds["rotor_z"][100:] = np.nan
    ds["hertz_pressure_outer"][100:] = 9e9  # the nonsense after the failure
    block = _assessment(ds, sc, summarize_run(ds))
    outer = [c["value"] for c in block["checks"] if c["criterion"] == "hertz_pressure_outer"]
    assert max(outer) < 4.2e9
    assert block["notes"][0].startswith("the run did not finish")


def test_a_raised_flag_is_named_without_numbers():
    block = assessment_block([Check("whirl_runaway", "upper", 1.0, 0.0, "1")])
    assert verdict_line(block) == "FAIL: whirl_runaway (upper)"
    block = assessment_block(
        [
            Check("whirl_runaway", "upper", 1.0, 0.0, "1"),
            Check("whirl_runaway", "lower", 1.0, 0.0, "1"),
        ]
    )
    assert verdict_line(block) == "FAIL: whirl_runaway (upper); 1 other check fails"
