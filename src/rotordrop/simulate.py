"""One drop, end to end: Scenario -> Model -> integration -> Result (xarray) -> summary."""

from __future__ import annotations

import contextlib
import json
import shutil
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__
from ._duckarrays import defer_dask_array
from .assess import thermal, verdict
from .assess.thermal import HeatNetwork
from .display import overrides_text, summary_html, title, verdict_text
from .display import warnings as display_warnings
from .errors import InputError, Interrupted, OutputError, SolverError, did_you_mean
from .fsutil import (
    atomic_write_bytes,
    atomic_write_text,
    check_free_space,
    check_not_open,
    check_writable,
    netcdf_bytes,
)
from .output_registry import BY_NAME, OUTPUTS
from .rundir import RESULTS, SUMMARY, RunDir
from .scenario import Scenario, load_scenario, scenario_of_results
from .solve import layout as L
from .solve.integrate import Integration, integrate
from .solve.kernel import energy_flows, observe
from .solve.model import Model, build_model

defer_dask_array()  # no dask.array import for an in-memory run (~0.3 s of start-up)

_BEARING_VARS = [o.name for o in OUTPUTS if o.source == "observable" and o.dims == ("time", "bearing")]


@dataclass
class Result:
    """A drop's time histories (`dataset`) and metrics (`summary`)."""

    dataset: xr.Dataset
    summary: dict
    model: Model | None = None

    streamed_to: Path | None = None

    def save(self, out_dir, figures: bool = True) -> Path:
        """Write results.nc, summary.json and (optionally) the PNG figures into out_dir, as one
        set (rundir.py): a kill, a full disk or a failure leaves the older set or this one,
        never a mix and never a torn file. Raises OutputError if the set cannot be written."""
        out = Path(out_dir)
        target = out / RESULTS
        in_place = self.streamed_to is not None and Path(self.streamed_to).absolute() == target.absolute()
        with RunDir(out).staged(keep={RESULTS} if in_place else ()) as stage:
            if not in_place:
                self._write_results(stage / RESULTS)
            atomic_write_text(stage / SUMMARY, json.dumps(self.summary, indent=2, allow_nan=False) + "\n")
            if figures:
                _draw_figures(self.dataset, stage)
        return out

    def _write_results(self, path: Path) -> None:
        if self.streamed_to is not None:  # streamed elsewhere: copy the file, don't load it
            shutil.copyfile(self.streamed_to, path)
        else:  # built in memory, then written by Python: a full disk is an OSError, not a crash
            atomic_write_bytes(path, netcdf_bytes(self.dataset))

    def plot(self, name: str | None = None, out_dir=None):
        """The figure `name` (a matplotlib Figure; `figure_names()` lists them), or all of them
        as a dict name -> Figure. Files are written only with `out_dir`: `<out_dir>/<name>.png`
        (all of them: the figures `save` writes). E.g. `result.plot("orbit")`."""
        from .plots.figures import FIGURE_FILES, draw, save_run_figures, thin_for_figures

        plots = {Path(f).stem: fn for f, fn in FIGURE_FILES.items()}
        if name is None:
            if out_dir is not None:
                save_run_figures(self.dataset, out_dir)
            thin = thin_for_figures(self.dataset)
            return {n: draw(fn, self.dataset, thin) for n, fn in plots.items()}
        if name not in plots:
            raise InputError("plot", name, "one of: " + ", ".join(plots) + did_you_mean(name, plots))
        fig = draw(plots[name], self.dataset)
        if out_dir is not None:
            Path(out_dir).mkdir(parents=True, exist_ok=True)
            fig.savefig(Path(out_dir) / f"{name}.png", dpi=120, format="png")
        return fig

    @staticmethod
    def figure_names() -> list[str]:
        """The names `plot` takes."""
        from .plots.figures import FIGURE_FILES

        return [Path(f).stem for f in FIGURE_FILES]

    @property
    def title(self) -> str:
        """The scenario's name with the overrides it was run with."""
        attrs = self.dataset.attrs
        return title(str(attrs.get("scenario_name", "?")), str(attrs.get("overrides") or ""))

    def __repr__(self) -> str:
        s = self.summary
        state = "ok" if s.get("ok") else f"NOT OK ({s.get('solver_message')})"
        n = self.dataset.sizes.get("time", 0)
        span = f"{float(self.dataset['time'][n - 1]):.3g} s" if n else "no samples"
        peak = s.get("peak_axial_force_N")
        radial = [s.get(f"peak_radial_force_{b}_N") for b in ("upper", "lower")]
        parts = [f"{self.title}: {state}, {span}"]
        if peak is not None:
            parts.append(f"peak axial {peak / 1e3:.3g} kN")
        if None not in radial:
            parts.append(f"peak radial {radial[0] / 1e3:.3g} / {radial[1] / 1e3:.3g} kN")
        n_warn = len(display_warnings(s))
        if n_warn:
            parts.append(f"{n_warn} warning{'s' * (n_warn > 1)}")
        verdict = verdict_text(s)
        if verdict:
            parts.append(verdict)
        return f"<rotordrop Result {', '.join(parts)}>"

    def _repr_html_(self) -> str:
        return summary_html(self.summary, self.title)


