"""HTML report of a run directory and of a study directory."""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import pytest
import xarray as xr

from rotordrop.errors import InputError
from rotordrop.plots.figures import FIGURE_FILES, save_run_figures
from rotordrop.report.html import write_report
from test_plots import make_result_dataset

SCENARIO_TOML = '[rotor]\nmass = "45 kg"\nname = "<rotor & co>"\n'
SUMMARY = {
    "max_axial_force_N": 1234.5,
    "max_radial_force_N": 987.25,
    "max_penetration_radial_m": 1.5e-6,
    "whirl": "backward <full>",
    "settle_time_s": 0.0421,
}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    directory = tmp_path_factory.mktemp("run")
    ds = make_result_dataset(120)
    ds.attrs["scenario_toml"] = SCENARIO_TOML
    ds.attrs["solver_method"] = "LSODA"
    ds.to_netcdf(directory / "results.nc", engine="h5netcdf")
    (directory / "summary.json").write_text(json.dumps(SUMMARY))
    save_run_figures(ds, directory)
    return directory


def _embedded_images(text: str) -> list[bytes]:
    return [
        base64.b64decode(m)
        for m in re.findall(r'<img [^>]*src="data:image/png;base64,([^"]+)"', text)
    ]


def test_run_report_embeds_images_and_summary(run_dir):
    path = write_report(run_dir)
    assert path == run_dir / "report.html"
    text = path.read_text(encoding="utf-8")
    images = _embedded_images(text)
    assert len(images) == len(FIGURE_FILES)
    assert all(img[:8] == b"\x89PNG\r\n\x1a\n" for img in images)
    assert (run_dir / "orbit.png").read_bytes() in images
    # summary values in engineering units (the CLI's, rotordrop.units_display), key and unit apart
    assert re.search(
        r"<td>max axial force</td><td class=\"num\">1.23</td><td class=\"unit\">kN</td>", text
    )
    assert re.search(
        r"max penetration radial</td><td class=\"num\">1.5</td><td class=\"unit\">µm</td>", text
    )
    assert re.search(r"settle time</td><td class=\"num\">42.1</td><td class=\"unit\">ms</td>", text)
    # escaped text: the scenario TOML and string metrics
    assert "backward &lt;full&gt;" in text
    assert "&lt;rotor &amp; co&gt;" in text
    assert "<rotor & co>" not in text
    assert "LSODA" in text
    assert "synthetic-test" in text
    # no verdict block in this summary: the box says so
    assert "no verdict in this run" in text
    # dated, versioned, and no absolute path of the machine that wrote it
    assert re.search(r"report written <time datetime=\"20\d\d-", text) and "rotordrop 0." in text
    assert str(run_dir.parent) not in text
    # orbits and forces interactive (plotly, inlined once), every PNG still embedded
    assert 'id="plotly-orbit"' in text and 'id="plotly-forces"' in text
    assert text.count("Plotly.newPlot") == 2 and text.count("<script>") == 1 + 2
    # self-contained: no external references
    assert 'src="http' not in text and "<link" not in text


def test_verdict_box_renders_the_assessment(tmp_path):
    from rotordrop.assess.criteria import Check
    from rotordrop.assess.verdict import assessment_block

    block = assessment_block(
        [
            Check("hertz_pressure_inner", "lower", 5.3e9, 4.2e9, "Pa"),
            Check("peak_axial_force", "upper", 2795.0, 5000.0, "N"),
            Check("drops_to_l10", "upper", 2.56e9, 10.0, "", sense="min"),
            Check("whirl_runaway", "lower", 1.0, 0.0, "1"),
            Check("whirl_runaway", "upper", 0.0, 0.0, "1"),
        ]
    )
    summary = {"ok": True, "assessment": block}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    text = write_report(tmp_path).read_text(encoding="utf-8")
    box = text[text.index('<section class="verdict') : text.index("</section>")]
    assert 'class="verdict fail"' in box and "FAIL" in box
    assert "5300 MPa" in box and "≤ 4200 MPa" in box and "-26.2 %" in box
    assert "2.79 kN" in box and "≤ 5 kN" in box and "+44.1 %" in box
    assert ">+2.6e10 %<" in box  # a wide margin with an exponent, not "+25599999900.0 %"
    assert box.count("(governing)") == 1
    # a flag that must stay 0 reads yes / no against "= no", not "1 ≤ 0"
    flags = re.findall(r"whirl runaway.*?</tr>", box, flags=re.S)
    assert len(flags) == 2 and all(">= no<" in f and "≤ 0" not in f for f in flags)
    assert ">yes<" in flags[0] and ">no<" in flags[1]  # lower fails (governing), upper passes


