"""The ensemble (`rotordrop assess --samples N`, docs/assessment.md "The spread: ensembles"): the
draws, the order-statistic interval of the P95, the exceedance interval, resume, exit codes.
Fast tests use the fake runner (its checks have closed-form exceedance probabilities)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats
from typer.testing import CliRunner

from rotordrop.assess.ensemble import (
    MU_KEYS,
    PHASE_PATHS,
    aggregate,
    draw_inputs,
    exceedance_interval,
    quantile_interval,
    run_ensemble,
)
from rotordrop.cli import app
from rotordrop.errors import InputError
from rotordrop.scenario import load_scenario
from rotordrop.testing import FakeRunner

FAKE = FakeRunner(assessment=True, write_files=False)
TWO_PI = 2 * math.pi
P_HERTZ = math.acos(0.8) / math.pi  # fake_assessment: P(3 + 1.5 cos φ > 4.2)
P_SAFETY = 1 / 3  # P(2 + sin φ < 1.5)
HERTZ_P95 = 3.0e9 + 1.5e9 * math.cos(0.05 * math.pi)  # P(X > x) = arccos((x − 3)/1.5)/π = 0.05


def _scenario(**unc):
    return load_scenario("Pang2023", {f"uncertainty.{k}": v for k, v in unc.items()})


def _check(report, criterion):
    return next(c for c in report["checks"] if c["criterion"] == criterion)


# ------------------------------------------------------------------------------- draws


def test_draws_are_reproducible_uniform_and_prefix_stable():
    sc = _scenario()
    a, b = draw_inputs(sc, 2000), draw_inputs(sc, 2000)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    first = draw_inputs(sc, 10)
    assert all(np.array_equal(first[k], a[k][:10]) for k in a)  # 10 drops = the first 10 of 2000
    other = draw_inputs(_scenario(seed=1), 10)
    assert not np.array_equal(other[PHASE_PATHS[0]], first[PHASE_PATHS[0]])
    for path in PHASE_PATHS:
        x = a[path]
        assert x.min() >= 0 and x.max() < TWO_PI
        assert stats.kstest(x / TWO_PI, "uniform").pvalue > 1e-3
    assert not np.array_equal(a[PHASE_PATHS[0]], a[PHASE_PATHS[1]])  # independent streams


def test_friction_factors_keep_the_ratio_and_stay_in_the_band():
    sc = _scenario(friction_band=0.3)
    d = draw_inputs(sc, 1000)
    factors = []
    for b in ("upper", "lower"):
        for c in ("axial", "radial"):
            base = [getattr(getattr(getattr(sc, b).friction, c), k) for k in MU_KEYS]
            f = [d[f"{b}.friction.{c}.{k}"] / v for k, v in zip(MU_KEYS, base)]
            np.testing.assert_allclose(f[0], f[1], rtol=1e-14)  # μ_d and μ_s scaled together
            assert f[0].min() >= 0.7 and f[0].max() < 1.3
            assert stats.kstest((f[0] - 0.7) / 0.6, "uniform").pvalue > 1e-3
            factors.append(f[0])
    assert not np.allclose(factors[0], factors[1])  # per_contact: one factor each
    common = draw_inputs(_scenario(friction_scaling="common"), 50)
    f = [
        common[f"{b}.friction.{c}.mu_dynamic"] / 0.1
        for b in ("upper", "lower")
        for c in ("axial", "radial")
    ]
    assert all(np.allclose(x, f[0]) for x in f)


def test_common_phase_shifts_all_three_and_fixed_draws_nothing():
    sc = load_scenario(
        "Pang2023",
        {"uncertainty.phases": "common", "rotor.unbalance.phase": 1.0, "eccentric.phase": 0.25},
    )
    d = draw_inputs(sc, 100)
    np.testing.assert_allclose(d["rotor.unbalance.phase"] - d["eccentric.phase"], 0.75)
    np.testing.assert_allclose(d["rotor.unbalance.couple_phase"], d["eccentric.phase"] - 0.25)
    assert draw_inputs(_scenario(phases="fixed", friction_band=0.0), 5) == {}


# ------------------------------------------------------------------------- statistics


@pytest.mark.parametrize("n, confidence", [(64, 0.9), (200, 0.95)])
def test_p95_interval_covers_the_true_p95_at_its_nominal_rate(n, confidence):
    """Draws of U[0, 1] (true P95 = 0.95): the interval covers it in the fraction of trials its
    ranks guarantee (≥ the confidence; exact value from the binomial), within 4 σ."""
    rng = np.random.default_rng(7)
    trials = 2000
    hits = 0
    for _ in range(trials):
        lo, hi = quantile_interval(rng.uniform(size=n), 0.95, confidence)
        hits += lo <= 0.95 <= hi
    # the ranks are the same every trial: recover them from a sample of 1..n
    lo, hi = quantile_interval(np.arange(1, n + 1), 0.95, confidence)
    hi = n + 1 if math.isinf(hi) else hi
    exact = stats.binom.cdf(hi - 1, n, 0.95) - stats.binom.cdf(lo - 1, n, 0.95)
    assert exact >= confidence
    assert abs(hits / trials - exact) < 4 * math.sqrt(exact * (1 - exact) / trials)


def test_p95_interval_is_unbounded_where_the_sample_cannot_reach():
    # 64 drops, 95 %: P(all 64 below ξ_0.95) = 1 − 0.95^64 = 0.9625 < 0.975 → no upper rank
    assert quantile_interval(np.arange(64.0), 0.95, 0.95)[1] == math.inf
    assert quantile_interval(np.arange(64.0), 0.95, 0.90)[1] == 63.0  # the maximum
    lo, hi = quantile_interval(np.arange(20.0), 0.95, 0.90)
    assert hi == math.inf and np.isfinite(lo)


def test_exceedance_interval_is_clopper_pearson():
    n, conf = 64, 0.9
    low, high = exceedance_interval(0, n, conf)
    assert low == 0 and high == pytest.approx(1 - 0.05 ** (1 / n), rel=1e-9)  # 0.0457 < 5 %
    low, high = exceedance_interval(n, n, conf)
    assert high == 1 and low == pytest.approx(0.05 ** (1 / n), rel=1e-9)
    low, high = exceedance_interval(13, n, conf)  # the beta-quantile form
    assert low == pytest.approx(stats.beta.ppf(0.05, 13, n - 12), rel=1e-9)
    assert high == pytest.approx(stats.beta.ppf(0.95, 14, n - 13), rel=1e-9)


# ----------------------------------------------------------------------------- running


def test_fake_ensemble_recovers_the_known_probabilities(tmp_path):
    out, rep = run_ensemble(
        "Pang2023", {}, tmp_path / "e", samples=200, executor="serial", progress=False, runner=FAKE
    )
    hertz, safety, orbit = (
        _check(rep, c) for c in ("hertz_pressure", "static_safety", "orbit_ratio")
    )
    for check, p in ((hertz, P_HERTZ), (safety, P_SAFETY)):
        lo, hi = check["p_exceed_ci"]
        assert lo < p < hi and not check["passed"]
    assert hertz["p95_ci"][0] < HERTZ_P95 < hertz["p95_ci"][1]
    assert hertz["p95"] <= hertz["worst"] <= 4.5e9
    assert (
        safety["worst"] <= safety["p95"] <= safety["median"]
    )  # a minimum: the worst is the lowest
    assert safety["p95_ci"][0] < 2.0 + math.sin(-0.45 * math.pi) < safety["p95_ci"][1]  # 1.0123
    assert orbit["exceedances"] == 0 and orbit["passed"]
    assert rep["passed"] is False and rep["governing"]["criterion"] in (
        "hertz_pressure",
        "static_safety",
    )
    saved = json.loads((out / "ensemble.json").read_text())
    assert saved["passed"] is False and len(saved["checks"]) == 3
    rows = (out / "ensemble_cases.csv").read_text().splitlines()
    assert len(rows) == 201 and "rotor.unbalance.phase" in rows[0]
    assert (out / "ensemble_margins.png").stat().st_size > 10_000


def test_the_html_report_of_an_ensemble_leads_with_its_verdict_and_spread(tmp_path):
    """`rotordrop report` on an `assess` directory: the ensemble's verdict line and the spread
    table (every check and metric, as `assess` prints them) before the cases, not only the
    study's generic case table."""
    import re

    from rotordrop.assess.ensemble import spread_rows, verdict_text
    from rotordrop.report.html import write_report

    out, rep = run_ensemble(
        "Pang2023", {}, tmp_path / "e", samples=20, executor="serial", progress=False, runner=FAKE
    )
    page = write_report(out).read_text(encoding="utf-8")
    assert "<title>rotordrop ensemble: " in page
    box = page[page.index('id="ensemble"') : page.index('id="study-main"')]
    assert 'class="verdict fail"' in page and verdict_text(rep) in box
    head, rows = spread_rows(rep)
    assert head[0] == "criterion" and len(rows) == len(rep["checks"]) + len(rep["metrics"])
    cells = [
        re.findall(r"<td[^>]*>(.*?)</td>", r) for r in re.findall(r"<tr>(.*?)</tr>", box, re.S)
    ]
    assert [c for c in cells if c] == rows  # the same cells as the terminal's table
    # a torn or foreign ensemble.json: the page says what is wrong with it, and the cases follow
    for text, says in (
        ("{", "ensemble.json could not be read (Expecting property name"),
        ('{"checks": []}', "ensemble.json has no &#39;confidence&#39;: not an ensemble"),
    ):
        (out / "ensemble.json").write_text(text)
        page = write_report(out).read_text(encoding="utf-8")
        assert says in page and 'id="study-main"' in page