def _draw_figures(ds: xr.Dataset, directory: Path) -> None:
    """The figures are derived from results.nc: if drawing them fails (a full disk, a run too
    short to plot), the set is committed without them, with a warning, rather than lost."""
    from .plots.figures import FIGURE_FILES, LONG_RUN_FIGURES, save_run_figures

    try:
        save_run_figures(ds, directory)
    except Exception as exc:  # noqa: BLE001 - results and summary matter more than pictures
        for name in [*FIGURE_FILES, *LONG_RUN_FIGURES]:
            (directory / name).unlink(missing_ok=True)
        warnings.warn(f"{directory.parent}: figures not written ({type(exc).__name__}: {exc}); "
                      "results.nc and summary.json are", RuntimeWarning, stacklevel=3)


def _var(name, data):
    """The variable `name` of the output registry (its dims, units and long name) holding `data`."""
    o = BY_NAME[name]
    return xr.Variable(o.dims, data, attrs={"units": o.units, "long_name": o.long_name})


def build_dataset(model: Model, run: Integration, energy_initial: float | None = None,
                  heat: HeatNetwork | None = None) -> xr.Dataset:
    """Assemble the result Dataset (docs/dev/contracts.md) from the sampled states.

    `energy_initial`: the audit's total at t = 0 when `run` holds a later stretch of the drop;
    `heat`: the thermal state at the end of the previous stretch (docs/assessment.md §4), which
    this stretch advances; default: a fresh network, all nodes at ambient at the first sample."""
    t, y = run.t, run.y
    n = t.size
    obs = np.full((n, L.N_OBS), np.nan)
    if n:
        observe(t, y, model.p, obs)
    sc = model.scenario
    v = {}
    v["rotor_x"] = _var("rotor_x", y[:, L.X])
    v["rotor_y"] = _var("rotor_y", y[:, L.Y])
    v["rotor_z"] = _var("rotor_z", y[:, L.Z])
    v["rotor_theta_x"] = _var("rotor_theta_x", y[:, L.THX])
    v["rotor_theta_y"] = _var("rotor_theta_y", y[:, L.THY])
    v["rotor_speed"] = _var("rotor_speed", y[:, L.OMEGA])
    per = {k: np.empty((n, L.N_BEARINGS)) for k in
           ("orbit_x", "orbit_y", "orbit_rel_x", "orbit_rel_y", "ring_x", "ring_y", "ring_z",
            "ring_speed", "friction_energy", "friction_energy_axial", "friction_energy_radial",
            "heat_face", "heat_bore", "heat_support")}
    for b, geo in enumerate(model.bearings):
        s = L.sb(b)
        h = geo.height
        ox = y[:, L.X] + h * y[:, L.THY]
        oy = y[:, L.Y] - h * y[:, L.THX]
        per["orbit_x"][:, b] = ox - y[:, s + L.XH]
        per["orbit_y"][:, b] = oy - y[:, s + L.YH]
        per["orbit_rel_x"][:, b] = ox - y[:, s + L.XB]
        per["orbit_rel_y"][:, b] = oy - y[:, s + L.YB]
        per["ring_x"][:, b] = y[:, s + L.XB]
        per["ring_y"][:, b] = y[:, s + L.YB]
        per["ring_z"][:, b] = y[:, s + L.ZB]
        per["ring_speed"][:, b] = y[:, s + L.WB]
        q = L.Q0 + b * L.NQB
        per["friction_energy_axial"][:, b] = y[:, q + L.D_FRICTION_AXIAL]
        per["friction_energy_radial"][:, b] = y[:, q + L.D_FRICTION_RADIAL]
        per["friction_energy"][:, b] = y[:, q + L.D_FRICTION_AXIAL] + y[:, q + L.D_FRICTION_RADIAL]
        per["heat_face"][:, b] = y[:, q + L.D_CONTACT_AXIAL] + y[:, q + L.D_FRICTION_AXIAL]
        per["heat_bore"][:, b] = y[:, q + L.D_CONTACT_RADIAL] + y[:, q + L.D_FRICTION_RADIAL]
        per["heat_support"][:, b] = y[:, q + L.D_SUPPORT]
    for k, arr in per.items():
        v[k] = _var(k, arr)
    for k in _BEARING_VARS:
        cols = [b * L.NOB + BY_NAME[k].index for b in range(L.N_BEARINGS)]
        v[k] = _var(k, obs[:, cols])
    nball = max(g.balls for g in model.bearings)
    if sc.solver.store_ball_loads:
        loads = np.stack([obs[:, L.O_BALLS + b * L.MAX_BALLS:L.O_BALLS + b * L.MAX_BALLS + nball]
                          for b in range(L.N_BEARINGS)], axis=1)
        for b, g in enumerate(model.bearings):
            loads[:, b, g.balls:] = np.nan
        v["ball_load"] = _var("ball_load", loads)
    dissipated, external = energy_flows(np.ascontiguousarray(y, dtype=float))
    kin, pot = obs[:, L.O_KE], obs[:, L.O_PE]
    total = kin + pot + dissipated - external
    v["energy_kinetic"] = _var("energy_kinetic", kin)
    v["energy_potential"] = _var("energy_potential", pot)
    v["energy_dissipated"] = _var("energy_dissipated", dissipated)
    v["work_external"] = _var("work_external", external)
    if energy_initial is None:
        energy_initial = float(total[0]) if n else 0.0
    v["energy_residual"] = _var("energy_residual", total - energy_initial)
    v["radial_clearance"] = _var("radial_clearance", np.array([g.radial_clearance for g in model.bearings]))
    # ---- heat: the thermal network rides along (docs/assessment.md §4) ----
    heat = heat if heat is not None else thermal.networks(sc)
    heat_in = np.stack([per[k] for k in thermal.SOURCES], axis=2)
    for k, arr in thermal.as_variables(heat.advance(t, heat_in), t, L.BEARING_NAMES,
                                       sc.limits.temperature_steel).items():
        v[k] = arr.variable
    coords = {"time": ("time", t, {"units": "s", "long_name": "time after the AMB failure"}),
              "bearing": ("bearing", list(L.BEARING_NAMES)), "node": ("node", list(thermal.NODES))}
    if sc.solver.store_ball_loads:
        coords["ball"] = ("ball", np.arange(nball))
    attrs = {
        "title": f"rotordrop result: {title(sc.name, sc.overrides)}",
        "scenario_name": sc.name,
        "overrides": overrides_text(sc.overrides),  # "" for none; the values in scenario_toml
        "rotor_mass_kg": sc.rotor.mass,
        "gravity_m_s2": sc.environment.gravity,
        "nominal_speed_rad_s": sc.drop.speed,
        "axial_clearance_m": model.bearings[0].axial_clearance,
        "scenario_toml": sc.to_toml(),
        "rotordrop_version": __version__,
        **solver_attrs(run, energy_initial),
        "complete": 1,  # the dataset holds every sample the run computed (a stream: 0 until closed)
        "Conventions": "CF-1.8",
    }
    return xr.Dataset(v, coords=coords, attrs=attrs)


