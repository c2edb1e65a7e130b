"""Peak memory of the post-processing of a long streamed run (docs/coastdown.md, "Memory").

    python benchmarks/bench_memory.py --samples 3000000            # build the long file, then measure
    python benchmarks/bench_memory.py --samples 3000000 --figures  # with the nine figures

A long run is stood in for by a short one tiled in time: `Pang2023-spindown` is run for
`--seconds` (default 2 s, streamed, no figures), and its raw samples (the integration's, without
the verdict's variables) are written to a new results.nc, block by block, the samples after
1 s repeated with shifted times until the file holds `--samples` samples (3 000 000 at the
preset's 1 kHz: a 50 min spin-down). Then, in a fresh process, what `rotordrop run` does after
the integration of a streamed run (simulate.py): the verdict's variables derived from the lazily
read file and appended to it, the file reopened lazily, `summarize_run`, the assessment and
(`--figures`) the figures, each stage in its own process, printing its peak resident memory:
the process's (`ru_maxrss`, which the imports' transient may set) and the stage's own (Linux's
`VmHWM`, restarted after the imports).

The file's samples repeat, so its metrics mean nothing; the memory is the point. Run it with
another checkout's interpreter (`/path/to/other/.venv/bin/python benchmarks/bench_memory.py
--reuse`) to compare two versions on the same file.
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BLOCK = 10_000  # samples written at a time


def _rss_mb() -> float:
    """The process's peak resident set so far."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _status_mb(field: str) -> float:
    """VmRSS (now) or VmHWM (peak since the last reset) from /proc/self/status, in MB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _reset_peak() -> None:
    """Restart VmHWM from the current resident set (Linux: clear_refs 5), so that a stage's
    peak is not hidden below the imports' transient peak."""
    Path("/proc/self/clear_refs").write_text("5")


def _base_run(seconds: float, directory: Path) -> Path:
    from rotordrop.scenario import load_scenario
    from rotordrop.simulate import simulate

    path = directory / "base.nc"
    sc = load_scenario("Pang2023-spindown", {"drop.duration": seconds})
    simulate(sc, stream_to=path).dataset.close()
    return path


def _tile(base: Path, target: Path, samples: int) -> None:
    """Write `samples` samples: the base run, then its samples after 1 s repeated."""
    import h5netcdf
    import h5py
    import numpy as np
    import xarray as xr

    from rotordrop.output_registry import OUTPUTS

    derived = {o.name for o in OUTPUTS if o.source == "assessed"}  # the verdict's: derived again
    ds = xr.open_dataset(base, engine="h5netcdf").load()
    raw = [n for n in ds.data_vars if n not in derived and "time" in ds[n].dims]
    t = ds["time"].values
    head, tail = np.arange(t.size), np.flatnonzero(t > 1.0)
    period = t[-1] - t[tail[0]] + (t[1] - t[0])
    target.unlink(missing_ok=True)
    with h5py.File(target, "w", track_order=True) as h5, h5netcdf.File(h5, "w") as f:
        f.dimensions = {"time": None, **{d: ds.sizes[d] for d in ds.dims if d != "time"}}
        for name in ds.coords:
            if name != "time":
                values = ds[name].values
                if values.dtype.kind in "US":
                    f.create_variable(
                        name,
                        ds[name].dims,
                        dtype=h5py.string_dtype(),
                        data=np.array([str(x) for x in values], dtype=object),
                    )
                else:
                    f.create_variable(name, ds[name].dims, data=values)
        for name in ["time", *raw]:
            f.create_variable(name, ds[name].dims, dtype=ds[name].dtype, chunks=True).attrs.update(
                ds[name].attrs
            )
        for name in ds.data_vars:
            if name not in derived and "time" not in ds[name].dims:
                f.create_variable(name, ds[name].dims, data=ds[name].values).attrs.update(
                    ds[name].attrs
                )
        f.attrs.update({k: v for k, v in ds.attrs.items()})
        n = 0
        while n < samples:
            if n == 0:
                idx, shift = head, 0.0
            else:
                k = (n - head.size) // tail.size
                idx, shift = tail, t[-1] - t[tail[0]] + (t[1] - t[0]) + k * period
            idx = idx[: samples - n]
            for lo in range(0, idx.size, BLOCK):
                part = idx[lo : lo + BLOCK]
                f.resize_dimension("time", n + part.size)
                f.variables["time"][n : n + part.size] = t[part] + shift
                for name in raw:
                    f.variables[name][n : n + part.size, ...] = ds[name].values[part]
                n += part.size
        f.attrs["complete"] = 1


