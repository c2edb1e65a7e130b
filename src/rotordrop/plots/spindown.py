"""The figure set of a whole spin-down, drawn from a (streamed) results.nc in bounded memory.

A spin-down is minutes to hours of simulated time: its result is read chunk by chunk
(CHUNK_SAMPLES samples at a time, plus the whirl classifier's window on each side) and reduced
to at most N_BINS bins over the run, whatever its length (docs/coastdown.md, "Spin-downs"):

- rotor and inner-ring speeds: the bin means;
- orbit radius relative to the inner ring and the largest Hertz pressure of the ball contacts
  (max_hertz_pressure): the bin maxima (a thinned series would miss the peaks);
- the whirl regime (docs/assessment.md "Whirl regime"): the verdict's `whirl_regime` of every
  sample (classified here with `rotordrop.assess.whirl.classify` where the result lacks it),
  the bin's most frequent regime drawn as a colour band;
- temperatures of the thermal network's nodes (docs/assessment.md §4), which a streamed run
  advances chunk by chunk and writes with the samples: the bin means, in °C.

:func:`spindown_bins` does the reduction (its result is a small Dataset over ``bin``), and
:func:`plot_spindown` draws it. The reduction of a file read in chunks equals that of the
whole result read at once (tests/test_spindown.py).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from ..analysis.orbit import WHIRL_REGIMES
from ..scenario import scenario_of_results
from .figures import DPI, MM_PER_M, RPM_PER_RAD_S, _colour, _new_figure, _title
from .reading import CHUNK_SAMPLES, read_chunks

__all__ = [
    "CHUNK_SAMPLES",
    "N_BINS",
    "read_chunks",
    "spindown_bins",
    "plot_spindown",
    "save_spindown_figure",
]

N_BINS = 2_000  # bins over the whole run: a figure's width in pixels, about
_MEAN = ("rotor_speed", "ring_speed", "temperature")  # temperature: where the run has one
_MAX = ("max_hertz_pressure",)
_NEEDED = (
    "rotor_speed",
    "ring_speed",
    "orbit_rel_x",
    "orbit_rel_y",
    "max_hertz_pressure",
    "contact_radial",
    "slip_speed",
)
_REGIME_COLOURS = ("white", "0.75", "tab:olive", "tab:purple", "tab:red", "tab:brown")


def _regimes(block, scenario, b, clearance):
    from ..assess.whirl import _locked_slip, _window, classify

    tb = (scenario.upper, scenario.lower)[b]
    return classify(
        block["time"],
        block["orbit_rel_x"][:, b],
        block["orbit_rel_y"][:, b],
        block["rotor_speed"],
        block["contact_radial"][:, b],
        block["slip_speed"][:, b],
        clearance,
        _window(scenario),
        _locked_slip(tb),
    )


def spindown_bins(ds: xr.Dataset, bins: int = N_BINS, chunk: int = CHUNK_SAMPLES) -> xr.Dataset:
    """The spin-down's series reduced to at most `bins` bins of whole samples (module
    docstring), reading `chunk` samples at a time. The whirl regime is the dataset's
    `whirl_regime` where it has one (the verdict's), else classified here, which needs the
    scenario (attr scenario_toml); without either it is left out."""
    n = ds.sizes["time"]
    per = max(1, math.ceil(n / bins))
    chunk = max(per, chunk - chunk % per)  # bins never straddle chunks
    stored = "whirl_regime" in ds.variables  # the verdict's: read it, do not classify again
    scenario = None if stored else scenario_of_results(ds.attrs)
    margin = 0
    if scenario is not None:
        from ..assess.whirl import _window

        dt = float(ds["time"][1] - ds["time"][0]) if n > 1 else 1.0  # two samples, not all
        margin = int(math.ceil(_window(scenario) / 2 / dt)) + 2
    names = [v for v in (*_NEEDED, "temperature", "whirl_regime") if v in ds.variables]
    nb = ds.sizes["bearing"]
    out = {
        k: []
        for k in (
            "time",
            "rotor_speed",
            "ring_speed",
            "orbit_radius",
            "max_hertz_pressure",
            "whirl_regime",
            "temperature",
        )
    }
    clearance = ds["radial_clearance"].values
    for start, stop, blk in read_chunks(ds, names, chunk, margin):
        own = slice(blk["offset"], blk["offset"] + stop - start)
        k = np.arange(stop - start) // per  # bin of each own sample, from 0 in this chunk

        def reduce(a, fn, own=own, k=k):
            a = a[own]
            return np.stack([fn(a[k == j], axis=0) for j in range(int(k[-1]) + 1)])

        out["time"].append(reduce(blk["time"], np.mean))
        for name in _MEAN:
            if name in blk:
                out[name].append(reduce(blk[name], np.mean))
        out["orbit_radius"].append(
            reduce(np.hypot(blk["orbit_rel_x"], blk["orbit_rel_y"]), np.nanmax)
        )
        out["max_hertz_pressure"].append(reduce(np.nan_to_num(blk["max_hertz_pressure"]), np.max))
        if stored:
            out["whirl_regime"].append(reduce(blk["whirl_regime"].astype(np.int8), _mode))
        elif scenario is not None:
            codes = np.column_stack([_regimes(blk, scenario, b, clearance[b]) for b in range(nb)])
            out["whirl_regime"].append(reduce(codes, _mode))
    dims = {"time": ("bin",), "rotor_speed": ("bin",), "temperature": ("bin", "bearing", "node")}
    data = {k: (dims.get(k, ("bin", "bearing")), np.concatenate(v)) for k, v in out.items() if v}
    attrs = {"samples_per_bin": per, "scenario_name": ds.attrs.get("scenario_name", "")}
    coords = {"bearing": ds["bearing"].values}
    if "temperature" in data:
        coords["node"] = ds["node"].values
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _mode(a, axis=0):
    """The most frequent regime code per column."""
    counts = np.stack([(a == c).sum(axis=axis) for c in range(len(WHIRL_REGIMES))])
    return counts.argmax(axis=0)


def _plot_temperatures(ax, bins: xr.Dataset, t) -> None:
    from .figures import _NODE_COLOURS, KELVIN_AT_0_DEGC

    temp = bins["temperature"]
    for j, b in enumerate(str(x) for x in bins["bearing"].values):
        for i, node in enumerate(str(x) for x in temp["node"].values):
            values = temp.isel(node=i).sel(bearing=b).values - KELVIN_AT_0_DEGC
            colour = _NODE_COLOURS[i % len(_NODE_COLOURS)]
            label = node.replace("_", " ") if j == 0 else None
            ax.plot(t, values, color=colour, ls=("-", "--")[j % 2], lw=0.8, label=label)
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.45 * (hi - lo))  # room for the legend above the curves' peaks
    ax.set_ylabel("temperature\n[°C]")
    ax.set_title("node temperatures: upper solid, lower dashed", fontsize="small")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper left", fontsize="x-small", ncols=3)


def plot_spindown(bins: xr.Dataset):
    """Speeds (r/min), orbit radius in the ring (mm, bin maxima), the largest ball Hertz
    pressure (GPa, bin maxima), the thermal network's node temperatures (°C, bin means; where
    the run has them) and, per bearing, the whirl regime as a colour band."""
    t = bins["time"].values
    bearings = [str(b) for b in bins["bearing"].values]
    has_regime = "whirl_regime" in bins
    heights = [3, 2, 2] + ([2] if "temperature" in bins else [])
    top = len(heights)
    heights += [0.5] * (len(bearings) if has_regime else 0)
    fig = _new_figure(8.0, 8.5 + 1.5 * (top - 3))
    axes = fig.subplots(len(heights), 1, sharex=True, height_ratios=heights)
    ax_s, ax_r, ax_p = axes[:3]
    if "temperature" in bins:
        _plot_temperatures(axes[3], bins, t)
    ax_s.plot(t, bins["rotor_speed"].values * RPM_PER_RAD_S, color="black", lw=1.0, label="rotor")
    for i, b in enumerate(bearings):
        sel = {"bearing": b}
        ax_s.plot(
            t,
            bins["ring_speed"].sel(sel).values * RPM_PER_RAD_S,
            color=_colour(i),
            lw=0.8,
            label=f"inner ring, {b}",
        )
        ax_r.plot(
            t, bins["orbit_radius"].sel(sel).values * MM_PER_M, color=_colour(i), lw=0.8, label=b
        )
        ax_p.plot(
            t, bins["max_hertz_pressure"].sel(sel).values / 1e9, color=_colour(i), lw=0.8, label=b
        )
    ax_s.set_ylabel("speed [r/min]")
    ax_r.set_ylabel("orbit radius\nin ring [mm]")
    ax_p.set_ylabel("max Hertz\npressure [GPa]")
    for ax in (ax_s, ax_r, ax_p):
        ax.grid(True, lw=0.3)
        ax.legend(loc="upper right", fontsize="small")
    if has_regime:
        from matplotlib.colors import ListedColormap
        from matplotlib.patches import Patch

        cmap = ListedColormap(_REGIME_COLOURS)
        edges = (
            np.concatenate([[t[0]], (t[1:] + t[:-1]) / 2, [t[-1]]])
            if t.size > 1
            else np.array([0, 1.0])
        )
        for ax, b in zip(axes[top:], bearings):
            codes = bins["whirl_regime"].sel(bearing=b).values[None, :]
            ax.pcolormesh(edges, [0, 1], codes, cmap=cmap, vmin=-0.5, vmax=len(WHIRL_REGIMES) - 0.5)
            ax.set_yticks([])
            ax.set_ylabel(b, rotation=0, ha="right", va="center")
        handles = [
            Patch(facecolor=c, edgecolor="k", label=r)
            for c, r in zip(_REGIME_COLOURS, WHIRL_REGIMES)
        ]
        axes[top].set_title("whirl regime (most frequent in each bin)", fontsize="small")
        fig.legend(
            handles=handles, loc="outside lower center", ncols=len(handles), fontsize="x-small"
        )
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(_title(bins, "spin-down"))
    return fig


def save_spindown_figure(ds: xr.Dataset, path: str | Path, *, dpi: int = DPI) -> Path:
    """spindown.png of a result (bounded memory: :func:`spindown_bins`)."""
    path = Path(path)
    plot_spindown(spindown_bins(ds)).savefig(path, dpi=dpi, format="png")
    return path