def solver_attrs(run: Integration, energy_initial: float) -> dict:
    """The result's attributes from the integration: the solver's outcome and counts and, with
    `solver.averaging`, the jumps (docs/coastdown.md, "Whirl-cycle averaging": `averaged_intervals` holds their start
    and end times in pairs)."""
    attrs = {"solver_method": run.method, "solver_nfev": run.nfev, "solver_steps": run.steps,
             "solver_rejected": run.rejected, "solver_status": run.status,
             "solver_message": run.message, "wall_time_s": run.wall_time,
             "energy_total_initial_J": energy_initial}
    if "jumps" in run.extra:
        attrs |= {"averaging_jumps": run.extra["jumps"], "averaged_s": run.extra["averaged_s"],
                  "averaged_intervals": np.asarray(run.extra["averaged_intervals"], float).reshape(-1)}
    return attrs


def simulate(scenario: Scenario | str, *, progress: bool = False, overrides=None, stream_to=None) -> Result:
    """Run one drop. `scenario` is a Scenario, a preset name or a TOML path.

    With `stream_to` (a path), the samples are written to that results.nc block by block as the
    run goes and never held in memory together (long coast-downs); `Result.dataset` then reads
    that file lazily, its time without an index (`open_results`). The file is flushed after
    every block and carries ``complete = 0`` until the run closes it: a killed run leaves a
    readable file up to its last block.

    Raises InputError for bad input, OutputError (before the integration where it can be
    known) for a stream target that cannot be written, SolverError (with `.partial`) if the
    integration fails; on Ctrl-C, Interrupted (a KeyboardInterrupt) with `.partial`, the Result
    up to it (a streamed run: its file as the interrupt left it, complete = 0)."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    model = build_model(scenario)
    bar = _progress_bar(scenario.drop.duration) if progress else contextlib.nullcontext(None)
    interrupted = None
    if stream_to is None:
        with bar as cb:
            try:
                run = integrate(model, progress=cb)
            except Interrupted as exc:  # the samples so far are a result, as a failed run's are
                run, interrupted = exc.run, exc
        ds = build_dataset(model, run)
        ds = ds.assign(verdict.derive(ds, scenario))
    else:
        run = _integrate_streamed(model, bar, Path(stream_to))
        ds = open_results(stream_to)
    summary = run_summary(ds, scenario)
    result = Result(ds, summary, model, streamed_to=None if stream_to is None else Path(stream_to))
    if interrupted is not None:
        interrupted.partial = result
        raise interrupted
    if not run.success:
        raise SolverError(f"{scenario.name}: {run.message}", partial=result)  # the caller keeps .partial or not
    return result


def open_results(path) -> xr.Dataset:
    """A results.nc read lazily, its `time` without an index: an index holds the whole series
    in memory (8 B per sample; docs/coastdown.md, "Memory"). How a streamed run's
    `Result.dataset` and the report read a file. Select by position (`isel`), or add the index
    where it is wanted: `ds.set_xindex("time")`."""
    return xr.open_dataset(path, engine="h5netcdf", create_default_indexes=False)


def run_summary(ds: xr.Dataset, scenario: Scenario | None) -> dict:
    """summary.json of a run: its status, its metrics and, given its scenario, the verdict."""
    from .analysis.status import summarize_run

    summary = summarize_run(ds)
    if scenario is not None:
        summary["assessment"] = _assessment(ds, scenario, summary)
    return summary


def summary_from_results(ds: xr.Dataset) -> dict:
    """summary.json rebuilt from a run's results.nc (the report's, where summary.json is missing
    or unreadable): the verdict too where the file's scenario (attr scenario_toml) still loads
    and the file holds the verdict's variables."""
    try:
        return run_summary(ds, scenario_of_results(ds.attrs))
    except (InputError, KeyError):  # an older file: its status and metrics, no verdict
        return run_summary(ds, None)