def test_run_report_title_names_the_overrides(tmp_path):
    ds = make_result_dataset(40)
    ds.attrs["overrides"] = "rotor.mass=65 kg, upper.support=rigid"
    ds.to_netcdf(tmp_path / "results.nc", engine="h5netcdf")
    text = write_report(tmp_path).read_text(encoding="utf-8")
    assert "rotordrop run: synthetic-test (rotor.mass=65 kg, upper.support=rigid)" in text


def test_run_report_shows_the_flags_on_its_numbers(tmp_path):
    summary = {
        "ok": True,
        "penetration_suspect_upper": True,
        "max_penetration_axial_upper_m": 1.0e-4,
        "energy_residual_relative": 1.7e-3,
    }
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    text = write_report(tmp_path).read_text(encoding="utf-8")
    alerts = re.findall(r'<p class="alert">([^<]*)</p>', text)
    assert len(alerts) == 2
    assert alerts[0].startswith("WARNING: upper bearing: contact penetration (axial 0.1 mm")
    assert alerts[1].startswith("WARNING: energy residual 0.0017 of the dissipated energy")


@pytest.mark.parametrize("residual", [2.4e-4, None, "1e-2"])
def test_no_flag_for_a_residual_within_target_or_unreadable(tmp_path, residual):
    summary = {"ok": True, "energy_residual_relative": residual}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    assert '<p class="alert">' not in write_report(tmp_path).read_text(encoding="utf-8")


def test_run_report_without_results_nc(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"max_axial_force_N": 1.0}))
    text = write_report(tmp_path).read_text(encoding="utf-8")
    assert "no results.nc" in text
    assert "no figures in this directory" in text


def test_study_report_tables_and_figures(tmp_path, run_dir):
    mass = [40.0, 45.0]
    speed = [1000.0, 2000.0, 3000.0]
    study = xr.Dataset(
        {
            "max_axial_force_N": (
                ("rotor.mass", "drop.speed"),
                np.arange(6, dtype=float).reshape(2, 3) * 100 + 11.5,
                {"units": "N"},
            ),
            "error": (
                ("rotor.mass", "drop.speed"),
                np.array([["", "", "SolverError: <diverged>"], ["", "", ""]], dtype=object),
            ),
        },
        coords={
            "rotor.mass": ("rotor.mass", mass, {"units": "kg"}),
            "drop.speed": ("drop.speed", speed, {"units": "rad/s"}),
        },
        attrs={"study_toml": "[grid]\n'rotor.mass' = [40, 45]\n"},
    )
    study.to_netcdf(tmp_path / "study.nc", engine="h5netcdf")
    (tmp_path / "comparison.md").write_text(
        "# Comparison with Pang 2023\n\n"
        "| case | paper [N] | rotordrop [N] |\n|---|---:|---:|\n| centric | 1200 | 1190 |\n"
        "| a<b | 1 | 2 |\n\nAgreement within 5 %, `rotordrop` vs the paper.\n"
    )
    (tmp_path / "sweep.png").write_bytes((run_dir / "forces.png").read_bytes())

    text = write_report(tmp_path).read_text(encoding="utf-8")
    # comparison.md through markdown-it: a table, escaped cells, headings below the page's own
    assert "<th>case</th>" in text and re.search(r"<td[^>]*>1190</td>", text)
    assert (
        "<td>a&lt;b</td>" in text
        and "<code>rotordrop</code>" in text
        and "`" not in text.split("<script>")[0]
    )
    assert "<h3>Comparison with Pang 2023</h3>" in text
    assert "Agreement within 5 %," in text
    # the study table: one row per case, scrolling sideways, units in the header, values shown
    assert '<div class="table-scroll">' in text
    assert 'rotor.mass <span class="unit">[kg]</span>' in text
    assert 'max axial force <span class="unit">[N]</span>' in text
    assert ">512</td>" in text and ">11.5</td>" in text
    assert "SolverError: &lt;diverged&gt;" in text and 'class="failed"' in text
    # each key metric over the swept axes: a heat map over the two axes
    assert '"type":"heatmap"' in _figure_block(text, "max_axial_force_N")
    assert len(_embedded_images(text)) == 1


def test_study_report_with_comparison_only(tmp_path):
    (tmp_path / "comparison.md").write_text("| a | b |\n|---|---|\n| 1 | 2 |\n")
    text = write_report(tmp_path).read_text(encoding="utf-8")
    assert "<th>a</th>" in text and "<td>2</td>" in text


def test_rejects_other_directory(tmp_path):
    (tmp_path / "notes.txt").write_text("nothing here")
    with pytest.raises(InputError) as info:
        write_report(tmp_path)
    assert info.value.field == "directory"
    assert info.value.value == str(tmp_path)
    assert "summary.json" in str(info.value) and "study.nc" in str(info.value)