def test_a_failed_drop_counts_as_an_exceedance(tmp_path):
    study_runner = FakeRunner(
        assessment=True, write_files=False, fail_if=("rotor.unbalance.phase", repr(_first_phase()))
    )
    _, rep = run_ensemble(
        "Pang2023",
        {"limits.hertz_pressure": "5000 MPa", "limits.static_safety": "0.5"},
        tmp_path / "e",
        samples=8,
        executor="serial",
        progress=False,
        runner=study_runner,
    )
    assert rep["cases_failed"] == 1
    for c in rep["checks"]:
        assert c["exceedances"] == 1 and c["missing"] == 1 and c["worst"] in (math.inf, -math.inf)


def test_a_null_value_is_infinite_on_the_side_its_check_took():
    """summary.json writes inf as null: s0 of an unloaded bearing (passed) is the best value,
    a null that failed is unknown, a drop that failed has no value (both: the worst)."""

    def rec(value, passed, status="ok"):
        c = {
            "criterion": "static_safety",
            "bearing": "lower",
            "value": value,
            "limit": 1.0,
            "unit": "",
            "sense": "min",
            "passed": passed,
        }
        return {"status": status, "metrics": {"assessment": {"checks": [c]}}}

    records = {
        0: rec(None, True),
        1: rec(2.0, True),
        2: rec(0.5, False),
        3: rec(None, False),
        4: rec(3.0, True, status="failed"),
    }
    c = aggregate(records, 5, _scenario(verdict="p95").uncertainty)["checks"][0]
    assert (c["missing"], c["exceedances"]) == (2, 3)
    assert c["median"] == 0.5 and c["worst"] == -math.inf
    unloaded = {i: rec(None, True) for i in range(64)}  # s0 = inf in every drop: a pass
    for rule in ("p95", "exceedance"):
        c = aggregate(unloaded, 64, _scenario(verdict=rule).uncertainty)["checks"][0]
        assert c["passed"] and c["p95"] == math.inf and c["p95_margin"] == math.inf