def _assessment(ds: xr.Dataset, scenario: Scenario, summary: dict) -> dict:
    """The verdict (docs/assessment.md §3); for a run that is not ok, of its valid part only
    (the samples its metrics cover, analysis/status.py)."""
    from .analysis.status import valid_samples

    if summary.get("ok"):
        return verdict.judge(ds, scenario)
    block = verdict.judge(ds.isel(time=slice(0, valid_samples(ds))), scenario)
    block["notes"].insert(0, "the run did not finish: judged on its valid part only (metrics_valid_until_s)")
    return block


def _integrate_streamed(model: Model, bar, path: Path) -> Integration:
    with _NetCDFStream(model, path) as stream, bar as cb:
        run = integrate(model, progress=cb, sink=stream)
        stream.flush()
        stream.append_verdict(model.scenario)
        stream.finish(run)
    return run


def expected_output_bytes(scenario: Scenario, figures: bool = True) -> int:
    """An upper estimate of a run's files: every output sample over the whole duration (an
    earlier stop at drop.stop_speed only makes them smaller), plus figures and headroom."""
    n = int(scenario.drop.duration * scenario.solver.output_rate) + 2
    columns = 1 + 6 + 5 + L.N_BEARINGS * (11 + 5 + len(_BEARING_VARS) + 3 + len(thermal.NODES) + 4)
    if scenario.solver.store_ball_loads:
        columns += L.N_BEARINGS * L.MAX_BALLS
    return int(1.1 * 8 * n * columns) + (3_000_000 if figures else 0) + 1_000_000


