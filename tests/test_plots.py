"""Run figures drawn from a synthetic result dataset that follows docs/dev/contracts.md."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from matplotlib.figure import Figure

from rotordrop.plots.figures import (
    plot_axial_displacement,
    plot_energy,
    plot_forces,
    plot_housing_force,
    plot_orbit_3d,
    plot_orbits,
    plot_speeds,
    save_run_figures,
)
from rotordrop.testing import result_dataset

N_SAMPLES = 200
BEARINGS = ["upper", "lower"]
RADIAL_CLEARANCE = np.array([0.25e-3, 0.30e-3])  # m
AXIAL_CLEARANCE = 0.4e-3  # m
ORBIT_RADIUS = 0.2e-3  # m
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_result_dataset(n: int = N_SAMPLES) -> xr.Dataset:
    """A small drop: the rotor settles axially and whirls on a circle inside the clearance."""
    t = np.linspace(0.0, 0.1, n)
    omega = 2000.0  # rad/s
    phase = 2 * np.pi * 50.0 * t
    scale = np.array([1.0, 0.8])
    orbit_x = ORBIT_RADIUS * np.cos(phase)[:, None] * scale
    orbit_y = ORBIT_RADIUS * np.sin(phase)[:, None] * scale
    zeros_b = np.zeros((n, 2))
    kinetic = 0.5 * 40.0 * 0.05**2 * (omega * np.exp(-t)) ** 2
    potential = 40.0 * 9.81 * (-AXIAL_CLEARANCE * (1 - np.exp(-t / 0.01)))
    dissipated = kinetic[0] - kinetic + 0.01 * t
    values = {
        "rotor_x": orbit_x[:, 0] * 0.9,
        "rotor_y": orbit_y[:, 0] * 0.9,
        "rotor_z": -AXIAL_CLEARANCE * (1 - np.exp(-t / 0.01)),
        "rotor_theta_x": np.zeros(n),
        "rotor_theta_y": np.zeros(n),
        "rotor_speed": omega * np.exp(-t),
        "orbit_x": orbit_x,
        "orbit_y": orbit_y,
        "orbit_rel_x": orbit_x,
        "orbit_rel_y": orbit_y,
        "ring_x": zeros_b,
        "ring_y": zeros_b,
        "ring_z": zeros_b,
        "ring_speed": omega * (1 - np.exp(-t / 0.02))[:, None] * [0.9, 0.7],
        "axial_force": np.column_stack([400 + 50 * np.sin(phase), np.zeros(n)]),
        "radial_force": 300 + 100 * np.cos(phase)[:, None] * scale,
        "housing_force_axial": np.column_stack([420 + 40 * np.sin(phase), np.zeros(n)]),
        "housing_force_radial": 280 + 90 * np.cos(phase)[:, None] * scale,
        "energy_kinetic": kinetic,
        "energy_potential": potential,
        "energy_dissipated": dissipated,
        "work_external": np.zeros(n),
        "energy_residual": 1e-6 * np.sin(phase),
        "radial_clearance": RADIAL_CLEARANCE,
    }
    attrs = {
        "scenario_name": "synthetic-test",
        "axial_clearance_m": AXIAL_CLEARANCE,
        "rotor_mass_kg": 40.0,
        "gravity_m_s2": 9.81,
        "nominal_speed_rad_s": omega,
    }
    return result_dataset(values, t, BEARINGS, attrs)


@pytest.fixture(scope="module")
def result_ds() -> xr.Dataset:
    return make_result_dataset()


def _radius_mm(line) -> np.ndarray:
    x, y = (np.asarray(a, dtype=float) for a in line.get_data())
    return np.hypot(x, y)


def _clearance_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_label() == "clearance"]


def test_orbits_panel_per_bearing_with_clearance_circle(result_ds):
    fig = plot_orbits(result_ds)
    assert isinstance(fig, Figure)
    assert len(fig.axes) == 2
    for ax, bearing, clearance in zip(fig.axes, BEARINGS, RADIAL_CLEARANCE):
        assert bearing in ax.get_title()
        (circle,) = _clearance_lines(ax)
        assert circle.get_linestyle() == "--"
        np.testing.assert_allclose(_radius_mm(circle), clearance * 1e3, rtol=1e-9)
        assert ax.get_aspect() == 1.0
        assert "mm" in ax.get_xlabel() and "mm" in ax.get_ylabel()
        # the orbit itself, in mm
        orbit = ax.get_lines()[0]
        assert _radius_mm(orbit).max() == pytest.approx(ORBIT_RADIUS * 1e3, rel=0.3)
    assert "synthetic-test" in fig._suptitle.get_text()


def test_titles_name_the_overrides_and_wrap(result_ds):
    ds = result_ds.copy()
    ds.attrs = {
        **result_ds.attrs,
        "overrides": "rotor.mass=65 kg, drop.speed=25000 rpm, upper.support=lumped",
    }
    text = plot_forces(ds)._suptitle.get_text()
    lines = text.split("\n")
    assert len(lines) == 2 and all(len(line) <= 75 for line in lines)
    assert " ".join(lines) == (
        "synthetic-test (rotor.mass=65 kg, drop.speed=25000 rpm, upper.support=lumped): "
        "contact forces"
    )


def test_forces(result_ds):
    fig = plot_forces(result_ds)
    assert len(fig.axes) == 2
    axial, radial = fig.axes
    assert len(axial.get_lines()) == 1
    np.testing.assert_allclose(
        axial.get_lines()[0].get_ydata(), result_ds["axial_force"].sel(bearing="upper").values
    )
    assert len(radial.get_lines()) == 2
    assert "[N]" in axial.get_ylabel() and "[N]" in radial.get_ylabel()
    assert "time" in radial.get_xlabel()


def test_axial_displacement_has_clearance_line(result_ds):
    fig = plot_axial_displacement(result_ds)
    (ax,) = fig.axes
    assert "mm" in ax.get_ylabel()
    lines = ax.get_lines()
    assert len(lines) == 2
    np.testing.assert_allclose(lines[1].get_ydata(), -AXIAL_CLEARANCE * 1e3)
    np.testing.assert_allclose(lines[0].get_ydata().min(), result_ds.rotor_z.values.min() * 1e3)


def test_speeds_in_rpm(result_ds):
    fig = plot_speeds(result_ds)
    (ax,) = fig.axes
    assert "r/min" in ax.get_ylabel()
    lines = ax.get_lines()
    assert len(lines) == 3
    assert lines[0].get_ydata()[0] == pytest.approx(2000.0 * 60 / (2 * np.pi))


def test_energy(result_ds):
    """Each term's change from t = 0 on an axis of its own scale: kinetic alone (it is 200 kJ
    here and changes by 36 kJ), the potential energy's 0.16 J change apart from the kJ terms,
    the residual last; every line fills its axis (none flattened by another's scale)."""
    fig = plot_energy(result_ds)
    kinetic, terms, potential, residual = fig.axes
    assert [ln.get_label() for ln in kinetic.get_lines()] == ["kinetic ΔT"]
    assert {ln.get_label() for ln in terms.get_lines()} == {"dissipated", "external work"}
    assert [ln.get_label() for ln in potential.get_lines()] == ["potential ΔV"]
    assert [ln.get_label() for ln in residual.get_lines()] == ["residual"]
    assert "[kJ]" in kinetic.get_ylabel() and "[kJ]" in terms.get_ylabel()
    assert "[J]" in potential.get_ylabel() and "[J]" in residual.get_ylabel()
    e_kin = result_ds["energy_kinetic"].values
    np.testing.assert_allclose(kinetic.get_lines()[0].get_ydata(), (e_kin - e_kin[0]) / 1e3)
    e_pot = result_ds["energy_potential"].values
    np.testing.assert_allclose(potential.get_lines()[0].get_ydata(), e_pot - e_pot[0])
    for ax in (kinetic, terms, potential, residual):
        y = np.concatenate([ln.get_ydata() for ln in ax.get_lines()])
        lo, hi = ax.get_ylim()
        assert np.ptp(y) > 0.5 * (hi - lo), ax.get_ylabel()


def test_energy_keeps_a_comparable_potential_term_beside_the_others(result_ds):
    ds = result_ds.copy()
    ds["energy_potential"] = ds["energy_dissipated"] * -0.5
    assert len(plot_energy(ds).axes) == 3  # ΔT; dissipated, work and ΔV; residual


def test_readme_lists_the_run_figures():
    """README's quick start names the figures a run writes: exactly FIGURE_FILES."""
    import re
    from pathlib import Path

    from rotordrop.plots.figures import FIGURE_FILES

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    sentence = re.search(r"and the figures \(([^)]*)\)", readme)
    assert sentence, "README no longer lists the run figures after 'and the figures ('"
    listed = re.findall(r"`([\w.]+\.png)`", sentence.group(1))
    assert sorted(listed) == sorted(FIGURE_FILES)
    assert len(listed) == len(set(listed))


def test_orbit_3d(result_ds):
    fig = plot_orbit_3d(result_ds)
    (ax,) = fig.axes
    assert ax.name == "3d"
    circles = _clearance_lines(ax)
    assert len(circles) == 1
    xs, ys, zs = circles[0].get_data_3d()
    np.testing.assert_allclose(np.hypot(ys, zs), RADIAL_CLEARANCE[0] * 1e3, rtol=1e-9)
    assert "mm" in ax.get_ylabel() and "mm" in ax.get_zlabel()


def test_housing_force(result_ds):
    fig = plot_housing_force(result_ds)
    assert len(fig.axes) == 2
    for ax in fig.axes:
        assert len(ax.get_lines()) == 2
        assert "[N]" in ax.get_ylabel()


def test_no_pyplot_state_leaks(result_ds):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    plot_orbits(result_ds)
    assert plt.get_fignums() == before


def test_title_without_scenario_name(result_ds):
    ds = result_ds.copy()
    ds.attrs = {k: v for k, v in ds.attrs.items() if k != "scenario_name"}
    fig = plot_speeds(ds)
    assert "None" not in fig._suptitle.get_text()


def test_save_run_figures_writes_valid_pngs(result_ds, tmp_path):
    paths = save_run_figures(result_ds, tmp_path / "run")
    names = {p.name for p in paths}
    assert names == {
        "orbit.png",
        "forces.png",
        "axial_displacement.png",
        "speeds.png",
        "energy.png",
        "orbit_3d.png",
        "housing_force.png",
        "whirl.png",
        "hertz_pressure.png",
        "temperatures.png",
    }
    for path in paths:
        data = path.read_bytes()
        assert data[:8] == PNG_MAGIC
        assert len(data) > 10_000


def test_lines_drawn_in_pieces_have_no_gaps(tmp_path):
    """save_run_figures draws long lines in pieces (memory); the pixels must be those of one
    whole, unsimplified path: steep force pulses once showed gaps."""
    import matplotlib
    from matplotlib.image import imread

    from rotordrop.plots.figures import DPI, draw, thin_for_figures

    ds = make_result_dataset(10001)
    t = ds["time"].values
    pulses = 2000.0 * np.clip(np.sin(2 * np.pi * 80.0 * t), 0.0, None) ** 2 * (0.3 + t / 0.1)
    ds["axial_force"] = (("time", "bearing"), np.column_stack([pulses, np.zeros_like(t)]))
    save_run_figures(ds, tmp_path)
    with matplotlib.rc_context({"agg.path.chunksize": 0, "path.simplify": False}):
        draw(plot_forces, ds, thin_for_figures(ds)).savefig(tmp_path / "whole.png", dpi=DPI)
    np.testing.assert_array_equal(imread(tmp_path / "forces.png"), imread(tmp_path / "whole.png"))


def test_hertz_pressure_plot_keeps_a_one_sample_peak_and_draws_the_limit():
    """A long run is thinned for the figures (`draw`, as `save_run_figures` and `Result.plot`
    draw them), but a stride would skip a one-sample peak: the pressure figure draws each
    drawn sample's largest value of those it stands for."""
    from rotordrop.plots.figures import MAX_PLOT_SAMPLES, draw, plot_hertz_pressure

    n = 3 * MAX_PLOT_SAMPLES + 7
    p = np.full((n, 2), 1.0e9)
    p[12_345, 1] = 5.3e9
    ds = result_dataset(
        {"hertz_pressure_inner": p, "hertz_pressure_outer": 1.01 * p},
        np.linspace(0.0, 2.0, n),
        BEARINGS,
    )
    ds["hertz_pressure_inner"].attrs["limit"] = 4.2e9
    ax = draw(plot_hertz_pressure, ds).axes[0]
    lower_inner = ax.lines[2]
    assert len(lower_inner.get_ydata()) <= MAX_PLOT_SAMPLES
    assert np.nanmax(lower_inner.get_ydata()) == pytest.approx(5300.0)  # MPa
    assert ax.lines[-1].get_ydata()[0] == pytest.approx(4200.0)


def test_thinned_reads_a_file_block_by_block_as_strides_and_window_peaks(tmp_path, monkeypatch):
    """The figures' thinning of a lazily read results.nc, in blocks that do not divide the
    stride's windows evenly, equals every k-th sample of the whole record, and a peak series
    the largest value of each k samples (the last window short); the stored dtype is kept."""
    import rotordrop.analysis.chunked as chunked
    from rotordrop.plots.reading import stride, thinned
    from rotordrop.simulate import open_results

    n, most = 1003, 100
    k = stride(n, most)
    rng = np.random.default_rng(3)
    ds = make_result_dataset(n)
    ds["radial_force"] = (("time", "bearing"), rng.random((n, 2)))
    ds["whirl_regime"] = (("time", "bearing"), rng.integers(0, 5, (n, 2)).astype(np.int8))
    ds.to_netcdf(tmp_path / "r.nc", engine="h5netcdf")
    monkeypatch.setattr(chunked, "CHUNK_SAMPLES", 37)  # blocks of 33 = 3 strides of 11
    lazy = open_results(tmp_path / "r.nc").chunk(time=50)
    thin = thinned(
        lazy, most, ("rotor_speed", "radial_force", "whirl_regime"), peaks=("radial_force",)
    )
    assert k == 11 and thin.sizes["time"] == -(-n // k) <= most
    np.testing.assert_array_equal(thin["time"].values, ds["time"].values[::k])
    np.testing.assert_array_equal(thin["rotor_speed"].values, ds["rotor_speed"].values[::k])
    assert thin["whirl_regime"].dtype == np.int8
    np.testing.assert_array_equal(thin["whirl_regime"].values, ds["whirl_regime"].values[::k])
    f = ds["radial_force"].values
    peaks = [f[i : i + k].max(axis=0) for i in range(0, n, k)]
    np.testing.assert_array_equal(thin["radial_force"].values, peaks)
    short = thinned(ds, n, ("rotor_speed",))  # short enough: every sample, as it is
    np.testing.assert_array_equal(short["rotor_speed"].values, ds["rotor_speed"].values)


def test_whirl_plot_reads_the_orbit_rate_and_radius():
    from rotordrop.plots.figures import plot_whirl

    ds = make_result_dataset(2000)
    fig = plot_whirl(ds)
    ax_r, ax_w = fig.axes
    radius = ax_r.lines[0].get_ydata()
    assert np.allclose(radius, ORBIT_RADIUS * 1e3)  # mm, upper bearing
    # the synthetic orbit turns forward at 2π·50 rad/s while the rotor spins at 2000 e^(−t)
    t = ds.time.values
    expected = 2 * np.pi * 50.0 / (2000.0 * np.exp(-t))
    ratio = ax_w.lines[1].get_ydata()  # lines[0] is the zero line
    mid = slice(200, 1800)  # away from the window's edge effects
    assert np.allclose(ratio[mid], expected[mid], rtol=1e-2)


def test_the_synthetic_dataset_is_built_on_the_output_registry():
    from rotordrop.output_registry import BY_NAME

    ds = make_result_dataset(10)
    for name, var in ds.data_vars.items():
        out = BY_NAME[name]
        assert var.dims == out.dims and var.attrs["units"] == out.units, name
    with pytest.raises(KeyError):
        result_dataset({"no_such_output": np.zeros(3)}, np.arange(3.0))