def _first_phase() -> float:
    return float(draw_inputs(_scenario(), 1)["rotor.unbalance.phase"][0])


def test_rerunning_reuses_the_finished_drops(tmp_path):
    log = tmp_path / "calls.jsonl"
    runner = FakeRunner(assessment=True, write_files=False, log=str(log))
    kw = dict(samples=8, executor="serial", progress=False, runner=runner)
    out, first = run_ensemble("Pang2023", {}, tmp_path / "e", **kw)
    lines = (out / "cases.jsonl").read_text().splitlines()
    (out / "cases.jsonl").write_text("\n".join(lines[:5]) + "\n")  # as if killed after 5 drops
    _, second = run_ensemble("Pang2023", {}, tmp_path / "e", **kw)
    assert len(log.read_text().splitlines()) == 8 + 3
    assert second["checks"] == first["checks"]
    with pytest.raises(InputError, match="different study"):
        run_ensemble("Pang2023", {"rotor.mass": "50 kg"}, tmp_path / "e", **kw)


# --------------------------------------------------------------------------------- CLI


@pytest.fixture
def fake_cli(monkeypatch):
    monkeypatch.setattr("rotordrop.assess.ensemble.ensemble_case", FAKE)
    runner = CliRunner()
    return lambda *args: runner.invoke(
        app, ["assess", "Pang2023", "--executor", "serial", "--no-progress", *args]
    )


PASSING = ["--set", "limits.hertz_pressure=5000 MPa", "--set", "limits.static_safety=0.5"]


def test_cli_exit_codes(fake_cli, tmp_path):
    r = fake_cli("--samples", "16", "-o", str(tmp_path / "a"), "--check")
    assert r.exit_code == 3, r.output
    assert "ENSEMBLE FAIL" in r.output and "P95" in r.output
    assert fake_cli("--samples", "16", "-o", str(tmp_path / "a")).exit_code == 0  # no gate
    r = fake_cli("--samples", "64", "-o", str(tmp_path / "b"), "--check", *PASSING)
    assert r.exit_code == 0 and "ENSEMBLE PASS" in r.output, r.output
    # 32 clean drops cannot show P(exceed) ≤ 5 % at 90 % (upper bound 0.089); their P95 passes
    r = fake_cli("--samples", "32", "-o", str(tmp_path / "c"), "--check", *PASSING)
    assert r.exit_code == 3 and "0.089" in r.output, r.output
    r = fake_cli(
        "--samples",
        "32",
        "-o",
        str(tmp_path / "d"),
        "--check",
        *PASSING,
        "--set",
        "uncertainty.verdict=p95",
    )
    assert r.exit_code == 0 and "ENSEMBLE PASS (p95 rule" in r.output, r.output


