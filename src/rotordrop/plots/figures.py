"""Figures of one drop, drawn from a result dataset (see docs/dev/contracts.md).

Every function takes the `xarray.Dataset` of a run and returns a `matplotlib.figure.Figure`
built without pyplot, so nothing is registered in pyplot's global figure manager and figures
are freed with their last reference. Lengths are shown in mm, forces in N, speeds in r/min,
energies in J.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from rotordrop.display import title
from rotordrop.units_display import display_unit

__all__ = [
    "plot_orbits",
    "plot_forces",
    "plot_axial_displacement",
    "plot_speeds",
    "plot_energy",
    "plot_orbit_3d",
    "plot_housing_force",
    "plot_whirl",
    "plot_hertz_pressure",
    "plot_temperatures",
    "save_run_figures",
    "FIGURE_FILES",
    "LONG_RUN_FIGURES",
]

MM_PER_M = 1e3
RPM_PER_RAD_S = 60.0 / (2.0 * np.pi)
DPI = 120
MAX_PLOT_SAMPLES = 20_000  # figures of longer runs are thinned to this many samples
TITLE_WIDTH = 75  # characters per line of a figure's title (about an 8-inch figure's width)

_BEARING_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def _new_figure(width: float = 8.0, height: float = 5.0) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)  # Agg canvas attached explicitly: no pyplot, no backend switching
    return fig


def _title(ds: xr.Dataset, what: str) -> str:
    """`name (its --set overrides): what`, as the run's title names it, wrapped to fit."""
    name = ds.attrs.get("scenario_name")
    text = f"{title(name, ds.attrs.get('overrides'))}: {what}" if name else what
    return "\n".join(textwrap.wrap(text, TITLE_WIDTH))


def _time_axis(ds: xr.Dataset) -> tuple[np.ndarray, str]:
    """Time values and axis label; milliseconds for drops shorter than a second."""
    t = np.asarray(ds["time"].values, dtype=float)
    span = float(np.nanmax(t) - np.nanmin(t)) if t.size else 0.0
    if span < 1.0:
        return t * 1e3, "time [ms]"
    return t, "time [s]"


def _bearings(ds: xr.Dataset) -> list[str]:
    if "bearing" in ds.coords:
        return [str(b) for b in ds["bearing"].values]
    return []


def _at_bearing(ds: xr.Dataset, name: str, bearing: str) -> np.ndarray:
    return np.asarray(ds[name].sel(bearing=bearing).values, dtype=float)


def _upper_bearing(ds: xr.Dataset) -> str:
    bearings = _bearings(ds)
    if "upper" in bearings:
        return "upper"
    if not bearings:
        raise ValueError("dataset has no 'bearing' coordinate")
    return bearings[0]


def _radial_clearance(ds: xr.Dataset, bearing: str) -> float | None:
    if "radial_clearance" not in ds:
        return None
    value = float(ds["radial_clearance"].sel(bearing=bearing).values)
    return value if np.isfinite(value) else None


def _circle(radius: float, n: int = 361) -> tuple[np.ndarray, np.ndarray]:
    phi = np.linspace(0.0, 2.0 * np.pi, n)
    return radius * np.cos(phi), radius * np.sin(phi)


def _colour(i: int) -> str:
    return _BEARING_COLOURS[i % len(_BEARING_COLOURS)]


def plot_orbits(ds: xr.Dataset) -> Figure:
    """Rotor axis orbit at each bearing plane (one panel per bearing), mm, equal aspect.

    The radial clearance circle of each bearing is drawn dashed (label "clearance").
    """
    bearings = _bearings(ds)
    n = max(len(bearings), 1)
    fig = _new_figure(4.6 * n, 4.8)
    axes = fig.subplots(1, n, squeeze=False)[0]
    for i, (ax, bearing) in enumerate(zip(axes, bearings)):
        x = _at_bearing(ds, "orbit_x", bearing) * MM_PER_M
        y = _at_bearing(ds, "orbit_y", bearing) * MM_PER_M
        ax.plot(x, y, color=_colour(i), lw=0.8, label="rotor axis")
        if x.size:
            ax.plot(x[:1], y[:1], "o", color="black", ms=4, label="start")
        clearance = _radial_clearance(ds, bearing)
        if clearance is not None:
            cx, cy = _circle(clearance * MM_PER_M)
            ax.plot(cx, cy, "k--", lw=1.0, label="clearance")
        ax.axhline(0.0, color="0.8", lw=0.5, zorder=0)
        ax.axvline(0.0, color="0.8", lw=0.5, zorder=0)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title(f"{bearing} bearing")
        ax.legend(loc="upper right", fontsize="small")
    fig.suptitle(_title(ds, "rotor orbit at the bearing planes"))
    return fig


