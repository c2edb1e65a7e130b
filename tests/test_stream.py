"""Long runs: results streamed to disk as they are computed, and the stop-speed end."""

import numpy as np
import pytest
import xarray as xr

from rotordrop.scenario import load_scenario
from rotordrop.simulate import simulate


def test_streamed_results_equal_the_in_memory_ones(tmp_path, monkeypatch):
    import rotordrop.simulate as sim

    monkeypatch.setattr(sim._NetCDFStream, "FLUSH_SAMPLES", 97)  # several blocks, odd sizes
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.03, "solver.chunk": 0.004})
    a = simulate(sc)
    b = simulate(sc, stream_to=tmp_path / "results.nc")
    assert b.dataset.sizes == a.dataset.sizes
    assert "time" not in b.dataset.xindexes  # read lazily without an index (open_results)
    for name in ("time", "rotor_z", "axial_force", "radial_force", "ring_speed", "energy_residual"):
        np.testing.assert_array_equal(b.dataset[name].values, a.dataset[name].values)
    assert b.summary == a.summary | {"wall_time_s": b.summary["wall_time_s"]}
    on_disk = xr.open_dataset(tmp_path / "results.nc", engine="h5netcdf")
    assert list(on_disk.bearing.values) == ["upper", "lower"]
    assert on_disk.attrs["solver_steps"] == a.dataset.attrs["solver_steps"]
    assert on_disk.axial_force.attrs["units"] == "N"


def test_streamed_derive_holds_no_whole_series(tmp_path, monkeypatch):
    """The end of a streamed run derives the verdict's variables from the file with HDF5's
    chunk cache limited and a lazy time without an index, so neither a cache that fills with
    the run nor a copy of the time per variable is held (docs/coastdown.md, "Memory"); the
    variables equal the in-memory run's."""
    import rotordrop.simulate as sim

    monkeypatch.setattr(sim._NetCDFStream, "FLUSH_SAMPLES", 97)
    seen = {}
    append = sim._NetCDFStream.append

    def spy(self, variables):
        seen["cache"] = self.h5.id.get_access_plist().get_cache()[2]
        for name, var in variables.items():
            if "time" in var.dims:
                seen[name] = ("time" in var.xindexes, var["time"].chunks is not None)
        append(self, variables)

    monkeypatch.setattr(sim._NetCDFStream, "append", spy)
    sc = load_scenario("Pang2023-centric", {"drop.duration": 0.03, "solver.chunk": 0.004})
    a = simulate(sc).dataset
    b = simulate(sc, stream_to=tmp_path / "results.nc").dataset
    assert seen.pop("cache") == sim.H5_CACHE["rdcc_nbytes"] < 1 << 20
    assert {"fatigue_damage", "wear_depth_radial", "whirl_regime"} <= set(seen)
    assert all(v == (False, True) for v in seen.values()), seen  # no index, time lazy
    for name in seen:
        np.testing.assert_array_equal(b[name].values, a[name].values, err_msg=name)


def test_run_stops_below_the_stop_speed():
    """A braking drive torque takes the rotor from 2000 to 1000 r/min: the run ends there."""
    omega0, stop, brake = 209.44, 104.72, -50.0
    sc = load_scenario(
        "Pang2023-centric",
        {
            "drop.speed": omega0,
            "drop.stop_speed": stop,
            "drop.drive_torque": brake,
            "drop.duration": 2.0,
        },
    )
    r = simulate(sc)
    t_end = float(r.dataset.time[-1])
    jp = sc.rotor.polar_inertia
    # friction only adds to the brake, and the loop checks the speed after each 5 ms chunk
    assert t_end <= (omega0 - stop) * jp / -brake + sc.solver.chunk
    assert t_end > 0.5 * (omega0 - stop) * jp / -brake
    assert float(r.dataset.rotor_speed[-1]) < stop + 0.05 * (omega0 - stop)
    assert r.summary["rotor_speed_end_rad_s"] < stop + 10


def test_coastdown_preset_streams():
    sc = load_scenario("Pang2023-coastdown")
    assert sc.solver.stream and sc.drop.duration == pytest.approx(60.0)
    assert sc.drop.stop_speed == pytest.approx(1000 * np.pi / 30)
    assert not sc.upper.housing.fixed and not sc.lower.housing.fixed


@pytest.mark.slow
def test_damped_supports_keep_the_whirl_at_the_clearance():
    """The coast-down preset's damped outer-ring supports bound the whirl that runs away on
    fixed rings: 1.5 s of the coast-down, radial forces of order 1 kN, orbit near the clearance."""
    sc = load_scenario("Pang2023-coastdown", {"drop.duration": 1.5, "solver.stream": False})
    s = simulate(sc).summary
    assert s["peak_radial_force_upper_N"] < 3000
    assert s["orbit_max_radius_upper_m"] < 1.2 * sc.upper.clearance.radial
    assert s["whirl_upper"] == "forward"
