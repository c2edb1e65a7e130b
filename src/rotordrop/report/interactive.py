"""Interactive (plotly) figures of the HTML report: where zooming helps (orbits, force
histories) and the key metrics of a study over its swept axes.

Each function returns an HTML fragment without plotly.js; the page embeds plotly.js once
(:func:`plotly_js`), so a report opens without a network. Long histories are decimated to at
most ``MAX_POINTS`` points per line: orbits by stride, force histories by keeping each
bucket's minimum and maximum, so no peak is lost.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio
from plotly.offline import get_plotlyjs
from plotly.subplots import make_subplots

from rotordrop.units_display import display_unit, pretty_unit

__all__ = ["plotly_js", "orbit_figure", "forces_figure", "metric_figure", "envelope_indices"]

MAX_POINTS = 4000
_CONFIG = {"displaylogo": False, "responsive": True, "scrollZoom": False}
_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")


def plotly_js() -> str:
    """plotly.js, to inline once per page."""
    return get_plotlyjs()


def _html(fig: go.Figure, div_id: str) -> str:
    fig.update_layout(template="plotly_white", margin={"l": 60, "r": 20, "t": 90, "b": 50})
    return pio.to_html(fig, full_html=False, include_plotlyjs=False, config=_CONFIG, div_id=div_id)


def envelope_indices(y: np.ndarray, n_max: int = MAX_POINTS) -> np.ndarray:
    """Indices of at most ~n_max samples that keep each bucket's min and max (and the ends)."""
    n = y.size
    if n <= n_max:
        return np.arange(n)
    width = -(-n // max(1, n_max // 2))
    starts = np.arange(0, n, width)
    lo = np.minimum.reduceat(np.nan_to_num(y, nan=np.inf), starts)
    hi = np.maximum.reduceat(np.nan_to_num(y, nan=-np.inf), starts)
    keep = [0, n - 1]
    for s, a, b in zip(starts, lo, hi):
        block = y[s : s + width]
        keep += [s + int(np.argmax(block == a)), s + int(np.argmax(block == b))]
    return np.unique(np.asarray(keep))


def _time(ds) -> tuple[np.ndarray, str, float]:
    t = np.asarray(ds["time"].values, dtype=float)
    span = float(t[-1] - t[0]) if t.size else 0.0
    return (t * 1e3, "time [ms]", 1e3) if span < 1.0 else (t, "time [s]", 1.0)


def _bearings(ds) -> list[str]:
    return [str(b) for b in ds["bearing"].values] if "bearing" in ds.coords else []


def orbit_figure(ds, div_id: str = "plotly-orbit") -> str:
    """Rotor axis orbit at each bearing plane (mm, equal aspect) with the clearance circle."""
    bearings = _bearings(ds)
    fig = make_subplots(
        rows=1, cols=len(bearings), subplot_titles=[f"{b} bearing" for b in bearings]
    )
    phi = np.linspace(0.0, 2.0 * np.pi, 181)
    for i, b in enumerate(bearings, start=1):
        x = np.asarray(ds["orbit_x"].sel(bearing=b).values, dtype=float) * 1e3
        y = np.asarray(ds["orbit_y"].sel(bearing=b).values, dtype=float) * 1e3
        step = max(1, -(-x.size // MAX_POINTS))
        colour = _COLOURS[(i - 1) % len(_COLOURS)]
        fig.add_trace(
            go.Scatter(
                x=x[::step],
                y=y[::step],
                mode="lines",
                name=f"rotor axis, {b}",
                line={"width": 1, "color": colour},
            ),
            row=1,
            col=i,
        )
        if "radial_clearance" in ds:
            c = float(ds["radial_clearance"].sel(bearing=b)) * 1e3
            fig.add_trace(
                go.Scatter(
                    x=c * np.cos(phi),
                    y=c * np.sin(phi),
                    mode="lines",
                    name=f"clearance, {b}",
                    line={"dash": "dash", "color": "black", "width": 1},
                ),
                row=1,
                col=i,
            )
        axis = "" if i == 1 else str(i)
        fig.update_yaxes(scaleanchor=f"x{axis}", scaleratio=1, title_text="y [mm]", row=1, col=i)
        fig.update_xaxes(title_text="x [mm]", row=1, col=i)
    fig.update_layout(title="rotor orbit at the bearing planes (zoom: drag a box)", height=500)
    return _html(fig, div_id)


def forces_figure(ds, div_id: str = "plotly-forces") -> str:
    """Axial contact force (upper bearing) and radial contact force of each bearing."""
    t, tlabel, _ = _time(ds)
    bearings = _bearings(ds)
    upper = "upper" if "upper" in bearings else bearings[0]
    fig = make_subplots(
        rows=2,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.08,
        subplot_titles=(f"axial contact force, {upper} bearing", "radial contact force"),
    )
    series = [(1, f"axial, {upper}", ds["axial_force"].sel(bearing=upper), _COLOURS[0])]
    series += [
        (2, f"radial, {b}", ds["radial_force"].sel(bearing=b), _COLOURS[i % 4])
        for i, b in enumerate(bearings)
    ]
    for row, name, da, colour in series:
        y = np.asarray(da.values, dtype=float)
        keep = envelope_indices(y)
        fig.add_trace(
            go.Scattergl(
                x=t[keep], y=y[keep], mode="lines", name=name, line={"width": 1, "color": colour}
            ),
            row=row,
            col=1,
        )
    fig.update_yaxes(title_text="force [N]")
    fig.update_xaxes(title_text=tlabel, row=2, col=1)
    fig.update_layout(title="contact forces (zoom: drag a box; double-click resets)", height=560)
    return _html(fig, div_id)


def metric_figure(da, axes: list[str], label: str, unit: str, div_id: str) -> str:
    """One study metric over the swept axes: a line over one axis, a heat map over two (the
    first on x); further axes are held at their first value (the caller says so)."""
    values = np.asarray(da.values, dtype=float)
    finite = values[np.isfinite(values)]
    shown, factor, offset = display_unit(
        unit, float(np.max(np.abs(finite))) if finite.size else 0.0
    )
    z = values / factor - offset
    title = f"{label} [{shown}]" if shown else label
    x = [tick(v) for v in da[axes[0]].values]
    if len(axes) == 1:
        fig = go.Figure(go.Scatter(x=x, y=z, mode="lines+markers", name=label))
        fig.update_layout(xaxis_title=axis_title(da, axes[0]), yaxis_title=title)
    else:
        y = [tick(v) for v in da[axes[1]].values]
        lo, hi = robust_limits(z)
        fig = go.Figure(
            go.Heatmap(
                x=x,
                y=y,
                z=z.T,
                zmin=lo,
                zmax=hi,
                colorscale="Viridis",
                colorbar={"title": {"text": shown}},
                texttemplate="%{z:.4~g}",  # 4 significant digits as the tables: 2343, not 2.34e+3
                hovertemplate=f"{axes[0]} %{{x}}<br>{axes[1]} %{{y}}<br>{label} %{{z:.4g}} {shown}<extra></extra>",
            )
        )
        fig.update_layout(
            xaxis_title=axis_title(da, axes[0]),
            yaxis_title=axis_title(da, axes[1]),
            xaxis_type="category",
            yaxis_type="category",
        )
    fig.update_layout(title=title, height=360)
    return _html(fig, div_id)


def robust_limits(z: np.ndarray) -> tuple[float | None, float | None]:
    """Colour limits that one outlier cannot saturate (studies.figures.robust_limits)."""
    from rotordrop.studies.figures import robust_limits as limits

    lo, hi, _ = limits(z)
    return lo, hi


def axis_title(da, axis: str) -> str:
    """'drop.speed [r/min]': a swept axis with its unit."""
    unit = da[axis].attrs.get("units")
    return f"{axis} [{pretty_unit(unit)}]" if unit else axis


def tick(v) -> str:
    """A swept value as a tick label."""
    try:
        return f"{float(v):g}"
    except (TypeError, ValueError):
        return str(v)