def plot_forces(ds: xr.Dataset) -> Figure:
    """Axial contact force of the upper bearing and radial contact force of each bearing, N."""
    t, tlabel = _time_axis(ds)
    upper = _upper_bearing(ds)
    fig = _new_figure(8.0, 6.0)
    ax_axial, ax_radial = fig.subplots(2, 1, sharex=True)
    ax_axial.plot(t, _at_bearing(ds, "axial_force", upper), color="tab:blue", lw=0.8)
    ax_axial.set_ylabel("axial force [N]")
    ax_axial.set_title(f"axial contact force, {upper} bearing")
    for i, bearing in enumerate(_bearings(ds)):
        ax_radial.plot(t, _at_bearing(ds, "radial_force", bearing), color=_colour(i), lw=0.8,
                       label=f"{bearing}")
    ax_radial.set_ylabel("radial force [N]")
    ax_radial.set_xlabel(tlabel)
    ax_radial.set_title("radial contact force")
    ax_radial.legend(loc="upper right", fontsize="small")
    for ax in (ax_axial, ax_radial):
        ax.grid(True, lw=0.3)
    fig.suptitle(_title(ds, "contact forces"))
    return fig


def plot_axial_displacement(ds: xr.Dataset) -> Figure:
    """Rotor axial displacement (z up) in mm with the axial clearance line at −Δa."""
    t, tlabel = _time_axis(ds)
    fig = _new_figure(8.0, 4.5)
    ax = fig.subplots()
    ax.plot(t, np.asarray(ds["rotor_z"].values, dtype=float) * MM_PER_M, color="tab:blue",
            lw=0.9, label="rotor z")
    clearance = ds.attrs.get("axial_clearance_m")
    if clearance is not None and np.isfinite(float(clearance)):
        ax.axhline(-float(clearance) * MM_PER_M, color="black", ls="--", lw=1.0,
                   label=f"axial clearance −Δa = −{float(clearance) * MM_PER_M:.3g} mm")
    ax.set_xlabel(tlabel)
    ax.set_ylabel("axial displacement z [mm]")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper right", fontsize="small")
    fig.suptitle(_title(ds, "rotor axial displacement"))
    return fig


def plot_speeds(ds: xr.Dataset) -> Figure:
    """Rotor spin speed and inner-ring speeds in r/min."""
    t, tlabel = _time_axis(ds)
    fig = _new_figure(8.0, 4.5)
    ax = fig.subplots()
    ax.plot(t, np.asarray(ds["rotor_speed"].values, dtype=float) * RPM_PER_RAD_S, color="black",
            lw=1.0, label="rotor")
    if "ring_speed" in ds:
        for i, bearing in enumerate(_bearings(ds)):
            ax.plot(t, _at_bearing(ds, "ring_speed", bearing) * RPM_PER_RAD_S, color=_colour(i),
                    lw=0.9, label=f"inner ring, {bearing}")
    ax.set_xlabel(tlabel)
    ax.set_ylabel("speed [r/min]")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.suptitle(_title(ds, "rotor and inner-ring speeds"))
    return fig


_ENERGY_TERMS = (
    ("energy_potential", "potential ΔV"),
    ("energy_dissipated", "dissipated"),
    ("work_external", "external work"),
)


def _energy_axis(ax, series, ylabel: str) -> None:
    """Lines of J-valued series on one axis, in J, kJ or MJ by their largest magnitude."""
    largest = max((float(np.nanmax(np.abs(y))) for _, y, _ in series if y.size), default=0.0)
    unit, factor, _ = display_unit("J", largest if np.isfinite(largest) else 0.0)
    for t, y, label in series:
        ax.plot(t, y / factor, lw=0.9, label=label)
    ax.set_ylabel(f"{ylabel} [{unit}]")
    ax.legend(loc="best", fontsize="small")


