"""The spin-down use case: the preset reaches the stop speed, and its figure's data read in
bounded memory (chunk by chunk from the file) equal those of the whole result in memory."""

import math

import numpy as np
import pytest
import xarray as xr

from rotordrop.analysis.orbit import WHIRL_REGIMES
from rotordrop.plots.spindown import plot_spindown, spindown_bins
from rotordrop.scenario import load_scenario
from rotordrop.testing import result_dataset


def _brake_time(jp, torque, c, w0, w1):
    """Time for Jp dΩ/dt = −T − c Ω² to take Ω from w0 to w1 (closed form)."""
    k = math.sqrt(c / torque)
    return jp / math.sqrt(c * torque) * (math.atan(w0 * k) - math.atan(w1 * k))


def test_spindown_preset_reaches_the_stop_speed_before_its_cap():
    sc = load_scenario("Pang2023-spindown")
    d = sc.drop
    assert sc.solver.stream and d.stop_speed == pytest.approx(1000 * math.pi / 30)
    assert d.drive_torque < 0 and d.drag_coefficient > 0
    t = _brake_time(
        sc.rotor.polar_inertia, -d.drive_torque, d.drag_coefficient, d.speed, d.stop_speed
    )
    # brake and windage alone: 53 s; the bearings' drag only shortens it
    assert 40 < t < 0.6 * d.duration


def test_long_spindown_preset_is_averaged_and_stops_before_its_cap():
    sc = load_scenario("Pang2023-spindown-long")
    d = sc.drop
    assert sc.solver.averaging.enabled and sc.solver.stream
    assert d.stop_speed == pytest.approx(1000 * math.pi / 30)
    t = _brake_time(
        sc.rotor.polar_inertia, -d.drive_torque, d.drag_coefficient, d.speed, d.stop_speed
    )
    # brake and windage alone: 441 s (the bearings' drag shortens it to the measured 367 s)
    assert 400 < t < 0.5 * d.duration


def test_unassisted_spindown_preset_has_no_brake_and_a_cap_the_bearings_drag_meets():
    sc = load_scenario("Pang2023-spindown-unassisted")
    d, long = sc.drop, load_scenario("Pang2023-spindown-long")
    assert d.drive_torque == 0 and sc.solver.averaging == long.solver.averaging
    assert sc.solver.stream and d.stop_speed == pytest.approx(1000 * math.pi / 30)
    # the windage alone, Ω(t) = Ω0 / (1 + c_d Ω0 t / Jp): 12 700 s, beyond the cap; the
    # bearings' drag makes it the measured 1 668 s (docs/coastdown.md)
    windage = sc.rotor.polar_inertia / d.drag_coefficient * (1 / d.stop_speed - 1 / d.speed)
    assert 2 * 1668 < d.duration < windage


def test_a_day_long_cap_is_refused_only_where_the_run_cannot_project():
    """A cap beyond drop.duration / solver.max_step steps is refused up front for a resolved run
    (it could never finish), not for an averaged one, whose projected stretches take no steps."""
    from rotordrop.errors import InputError

    day = {"drop.duration": "86400 s"}
    assert load_scenario("Pang2023-spindown-unassisted", day).drop.duration == 86400.0
    with pytest.raises(InputError, match="solver.max_step"):
        load_scenario("Pang2023-spindown-unassisted", day | {"solver.averaging.enabled": False})


def _whirling(n=3001, rate=1e3, seed=0):
    """A rotor whirling forward at 0.24 × its spin on the bore, slowing linearly; one pressure spike."""
    sc = load_scenario("Pang2023-coastdown")
    t = np.arange(n) / rate
    spin = sc.drop.speed * (1 - 0.3 * t / t[-1])
    phi = np.cumsum(0.24 * spin) / rate
    r = 0.21e-3 * (1 + 0.01 * np.random.default_rng(seed).standard_normal(n))
    two = np.ones((n, 2))
    pressure = 1.6e9 * two
    pressure[1234, 1] = 3.3e9
    values = {
        "rotor_speed": spin,
        "ring_speed": 0.99 * spin[:, None] * two,
        "orbit_rel_x": (r * np.cos(phi))[:, None] * two,
        "orbit_rel_y": (r * np.sin(phi))[:, None] * two,
        "max_hertz_pressure": pressure,
        "contact_radial": two,
        "slip_speed": 0.5 * two,
        "radial_clearance": np.full(2, sc.upper.clearance.radial),
        "temperature": 293.15 + 50.0 * (t / t[-1])[:, None, None] * np.ones((n, 2, 5)),
    }
    return result_dataset(
        values, t, attrs={"scenario_toml": sc.to_toml(), "scenario_name": "synthetic"}
    )