def test_rejects_missing_directory(tmp_path):
    with pytest.raises(InputError):
        write_report(tmp_path / "does-not-exist")


def test_study_report_includes_figures_in_a_figures_folder(tmp_path):
    """`rotordrop paper` writes its figures into figures/: the report embeds them."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from rotordrop.report.html import write_report

    (tmp_path / "comparison.md").write_text("# comparison\n\n| a | b |\n|---|---|\n| 1 | 2 |\n")
    (tmp_path / "figures").mkdir()
    fig = Figure()
    FigureCanvasAgg(fig)
    fig.subplots().plot([0, 1], [0, 1])
    fig.savefig(tmp_path / "figures" / "fig06_axial_force.png")
    text = write_report(tmp_path).read_text()
    assert len(_embedded_images(text)) == 1
    assert "fig06_axial_force.png" in text and "Fig. 6 analogue: axial contact force" in text


def test_interactive_histories_are_decimated_without_losing_a_peak():
    """A long force history is cut to a few thousand points per line, keeping every bucket's
    minimum and maximum: the peak and the trough survive exactly."""
    from rotordrop.report.interactive import MAX_POINTS, envelope_indices

    rng = np.random.default_rng(1)
    y = rng.normal(size=200_000)
    y[123_457] = 50.0
    y[7] = -40.0
    keep = envelope_indices(y)
    assert len(keep) <= MAX_POINTS + 2
    assert np.all(np.diff(keep) > 0) and keep[0] == 0 and keep[-1] == y.size - 1
    assert y[keep].max() == 50.0 and y[keep].min() == -40.0
    short = np.arange(10.0)
    assert list(envelope_indices(short)) == list(range(10))


def _figure_block(text: str, name: str) -> str:
    start = text.index(f'data-figure="{name}"')
    return text[start : text.index("</figure>", start)]


def test_study_over_one_axis_plots_lines(tmp_path):
    speed = [1000.0, 2000.0, 3000.0]
    study = xr.Dataset(
        {
            "peak_axial_force_N": (
                ("drop.speed",),
                np.array([1500.0, 2500.0, 12500.0]),
                {"units": "N"},
            )
        },
        coords={"drop.speed": ("drop.speed", speed, {"units": "rpm"})},
    )
    study.to_netcdf(tmp_path / "study.nc", engine="h5netcdf")
    text = write_report(tmp_path).read_text(encoding="utf-8")
    block = _figure_block(text, "peak_axial_force_N")
    assert '"type":"scatter"' in block and '"mode":"lines+markers"' in block
    assert (
        "peak axial force [kN]" in block and r"drop.speed [r\u002fmin]" in block
    )  # JSON escapes /
    assert "no figures in this directory" not in text  # the metric plots are the figures


def test_run_report_shows_the_verdict_and_every_check(tmp_path):
    from rotordrop.assess.criteria import Check
    from rotordrop.assess.verdict import assessment_block

    block = assessment_block(
        [
            Check("orbit_ratio", "upper", 1.2, 1.5, "1"),
            Check("hertz_pressure_outer", "lower", 5.317e9, 4.2e9, "Pa"),
        ],
        ["upper: support 'lumped' has no balls, no stress checks"],
    )
    (tmp_path / "summary.json").write_text(json.dumps(SUMMARY | {"assessment": block}))
    text = write_report(tmp_path).read_text(encoding="utf-8")
    assert '<p class="headline">FAIL: hertz_pressure_outer 5317 MPa vs 4200 MPa (lower)</p>' in text
    assert text.index("hertz pressure outer <strong>(governing)") < text.index("orbit ratio</td>")
    assert "no stress checks" in text


def test_study_report_shows_yes_no_metrics_and_readable_axis_units(tmp_path):
    """A yes/no metric (stored in study.nc as 0/1, NaN for a failed case) reads yes / no / —
    in the case table, and a speed axis reads [r/min], not pint's [r_per_min]."""
    from rotordrop.studies import open_study, run_study
    from rotordrop.testing import FakeRunner

    study = tmp_path / "study.toml"
    study.write_text(
        '[study]\nname = "speeds"\nbase = "Pang2023"\nmode = "zip"\n'
        '[[axis]]\npath = "drop.speed"\nvalues = ["30 rpm", "60 rpm", "90 rpm"]\n',
        encoding="utf-8",
    )
    out = run_study(
        study,
        tmp_path / "out",
        executor="serial",
        progress=False,
        runner=FakeRunner(fail_if=("drop.speed", "90 rpm")),
    )
    ds = open_study(out)
    assert ds["settled"].attrs["flag_meanings"] == "no yes"
    assert ds["drop.speed"].attrs["units"] == "r_per_min"
    text = write_report(out).read_text(encoding="utf-8")
    table = text[text.index('<div class="table-scroll">') :]
    assert 'drop.speed <span class="unit">[r/min]</span>' in table and "r_per_min" not in table
    header = table[: table.index("</thead>")]
    column = re.findall(r"<th[^>]*>(.*?)</th>", header, flags=re.S).index("settled")
    rows = re.findall(r"<tr[^>]*>(.*?)</tr>", table[table.index("<tbody>") :], flags=re.S)
    cells = [
        re.findall(r"<td[^>]*>(.*?)</td>", row, flags=re.S)[column].strip() for row in rows[:3]
    ]
    assert cells == ["no", "yes", "—"]  # 0 + 30 (the FakeRunner's sum) > 50 is no; 60 yes; failed