def plot_energy(ds: xr.Dataset) -> Figure:
    """Energy audit: each term's change from t = 0, in panels of their own scale.

    The kinetic energy (hundreds of kJ at speed) changes by about what friction dissipates;
    its change gets the top panel. Dissipated energy, external work and the potential energy's
    change (m g Δa, well under 1 J) share the middle one only if they are of one order of
    magnitude, else the potential energy moves to its own panel; the residual (orders smaller
    again) closes the figure. Each panel is in J, kJ or MJ by its largest value.
    """
    t, tlabel = _time_axis(ds)

    def change(name):
        y = np.asarray(ds[name].values, dtype=float)
        return y - y[0] if y.size else y

    terms = [(t, change(name), label) for name, label in _ENERGY_TERMS if name in ds]
    scale = {label: float(np.nanmax(np.abs(y))) if y.size else 0.0 for _, y, label in terms}
    big = max(scale.values(), default=0.0)
    apart = {"potential ΔV"} if scale.get("potential ΔV", 0.0) < 0.01 * big else set()
    small = [s for s in terms if s[2] in apart]
    middle = [s for s in terms if s[2] not in apart]
    panels = [([(t, change("energy_kinetic"), "kinetic ΔT")], "ΔT")] if "energy_kinetic" in ds else []
    panels += [(middle, "energy")] if middle else []
    panels += [(small, "ΔV")] if small else []
    if "energy_residual" in ds:
        panels.append(([(t, np.asarray(ds["energy_residual"].values, dtype=float), "residual")], "residual"))
    fig = _new_figure(8.0, 2.2 * max(len(panels), 1) + 0.8)
    axes = np.atleast_1d(fig.subplots(max(len(panels), 1), 1, sharex=True))
    for ax, (series, ylabel) in zip(axes, panels):
        _energy_axis(ax, series, ylabel)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel(tlabel)
    fig.suptitle(_title(ds, "energy audit: change of each term from t = 0"))
    return fig


def plot_orbit_3d(ds: xr.Dataset) -> Figure:
    """Rotor axis at the upper bearing plane in space: x, y (mm) against time.

    The clearance cylinder is outlined by dashed circles at the first and last sample.
    """
    t, tlabel = _time_axis(ds)
    upper = _upper_bearing(ds)
    x = _at_bearing(ds, "orbit_x", upper) * MM_PER_M
    y = _at_bearing(ds, "orbit_y", upper) * MM_PER_M
    fig = _new_figure(7.5, 6.0)
    ax = fig.add_subplot(projection="3d")
    ax.plot(t, x, y, color="tab:blue", lw=0.7, label="rotor axis")
    clearance = _radial_clearance(ds, upper)
    if clearance is not None and t.size:
        cx, cy = _circle(clearance * MM_PER_M)
        for i, tt in enumerate((t[0], t[-1])):
            ax.plot(np.full_like(cx, tt), cx, cy, "k--", lw=0.8,
                    label="clearance" if i == 0 else None)
    ax.set_xlabel(tlabel)
    ax.set_ylabel("x [mm]")
    ax.set_zlabel("y [mm]")
    ax.set_title(f"{upper} bearing plane")
    ax.legend(loc="upper left", fontsize="small")
    fig.suptitle(_title(ds, "rotor orbit in time"))
    return fig


def plot_housing_force(ds: xr.Dataset) -> Figure:
    """Force into the housing support (load-cell reading), axial (down positive) and radial, N."""
    t, tlabel = _time_axis(ds)
    fig = _new_figure(8.0, 6.0)
    ax_axial, ax_radial = fig.subplots(2, 1, sharex=True)
    for i, bearing in enumerate(_bearings(ds)):
        ax_axial.plot(t, _at_bearing(ds, "housing_force_axial", bearing), color=_colour(i),
                      lw=0.8, label=bearing)
        ax_radial.plot(t, _at_bearing(ds, "housing_force_radial", bearing), color=_colour(i),
                       lw=0.8, label=bearing)
    ax_axial.set_ylabel("axial force [N]")
    ax_axial.set_title("axial (positive downward)")
    ax_radial.set_ylabel("radial force [N]")
    ax_radial.set_title("radial")
    ax_radial.set_xlabel(tlabel)
    for ax in (ax_axial, ax_radial):
        ax.grid(True, lw=0.3)
        ax.legend(loc="upper right", fontsize="small")
    fig.suptitle(_title(ds, "force into the housing"))
    return fig