#: HDF5's chunk cache per dataset of the file a run streams to: a few of its ~8 kB chunks (the
#: one a block of samples ends in stays cached for the next block). HDF5 2.0's default, 8 MiB
#: per dataset, fills as a long run is written and its verdict derived: up to ~400 MB for the
#: ~50 variables (docs/coastdown.md, "Memory"). The summary's reading keeps the default.
H5_CACHE = {"rdcc_nbytes": 64 * 1024}


class _NetCDFStream:
    """Appends the samples to a netCDF4 file with an unlimited time dimension, in blocks of at
    most FLUSH_SAMPLES samples or FLUSH_SECONDS of wall time (building a Dataset per 5 ms chunk
    would cost more than the integration). Every block is flushed to disk at the HDF5 level;
    the file says ``complete = 0`` until `finish`. Before each block the free space is checked,
    so a full disk stops the run with an OutputError and a readable file, not a crash."""

    FLUSH_SAMPLES = 10_000
    FLUSH_SECONDS = 2.0

    def __init__(self, model: Model, path):
        self.model = model
        self.path = Path(path)
        self.n = 0
        self.energy_initial = None
        self.heat = thermal.networks(model.scenario)  # the thermal state, carried across blocks
        self.pending_t, self.pending_y, self.pending = [], [], 0
        self._last_write = time.monotonic()
        self._closing = contextlib.ExitStack()
        try:
            self._open()
        except BaseException:
            self._closing.close()
            raise

    def _open(self):
        import h5netcdf
        import h5py

        directory = check_writable(self.path.parent)
        if self.path.name == RESULTS:  # a run directory: ours until the run ends
            rd = RunDir(directory)
            self._closing.enter_context(rd.locked())
            rd.probe(expected_output_bytes(self.model.scenario, figures=False))
            rd.begin_stream()
        else:
            check_not_open(self.path)
            check_free_space(directory, expected_output_bytes(self.model.scenario, figures=False))
        self.path.unlink(missing_ok=True)  # never truncate a file another program may be reading
        self.h5 = self._closing.enter_context(h5py.File(self.path, "w", track_order=True, **H5_CACHE))
        self.file = self._closing.enter_context(h5netcdf.File(self.h5, "w"))
        self.file.attrs["complete"] = 0
        self._sync()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        """Close; on an interruption (Ctrl-C, a solver exception) the samples computed so far
        are written first. After an output error nothing more is written."""
        try:
            if exc_type is not None and not isinstance(exc, OutputError):
                with contextlib.suppress(Exception):  # keep the original exception
                    self.flush()
        finally:
            self._closing.close()

    def __call__(self, t, y):
        self.pending_t.append(t)
        self.pending_y.append(y)
        self.pending += t.size
        if self.pending >= self.FLUSH_SAMPLES or time.monotonic() - self._last_write >= self.FLUSH_SECONDS:
            self.flush()

    def flush(self):
        if not self.pending:
            return
        t, y = np.concatenate(self.pending_t), np.concatenate(self.pending_y)
        self.pending_t, self.pending_y, self.pending = [], [], 0
        check_free_space(self.path.parent, 2 * t.size * y.shape[1] * 8 * 3 + 4_000_000)
        self._write(t, y)
        self._sync()
        self._last_write = time.monotonic()

    def _sync(self):
        self.file.flush()  # h5netcdf's own metadata
        self.h5.flush()  # and HDF5's: the file on disk is whole up to this block

    def _write(self, t, y):
        chunk = build_dataset(self.model, Integration(t, y, "stream"), self.energy_initial, self.heat)
        if self.energy_initial is None:
            self.energy_initial = float(chunk.attrs["energy_total_initial_J"])
        if self.n == 0:
            self._create(chunk)
        k = t.size
        f = self.file
        f.resize_dimension("time", self.n + k)
        for name in list(chunk.data_vars) + ["time"]:
            var = chunk[name]
            if "time" in var.dims:
                f.variables[name][self.n:self.n + k, ...] = var.values
        self.n += k

    def _create(self, chunk: xr.Dataset):
        """Dimensions, variables and the run's attrs (not the solver's: it has not finished)."""
        import h5py

        f = self.file
        dims = {"time": None}
        dims.update({d: chunk.sizes[d] for d in chunk.dims if d != "time"})
        f.dimensions = dims
        for name in chunk.coords:
            var = chunk[name]
            if var.dims != ("time",):
                values = var.values
                if values.dtype.kind in "US":  # labels: variable-length strings
                    f.create_variable(name, var.dims, dtype=h5py.string_dtype(),
                                      data=np.array([str(x) for x in values], dtype=object))
                else:
                    f.create_variable(name, var.dims, dtype=values.dtype, data=values)
        for name in list(chunk.data_vars) + ["time"]:
            var = chunk[name]
            if "time" in var.dims:
                v = f.create_variable(name, var.dims, dtype=var.dtype, chunks=True)
            else:
                v = f.create_variable(name, var.dims, dtype=var.dtype, data=var.values)
            v.attrs.update(var.attrs)
        for key, value in chunk.attrs.items():
            if not key.startswith("solver_") and key not in ("wall_time_s", "complete"):
                f.attrs[key] = value

    def dataset(self) -> xr.Dataset:
        """The samples written so far as a lazy (dask) Dataset over the open file's HDF5
        datasets, dims from the output registry (xarray's reader of a file open for writing
        takes seconds: it sizes every dimension for every variable). The time coordinate is
        lazy too and has no index: an index would hold the whole series in memory, and every
        derived variable a copy of it (docs/coastdown.md, "Memory")."""
        import dask.array as da

        h5 = self.h5

        def lazy(name):
            return da.from_array(h5[name], chunks=self._chunks(h5[name]))

        coords = {"bearing": ("bearing", list(L.BEARING_NAMES))}
        if "ball" in h5:
            coords["ball"] = ("ball", h5["ball"][...])
        coords = xr.Coordinates(coords).assign(
            xr.Coordinates({"time": ("time", lazy("time"))}, indexes={}))
        data = {name: (BY_NAME[name].dims, lazy(name)) for name in h5 if name in BY_NAME}
        return xr.Dataset(data, coords=coords)

    def _chunks(self, dataset) -> tuple:
        """The blocks the verdict reads (CHUNK_SAMPLES): one dask task per block, so that the
        graphs of the verdict's lazy variables stay small (with blocks of FLUSH_SAMPLES, the
        stress module's graph alone grew by 10 B per sample; docs/coastdown.md, "Memory")."""
        from .analysis.chunked import CHUNK_SAMPLES

        return (CHUNK_SAMPLES,) + dataset.shape[1:]

    def append(self, variables: dict) -> None:
        """Variables computed from the whole run (the verdict's), written once at its end, block
        by block along time: a lazy variable by `dask.array.store`, which computes and writes
        its blocks with the graph optimized once (computing each block's slice optimized the
        whole graph again: a time that grew with the square of the run)."""
        import dask.array as da

        for name, var in variables.items():
            v = self.file.create_variable(name, var.dims, dtype=var.dtype,
                                          chunks=True if "time" in var.dims else None)
            v.attrs.update(var.attrs)
            if "time" not in var.dims:
                v[...] = var.values
                continue
            if var.chunks is not None:
                da.store(var.data, v, lock=True)
                continue
            for i in range(0, self.n, self.FLUSH_SAMPLES):
                v[i:i + self.FLUSH_SAMPLES, ...] = var.isel(time=slice(i, i + self.FLUSH_SAMPLES)).values
        self._sync()

    def append_verdict(self, scenario: Scenario) -> None:
        """The verdict's variables, one module at a time: each module's written (and dropped)
        before the next is derived from the file, which then holds them, so only one module's
        variables are ever in memory."""
        import dask

        # one thread: h5py reads and the stream's writes take a lock anyway, and each of dask's
        # worker threads kept its own malloc arena of freed blocks (+40 MB of the damage
        # module's two reads on a 1.67 M-sample run; docs/coastdown.md, "Memory")
        with dask.config.set(scheduler="synchronous"):
            for module in verdict.MODULES:
                self.append(verdict.derive(self.dataset(), scenario, modules=(module,)))

    def finish(self, run: Integration):
        """The last samples, the solver's outcome, and ``complete = 1``."""
        self.flush()
        for key, value in solver_attrs(run, self.energy_initial).items():
            if value is not None:
                self.file.attrs[key] = value
        self.file.attrs["complete"] = 1
        self._sync()


class _progress_bar:
    """A rich progress bar in simulated time."""

    def __init__(self, duration):
        self.duration = duration

    def __enter__(self):
        from rich.progress import (
            BarColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.prog = Progress(TextColumn("simulating"), BarColumn(),
                             TextColumn("{task.completed:.3f} / {task.total:.3f} s"),
                             TimeElapsedColumn(), TimeRemainingColumn(), transient=True)
        self.prog.__enter__()
        self.task = self.prog.add_task("drop", total=self.duration)
        return self

    def __call__(self, t):
        self.prog.update(self.task, completed=min(t, self.duration))

    def __exit__(self, *exc):
        return self.prog.__exit__(*exc)




class _CallableModule(type(sys.modules[__name__])):
    """`rotordrop.simulate` is this module and, for `import rotordrop as rd; rd.simulate(...)`,
    the function: importing a submodule binds its name on the package, so the module itself
    calls `simulate`."""

    def __call__(self, *args, **kwargs) -> Result:
        return simulate(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