def test_bins_read_in_chunks_equal_the_whole_result_in_memory(tmp_path):
    ds = _whirling()
    whole = spindown_bins(ds, bins=200, chunk=10**9)
    ds.to_netcdf(tmp_path / "results.nc", engine="h5netcdf")
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as lazy:
        chunked = spindown_bins(
            lazy, bins=200, chunk=97
        )  # odd chunks, margins for the whirl window
    xr.testing.assert_equal(chunked, whole)
    assert whole.attrs["samples_per_bin"] == 16  # ceil(3001 / 200)
    assert whole.sizes["bin"] == math.ceil(3001 / 16) <= 200


def test_bins_take_the_verdicts_whirl_regime_where_the_result_has_it():
    ds = _whirling()
    classified = spindown_bins(ds, bins=100).whirl_regime
    assert np.all(classified.values == WHIRL_REGIMES.index("forward_whirl"))
    codes = np.zeros((ds.sizes["time"], 2), dtype=np.int8)
    codes[:, 1] = WHIRL_REGIMES.index("backward_whirl")
    ds["whirl_regime"] = (("time", "bearing"), codes)
    stored = spindown_bins(ds, bins=100).whirl_regime
    assert np.all(stored.sel(bearing="lower").values == WHIRL_REGIMES.index("backward_whirl"))
    assert np.all(stored.sel(bearing="upper").values == 0)


def test_bins_keep_peaks_means_and_the_regime():
    ds = _whirling()
    b = spindown_bins(ds, bins=100)
    per = b.attrs["samples_per_bin"]
    assert (
        float(b.max_hertz_pressure.sel(bearing="lower").max()) == 3.3e9
    )  # a thinned series misses it
    assert int(np.argmax(b.max_hertz_pressure.sel(bearing="lower").values)) == 1234 // per
    np.testing.assert_allclose(
        b.rotor_speed[:3], [ds.rotor_speed[i * per : (i + 1) * per].mean() for i in range(3)]
    )
    assert float(b.orbit_radius.max()) < 0.21e-3 * 1.05
    inner = b.whirl_regime.isel(
        bin=slice(1, -1)
    )  # the end bins' windows are cut by the record's ends
    assert (inner == WHIRL_REGIMES.index("forward_whirl")).all()
    heat = b.temperature.isel(bearing=0, node=0).values  # a linear rise: bin means at bin centres
    np.testing.assert_allclose(heat, 293.15 + 50.0 * b.time.values / float(ds.time[-1]), rtol=1e-12)


def test_spindown_figure_has_a_regime_band_per_bearing():
    fig = plot_spindown(spindown_bins(_whirling(), bins=100))
    assert len(fig.axes) == 6  # speeds, orbit, pressure, temperatures, two regime bands
    assert fig.axes[3].get_ylabel() == "temperature\n[°C]"
    assert fig.axes[0].get_ylabel() == "speed [r/min]"


@pytest.mark.parametrize("width", [1, 2, 7, 24, 25, 300])
def test_moving_mean_equals_numpy_convolve_same(width):
    """The whirl figure's window mean is numpy's 'same' convolution with a box, NaN windows
    included, in O(n); near the ends it is the mean of the samples the window holds (padding
    with zeros would pull the figure's last half-window towards no whirl)."""
    from rotordrop.plots.figures import moving_mean

    a = np.random.default_rng(width).normal(500.0, 50.0, 301)
    a[[40, 41, 200]] = np.nan
    expected = np.convolve(a, np.ones(width) / width, mode="same")
    inner = slice(width // 2, a.size - (width - 1) // 2)  # windows wholly inside the record
    np.testing.assert_allclose(moving_mean(a, width)[inner], expected[inner], rtol=1e-12, atol=1e-9)
    held = np.convolve(np.ones(a.size), np.ones(width), mode="same")  # samples in each window
    means = np.convolve(np.nan_to_num(a), np.ones(width), mode="same") / held
    finite = np.isfinite(expected)
    np.testing.assert_allclose(moving_mean(a, width)[finite], means[finite], rtol=1e-12)
    np.testing.assert_allclose(moving_mean(np.full(50, 0.58), width), 0.58, rtol=1e-12)


def test_whirl_rate_read_in_chunks_equals_the_whole_record(tmp_path):
    from rotordrop.plots.figures import _whirl_ratio

    ds = _whirling()
    ds.to_netcdf(tmp_path / "results.nc", engine="h5netcdf")
    keep = slice(0, None, 3)
    whole = _whirl_ratio(ds, "upper", 25, keep, chunk=10**9)
    with xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf") as lazy:
        chunked = _whirl_ratio(lazy, "upper", 25, keep, chunk=97)
    assert whole.size == chunked.size == 1001
    np.testing.assert_allclose(chunked, whole, rtol=1e-9, atol=0)
    np.testing.assert_allclose(whole[20:-20], 0.24, rtol=0.02)  # the synthetic forward whirl