def _worker(work: Path, stage: str) -> None:
    """One stage of the post-processing of a streamed run, as simulate() does it, on `work`."""
    import tomllib

    import h5netcdf
    import h5py
    import xarray as xr

    from rotordrop import simulate
    from rotordrop.analysis.status import summarize_run
    from rotordrop.scenario import load_scenario
    from rotordrop.simulate import _assessment, _NetCDFStream

    cache = getattr(simulate, "H5_CACHE", {})  # the stream's HDF5 chunk cache (none before)
    out = {"imports_MB": _rss_mb(), "after_imports_MB": _status_mb("VmRSS")}
    _reset_peak()
    t0 = time.perf_counter()
    if stage == "derive":  # the end of _integrate_streamed: the verdict's variables appended
        with h5py.File(work, "r+", **cache) as h5, h5netcdf.File(h5, "r+") as f:
            scenario = load_scenario(tomllib.loads(str(f.attrs["scenario_toml"])))
            stream = _NetCDFStream.__new__(_NetCDFStream)  # the open stream, at the run's end
            stream.h5, stream.file, stream.n = h5, f, f.dimensions["time"].size
            stream.append_verdict(scenario)
    else:
        opener = getattr(simulate, "open_results", None)  # as simulate() reopens the file
        ds = opener(work) if opener else xr.open_dataset(work, engine="h5netcdf")
        scenario = load_scenario(tomllib.loads(str(ds.attrs["scenario_toml"])))
        if stage == "summary":
            summary = summarize_run(ds)
            summary["assessment"] = _assessment(ds, scenario, summary)
            out["summary"] = {
                k: summary[k]
                for k in (
                    "peak_radial_force_upper_N",
                    "whirl_dominant_upper",
                    "fatigue_damage_per_drop_lower",
                    "orbit_major_upper_m",
                )
            }
            out["passed"] = summary["assessment"]["passed"]
        else:
            from rotordrop.plots.figures import save_run_figures

            save_run_figures(ds, work.parent)
        ds.close()
    out["wall_s"], out["peak_MB"] = time.perf_counter() - t0, _rss_mb()
    out["stage_peak_MB"] = _status_mb("VmHWM")
    print(json.dumps(out))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=3_000_000)
    p.add_argument("--seconds", type=float, default=2.0, help="length of the base run [s]")
    p.add_argument(
        "--dir", type=Path, default=Path(tempfile.gettempdir()) / "rotordrop-bench-memory"
    )
    p.add_argument("--reuse", action="store_true", help="measure the file built before")
    p.add_argument("--figures", action="store_true")
    p.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    p.add_argument("--stage", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.worker:
        _worker(a.worker, a.stage)
        return
    a.dir.mkdir(parents=True, exist_ok=True)
    long = a.dir / f"long-{a.samples}.nc"
    if not (a.reuse and long.exists()):
        _tile(_base_run(a.seconds, a.dir), long, a.samples)
    print(
        f"{long.name}: {long.stat().st_size / 1e9:.2f} GB, {a.samples} samples "
        f"({a.samples / 1000 / 60:.0f} min at 1 kHz)"
    )
    with tempfile.TemporaryDirectory(dir=a.dir) as tmp:
        work = Path(tmp) / "results.nc"
        shutil.copyfile(long, work)
        for stage in ["derive", "summary"] + (["figures"] if a.figures else []):
            cmd = [sys.executable, __file__, "--worker", str(work), "--stage", stage]
            r = json.loads(
                subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.splitlines()[
                    -1
                ]
            )
            print(
                f"  {stage:<8} peak RSS {r['peak_MB']:6.0f} MB (imports' peak {r['imports_MB']:4.0f} MB;"
                f" {r['after_imports_MB']:4.0f} MB after them, the stage's own peak"
                f" {r['stage_peak_MB']:4.0f} MB), "
                f"{r['wall_s']:5.0f} s wall"
                + (f"; {r['summary']}, passed {r['passed']}" if "summary" in r else "")
            )


if __name__ == "__main__":
    main()