@pytest.mark.parametrize(
    "args, text",
    [
        (["--samples", "0"], "--samples = 0"),
        (["--set", "uncertainty.friction_band=2"], "uncertainty.friction_band"),
        (["--set", "uncertainty.phases=random"], "uncertainty.phases"),
        (["--executor", "threads"], "executor"),
    ],
)
def test_cli_bad_input_exits_2(fake_cli, tmp_path, args, text):
    r = fake_cli("-o", str(tmp_path / "x"), *args)
    assert r.exit_code == 2 and text in r.output, r.output


# ------------------------------------------------------------------------------- slow


@pytest.mark.slow
def test_real_ensemble_of_four_short_drops(tmp_path):
    out, rep = run_ensemble(
        "Pang2023",
        {"drop.duration": "0.03 s"},
        tmp_path / "e",
        samples=4,
        executor="processes",
        workers=2,
        progress=False,
    )
    assert rep["cases_failed"] == 0
    peaks = {m["metric"]: m for m in rep["metrics"]}["peak_axial_force_N"]
    assert peaks["missing"] == 0 and 500 < peaks["median"] <= peaks["worst"]
    records = [json.loads(line) for line in (out / "cases.jsonl").read_text().splitlines()]
    assert (
        len({round(r["metrics"]["peak_axial_force_N"], 6) for r in records}) == 4
    )  # the draws act
    assert all(c["missing"] == 0 for c in rep["checks"])  # with the verdict module: every check


def test_spread_table_shows_the_cli_units():
    """Temperatures in °C (not K) and pressures in MPa, one unit per row."""
    from rich.console import Console

    from rotordrop.assess.ensemble import spread_rows, spread_table, verdict_text

    def row(criterion, unit, median, p95, worst, limit):
        return dict(
            criterion=criterion,
            bearing="upper",
            unit=unit,
            median=median,
            p95=p95,
            p95_ci=(p95 - 1.0, p95 + 1.0),
            worst=worst,
            limit=limit,
            p_exceed=0.0,
            p_exceed_ci=(0.0, 0.05),
        )

    temp = row("temperature_steel", "K", 313.15, 323.15, 333.15, 423.15)
    hertz = row("hertz_pressure", "Pa", 3.0e9, 3.5e9, 3.9e9, 4.2e9)
    report = dict(
        scenario="x",
        samples=64,
        cases_failed=0,
        confidence=0.9,
        checks=[temp, hertz],
        metrics=[
            dict(
                metric="peak_radial_force_lower_N",
                median=8.0e3,
                p95=9.0e3,
                p95_ci=(8.5e3, 9.5e3),
                worst=9.9e3,
                limit=None,
            )
        ],
        governing=temp,
        passed=True,
        target=0.05,
        rule="exceedance",
    )
    console = Console(width=200, record=True)
    console.print(spread_table(report))
    text = console.export_text()
    line = next(t for t in text.splitlines() if "temperature_steel" in t)
    assert "40" in line and "60" in line and "150" in line and "°C" in line and "313" not in line
    line = next(t for t in text.splitlines() if "hertz_pressure" in t)
    assert "3500" in line and "4200" in line and "MPa" in line
    # a metric row in words, with its bearing in the bearing column, as `run` names it
    cells = next(t for t in text.splitlines() if "peak radial force" in t).split("│")
    assert [c.strip() for c in cells[1:3]] == ["peak radial force", "lower"]
    assert "9 [8.5, 9.5]" in cells[4] and "kN" in cells[7] and "_N" not in text
    line = verdict_text(report)
    assert "limit 150 °C" in line and "(exceedance rule, 64 drops)" in line
    # a flag (whirl_runaway) reads yes / no against "= no", as in the run's verdict box
    flag = {**row("whirl_runaway", "1", 0.0, 1.0, 1.0, 0.0), "p95_ci": (0.0, None), "sense": "max"}
    half = {**flag, "median": 0.5, "p95_ci": (1.0, 1.0)}
    _, rows = spread_rows({**report, "checks": [flag, half], "metrics": []})
    assert rows[0][2:7] == ["no", "yes [no, yes]", "yes", "= no", ""]
    assert rows[1][2:4] == ["0.5", "yes [yes, yes]"]  # a share of the drops stays a number
    assert "(exceedance rule, 1 drop)" in verdict_text({**report, "samples": 1})
    assert "the 1 drop carries no" in verdict_text({**report, "samples": 1, "governing": None})