def test_the_scenario_table_counts_changed_inputs_not_its_labels():
    """An override changes the description too ("Pang2023 with rotor.mass changed; …"), but
    only the inputs count as fields that differ from the preset, as the name does not."""
    from rotordrop.report.pages import _scenario
    from rotordrop.scenario import load_scenario

    toml_text = load_scenario("Pang2023", {"rotor.mass": 40}).to_toml()
    assert _scenario(toml_text, "Pang2023")["changed"] == ["rotor.mass"]


def _omitting_runner(base, overrides, case_dir=None):
    """FakeRunner's metrics plus a list one, as a summary's `metrics_omitted`."""
    from rotordrop.testing import FakeRunner

    metrics = FakeRunner()(base, overrides, case_dir)
    slow = overrides["drop.speed"] == "60 rpm"
    return {**metrics, "metrics_omitted": ["orbit_major_upper_m", "whirl_upper"] if slow else []}


def test_study_report_shows_a_list_metric_as_its_items(tmp_path):
    """A list (a summary's `metrics_omitted`) is JSON text in study.nc, marked so; the case
    table shows its items, or — for none, not "[]" in every row."""
    from rotordrop.studies import open_study, run_study
    from rotordrop.studies.storage import JSON_LIST

    study = tmp_path / "study.toml"
    study.write_text(
        '[study]\nname = "speeds"\nbase = "Pang2023"\nmode = "zip"\n'
        '[[axis]]\npath = "drop.speed"\nvalues = ["30 rpm", "60 rpm"]\n',
        encoding="utf-8",
    )
    out = run_study(
        study, tmp_path / "out", executor="serial", progress=False, runner=_omitting_runner
    )
    ds = open_study(out)
    assert ds["metrics_omitted"].attrs["comment"] == JSON_LIST
    assert json.loads(str(ds["metrics_omitted"].values[1])) == [
        "orbit_major_upper_m",
        "whirl_upper",
    ]
    text = write_report(out).read_text(encoding="utf-8")
    table = text[text.index('<div class="table-scroll">') :]
    header = table[: table.index("</thead>")]
    heads = [
        re.sub(r"<[^>]+>", "", h) for h in re.findall(r"<th[^>]*>(.*?)</th>", header, flags=re.S)
    ]
    column = next(i for i, h in enumerate(heads) if h.startswith("metrics omitted"))
    rows = re.findall(r"<tr[^>]*>(.*?)</tr>", table[table.index("<tbody>") :], flags=re.S)
    cells = [
        re.findall(r"<td[^>]*>(.*?)</td>", row, flags=re.S)[column].strip() for row in rows[:2]
    ]
    assert cells == ["—", "orbit_major_upper_m, whirl_upper"]


@pytest.mark.parametrize(
    "content, says",
    [
        (None, "no summary.json in this directory: "),
        ("{", "summary.json could not be read (Expecting property name enclosed in double quotes"),
        ("[]", "summary.json holds no JSON object: "),
    ],
)
def test_a_missing_or_unreadable_summary_is_computed_from_results_nc(tmp_path, content, says):
    import rotordrop as rd

    result = rd.simulate("Pang2023-centric", overrides={"drop.duration": "0.005 s"})
    result.save(tmp_path, figures=False)
    path = tmp_path / "summary.json"
    if content is None:
        path.unlink()
    else:
        path.write_text(content)
    text = write_report(tmp_path).read_text(encoding="utf-8")
    assert says in text and "the summary below is computed from results.nc" in text
    # the run's own numbers and verdict, not "written by an older rotordrop" or "no verdict"
    assert "older rotordrop" not in text and "no verdict in this run" not in text
    assert re.search(r"peak axial force</td><td class=\"num\">", text)
    box = text[text.index('<section class="verdict') : text.index("</section>")]
    assert 'class="verdict pass"' in box
    assert box.count(">pass</td>") == len(result.summary["assessment"]["checks"])