def moving_mean(a: np.ndarray, width: int) -> np.ndarray:
    """`numpy.convolve(a, ones(width) / width, mode="same")` where the window lies inside the
    record, the mean of the samples it holds near the ends (not zeros); a window with a NaN is
    NaN. From cumulative sums: O(n), where the convolution is O(n · width) (the whirl figure's
    windows are 1 % of the run: 30 000 samples for 50 min)."""
    n = a.size
    bad = ~np.isfinite(a)
    total = np.concatenate(([0.0], np.cumsum(np.where(bad, 0.0, a))))
    nans = np.concatenate(([0], np.cumsum(bad)))
    i = np.arange(n)
    hi, lo = np.minimum(n, i + (width - 1) // 2 + 1), np.maximum(0, i - width // 2)
    out = (total[hi] - total[lo]) / (hi - lo)
    out[nans[hi] > nans[lo]] = np.nan
    return out


def _whirl_ratio(ds: xr.Dataset, bearing: str, width: int, keep: slice, chunk: int | None = None) -> np.ndarray:
    """The orbit's turning rate, averaged over `width` samples, over the spin speed, at the
    samples `keep` of the run: computed from every sample (a thinned orbit aliases), one chunk
    at a time with `width` samples of margin on each side (bounded memory for any duration)."""
    from .reading import CHUNK_SAMPLES, read_chunks

    b = _bearings(ds).index(bearing)
    out = []
    for start, stop, blk in read_chunks(ds, ("orbit_rel_x", "orbit_rel_y", "rotor_speed"), chunk or CHUNK_SAMPLES, width + 1):
        x, y, spin = blk["orbit_rel_x"][:, b], blk["orbit_rel_y"][:, b], blk["rotor_speed"]
        rate = np.gradient(np.unwrap(np.arctan2(y, x)), blk["time"])
        ratio = moving_mean(rate, width) / np.where(np.abs(spin) > 1e-9, spin, np.nan)
        first = -(-start // keep.step) * keep.step  # the first kept sample >= start
        own = np.arange(first, stop, keep.step) - start + blk["offset"]
        out.append(ratio[own])
    return np.concatenate(out) if out else np.zeros(0)


def plot_whirl(ds: xr.Dataset) -> Figure:
    """Whirl over time at each bearing plane: the orbit radius relative to the inner ring (mm,
    with the clearance) and the orbit's mean turning rate over windows, as a fraction of the
    spin speed (+ forward, − backward; 0 for bouncing or rubbing without rotation). Long runs
    are drawn at every n-th sample, the rate computed from all of them chunk by chunk."""
    from .reading import stride, thinned, time_span

    n = ds.sizes.get("time", 0)
    fig = _new_figure(8.0, 6.0)
    ax_r, ax_w = fig.subplots(2, 1, sharex=True)
    # windows of ~1 % of the run (at least 5 ms): long enough to average, short enough to follow
    t0, t1 = time_span(ds)
    dt = float(ds["time"][1].values) - t0 if n > 1 else 1.0
    width = max(3, int(max(0.005, 0.01 * (t1 - t0)) / dt)) if n > 1 else 1
    keep = slice(0, None, stride(n, MAX_PLOT_SAMPLES))
    thin = thinned(ds, MAX_PLOT_SAMPLES, ("orbit_rel_x", "orbit_rel_y"))
    t, tlabel = _time_axis(thin)
    for i, bearing in enumerate(_bearings(ds)):
        x = _at_bearing(thin, "orbit_rel_x", bearing)
        y = _at_bearing(thin, "orbit_rel_y", bearing)
        ax_r.plot(t, np.hypot(x, y) * MM_PER_M, color=_colour(i), lw=0.7, label=bearing)
        clearance = _radial_clearance(ds, bearing)
        if clearance is not None:
            ax_r.axhline(clearance * MM_PER_M, color=_colour(i), ls="--", lw=0.8)
        if n > width:
            ax_w.plot(t, _whirl_ratio(ds, bearing, width, keep), color=_colour(i), lw=0.8, label=bearing)
    ax_r.set_ylabel("orbit radius in the ring [mm]")
    ax_r.set_title("orbit radius relative to the inner ring (dashed: radial clearance)")
    ax_r.legend(loc="upper left", fontsize="small")
    ax_w.axhline(0.0, color="k", lw=0.5)
    ax_w.set_ylabel("whirl rate / spin speed")
    ax_w.set_xlabel(tlabel)
    ax_w.set_title("orbit turning rate (window mean), + forward / − backward")
    for ax in (ax_r, ax_w):
        ax.grid(True, lw=0.3)
    fig.suptitle(_title(ds, "whirl"))
    return fig


def plot_hertz_pressure(ds: xr.Dataset) -> Figure:
    """Largest Hertz pressure of each bearing on balls, inner (solid) and outer (dashed)
    raceway, MPa, with the limit line (limits.hertz_pressure, docs/assessment.md §2). A long
    run's figure (`thinned`) keeps each drawn sample's largest pressure of those it stands for."""
    t, tlabel = _time_axis(ds)
    fig = _new_figure(8.0, 4.5)
    ax = fig.subplots()
    limit = None
    for i, bearing in enumerate(_bearings(ds)):
        for race, ls in (("inner", "-"), ("outer", "--")):
            name = f"hertz_pressure_{race}"
            if name not in ds or not np.isfinite(_at_bearing(ds, name, bearing)).any():
                continue
            limit = ds[name].attrs.get("limit", limit)
            ax.plot(t, _at_bearing(ds, name, bearing) * 1e-6, color=_colour(i), ls=ls, lw=0.7, label=f"{bearing}, {race} raceway")
    if limit is not None:
        ax.axhline(float(limit) * 1e-6, color="k", ls=":", lw=1.0, label=f"limit {float(limit) * 1e-6:.0f} MPa")
    if not ax.lines:
        ax.text(0.5, 0.5, "no bearing on balls: no ball contacts", ha="center", transform=ax.transAxes)
    ax.set_ylabel("max Hertz pressure [MPa]")
    ax.set_xlabel(tlabel)
    ax.grid(True, lw=0.3)
    if ax.lines:
        ax.legend(loc="best", fontsize="small")
    fig.suptitle(_title(ds, "largest Hertz pressure of the ball contacts"))
    return fig


KELVIN_AT_0_DEGC = 273.15
_NODE_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")


def plot_temperatures(ds: xr.Dataset) -> Figure:
    """Node temperatures of each bearing's thermal network in °C (docs/assessment.md §4), with
    the steel limit dashed; a note instead of lines for a dataset without temperatures."""
    t, tlabel = _time_axis(ds)
    bearings = _bearings(ds)
    fig = _new_figure(8.0, 3.0 * max(1, len(bearings)))
    axes = np.atleast_1d(fig.subplots(max(1, len(bearings)), 1, sharex=True, squeeze=False)[:, 0])
    if "temperature" not in ds:
        axes[0].text(0.5, 0.5, "no temperatures in this dataset", ha="center", va="center",
                     transform=axes[0].transAxes)
        return fig
    temp = ds["temperature"]
    limit = temp.attrs.get("limit_temperature_steel_K")
    for ax, bearing in zip(axes, bearings):
        lo, hi = np.inf, -np.inf
        for i, node in enumerate(str(n) for n in temp["node"].values):
            values = np.asarray(temp.sel(bearing=bearing, node=node).values, dtype=float) - KELVIN_AT_0_DEGC
            ax.plot(t, values, color=_NODE_COLOURS[i % len(_NODE_COLOURS)], lw=0.9,
                    label=node.replace("_", " "))
            lo, hi = min(lo, np.nanmin(values)), max(hi, np.nanmax(values))
        title = f"{bearing} bearing (lumped nodes, not the contact's flash temperature)"
        if limit is not None:
            limit_c = float(limit) - KELVIN_AT_0_DEGC
            # a limit far above the curves would flatten them: then it is named, not drawn
            if limit_c - hi <= 2.0 * max(hi - lo, 1.0):
                ax.axhline(limit_c, color="k", ls="--", lw=0.8, label="steel limit")
            else:
                title += f"; steel limit {limit_c:.0f} °C off scale"
        ax.set_ylabel("temperature [°C]")
        ax.set_title(title, fontsize="medium")
        ax.grid(True, lw=0.3)
        ax.legend(loc="upper left", fontsize="small", ncol=3)
    axes[-1].set_xlabel(tlabel)
    fig.suptitle(_title(ds, "bearing temperatures"))
    return fig


FIGURE_FILES = {
    "orbit.png": plot_orbits,
    "forces.png": plot_forces,
    "axial_displacement.png": plot_axial_displacement,
    "speeds.png": plot_speeds,
    "energy.png": plot_energy,
    "orbit_3d.png": plot_orbit_3d,
    "housing_force.png": plot_housing_force,
    "whirl.png": plot_whirl,
    "hertz_pressure.png": plot_hertz_pressure,
    "temperatures.png": plot_temperatures,
}

#: these need every sample (a thinned orbit aliases): they read the run chunk by chunk themselves
_FULL = (plot_whirl,)
#: thinned to the largest value each drawn sample stands for, not to every k-th sample
PEAK_SERIES = ("hertz_pressure_inner", "hertz_pressure_outer")


def thin_for_figures(ds: xr.Dataset) -> xr.Dataset:
    """`ds` as the figures draw it: at most MAX_PLOT_SAMPLES samples, in memory, read chunk by
    chunk (plots/reading.py), with the peaks of PEAK_SERIES kept."""
    from .reading import thinned

    return thinned(ds, MAX_PLOT_SAMPLES, peaks=PEAK_SERIES)


def _spindown(ds: xr.Dataset) -> Figure:
    from .spindown import plot_spindown, spindown_bins

    return plot_spindown(spindown_bins(ds))


#: figures of runs that span at least SPINDOWN_FIGURE_MIN_S (a coast-down or spin-down)
LONG_RUN_FIGURES = {"spindown.png": _spindown}
SPINDOWN_FIGURE_MIN_S = 5.0
#: Agg draws a line in pieces of this many segments: its rasteriser's memory grows with the
#: line's length in pixels (a 20 000-sample orbit took 240 MB), a piece's does not. Path
#: simplification goes off with it: together they left gaps in steep lines (the default drop's
#: axial force pulses), and without simplification the pieces draw the same pixels as one path
AGG_PATH_CHUNK = 1000


def draw(plot, ds: xr.Dataset, thin: xr.Dataset | None = None) -> Figure:
    """The figure `plot` of the run `ds`: of its thinned samples (`thin`, made if not given)
    unless the figure reads every sample itself (the whirl rate, the spin-down)."""
    if plot in _FULL or plot in LONG_RUN_FIGURES.values():
        return plot(ds)
    return plot(thin_for_figures(ds) if thin is None else thin)


def save_run_figures(ds: xr.Dataset, outdir: str | Path, *, dpi: int = DPI) -> list[Path]:
    """Write the run figures as PNG files into `outdir` (created if needed); return their paths.

    A long run (a coast-down) is thinned to at most MAX_PLOT_SAMPLES samples for the figures,
    read chunk by chunk: denser lines add nothing on a page and cost memory; the whirl rate and
    the spin-down figure (runs of SPINDOWN_FIGURE_MIN_S or more) read every sample, chunk by
    chunk. Each figure is freed before the next is drawn, so memory does not grow with the
    run's length."""
    import gc

    import matplotlib

    from .reading import time_span

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t0, t1 = time_span(ds)
    long_run = ds.sizes.get("time", 0) > 1 and t1 - t0 >= SPINDOWN_FIGURE_MIN_S
    plots = FIGURE_FILES | (LONG_RUN_FIGURES if long_run else {})
    thin = thin_for_figures(ds)
    written = []
    with matplotlib.rc_context({"agg.path.chunksize": AGG_PATH_CHUNK, "path.simplify": False}):
        for filename, plot in plots.items():
            fig = draw(plot, ds, thin)
            path = outdir / filename
            fig.savefig(path, dpi=dpi, format="png")
            written.append(path)
            del fig
            gc.collect()  # a Figure is a web of cycles: without this, each one's memory stays
    return written
