"""Figures of the seed paper's study, drawn from a `run_paper` output directory.

Analogues of the seed's Figs 5-19 and 23: orbits (radial plane and in space) with and without
eccentricity, axial and radial force histories, axial displacement per mass, maxima over the
table parameter × eccentric angle (heatmaps), eccentric vs non-eccentric maxima, and the
outer-ring (housing) force. Each figure is skipped, with a note in ``figures/README.md``, when
the cases it needs are missing (e.g. in a quick run). Built without pyplot.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator

from .storage import MANIFEST_FILE, read_records

__all__ = ["paper_figures", "case_dataset", "design_map", "DESIGN_MAP"]

MM = 1e3
DPI = 120
ANGLE = "eccentric.angle"
ECC = 0.05
_AXIS = {"table2": ("rotor.mass", "rotor mass", "kg"),
         "table3": ("drop.speed", "drop speed", "r/min"),
         "table4": ("upper.clearance.axial", "axial clearance", "mm")}


DESIGN_MAP = "design_map.png"


def _numeric_dims(ds) -> list[str]:
    return [d for d in ds.dims if d in ds.coords and np.issubdtype(ds[d].dtype, np.number)]


def design_map(ds, path, x: str | None = None, y: str | None = None) -> Path | None:
    """The governing margin (docs/assessment.md §3.4) of a grid study's dataset over two swept
    parameters (default: its first two numeric axes), failed verdicts marked with a cross,
    cases that did not run left blank. Other axes are reduced to their worst (smallest)
    margin. None when the study has no two numeric axes or no margins."""
    margin = "assessment.margin"
    dims = _numeric_dims(ds)
    if margin not in ds or len(dims) < 2:
        return None
    x, y = x or dims[0], y or dims[1]
    m = ds[margin]
    m = m.min(dim=[d for d in m.dims if d not in (x, y)], skipna=True).transpose(y, x)
    xs, ys = np.asarray(ds[x].values, float), np.asarray(ds[y].values, float)
    fig = Figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot()
    values = np.asarray(m.values, float)
    lim = max(float(np.nanmax(np.abs(values))) if np.isfinite(values).any() else 1.0, 1e-9)
    mesh = ax.pcolormesh(xs, ys, values, cmap="RdYlGn", vmin=-lim, vmax=lim, shading="nearest")
    fig.colorbar(mesh, ax=ax, label="governing margin (≥ 0 passes)")
    yy, xx = np.nonzero(values < 0)
    ax.plot(xs[xx], ys[yy], "kx", ms=9, mew=1.5, ls="none", label="FAIL")
    if xx.size:
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(f"{x} [{ds[x].attrs.get('units', '')}]")
    ax.set_ylabel(f"{y} [{ds[y].attrs.get('units', '')}]")
    ax.set_title(f"{ds.attrs.get('study_name', 'study')}: design map", fontsize=10)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return _save(fig, Path(path))


def _manifest(table_dir: Path) -> dict | None:
    p = table_dir / MANIFEST_FILE
    return json.loads(p.read_text(encoding="utf-8")) if p.exists() else None


def _cases_with_files(table_dir: Path) -> list[tuple[dict, Path]]:
    """(coords, case_dir) of every kept case that has a results.nc."""
    man = _manifest(table_dir)
    if man is None:
        return []
    recs = read_records(table_dir / "cases.jsonl")
    out = []
    for c in man["cases"]:
        r = recs.get(c["index"])
        if not r or not r.get("case_dir"):
            continue
        d = table_dir / r["case_dir"]
        if (d / "results.nc").exists():
            coords = {a["name"]: a["coords"][j] for a, j in zip(man["axes"], c["position"])}
            out.append((coords, d))
    return out


def case_dataset(table_dir, **where):
    """The results.nc of the kept case at `where` (axis name with '.' as '__' → value)."""
    import xarray as xr

    want = {k.replace("__", "."): v for k, v in where.items()}
    for coords, d in _cases_with_files(Path(table_dir)):
        if all(np.isclose(float(coords.get(k, np.nan)), v) for k, v in want.items()):
            with xr.open_dataset(d / "results.nc", engine="h5netcdf") as ds:
                return ds.load()
    return None


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    return path


def _bearing(ds, name, bearing="upper"):
    v = ds[name]
    if "bearing" in v.dims:
        v = v.sel(bearing=bearing)
    return np.asarray(v.values, float)


def _t_ms(ds):
    return np.asarray(ds["time"].values, float) * 1e3


def _orbit_panels(pairs, title, path, space=False):
    """pairs: [(label, ds)] drawn side by side (at most 3 a row), radial plane (and in space).

    The panels share their limits, so only the outer ones carry tick labels and axis labels,
    and nothing overlaps (constrained layout, at most 5 ticks an axis)."""
    pairs = [(lab, ds) for lab, ds in pairs if ds is not None and "orbit_x" in ds]
    if not pairs:
        return None
    n = len(pairs)
    cols = n if space or n <= 3 else (2 if n == 4 else 3)
    rows = 2 if space else -(-n // cols)
    fig = Figure(figsize=(4.0 * cols + 0.4, 4.0 * rows), layout="constrained")
    orbits = [(_bearing(ds, "orbit_x") * MM, _bearing(ds, "orbit_y") * MM) for _, ds in pairs]
    reach = max(float(np.nanmax(np.abs(np.concatenate([x, y])))) for x, y in orbits)
    reach = max([reach] + [_clearance_mm(ds) or 0.0 for _, ds in pairs]) * 1.08
    first = None
    for k, ((lab, ds), (x, y)) in enumerate(zip(pairs, orbits)):
        ax = fig.add_subplot(rows, cols, k + 1, sharex=first, sharey=first)
        first = first or ax
        ax.plot(x, y, lw=0.5)
        c = _clearance_mm(ds)
        if c is not None:
            th = np.linspace(0, 2 * np.pi, 361)
            ax.plot(c * np.cos(th), c * np.sin(th), "k--", lw=0.8, label="radial clearance")
        ax.set_xlim(-reach, reach)
        ax.set_ylim(-reach, reach)
        ax.set_aspect("equal")
        ax.xaxis.set_major_locator(MaxNLocator(5, symmetric=True, prune="both"))
        ax.yaxis.set_major_locator(MaxNLocator(5, symmetric=True, prune="both"))
        row, col = divmod(k, cols)
        if space or row == rows - 1 or k + cols >= n:
            ax.set_xlabel("x [mm]")
        else:
            ax.tick_params(labelbottom=False)
        if col == 0:
            ax.set_ylabel("y [mm]")
        else:
            ax.tick_params(labelleft=False)
        ax.set_title(lab, fontsize=9)
        if space and "rotor_z" in ds:
            ax3 = fig.add_subplot(rows, cols, cols + k + 1, projection="3d")
            ax3.plot(x, y, np.asarray(ds["rotor_z"].values, float) * MM, lw=0.4)
            ax3.set_box_aspect(None, zoom=0.85)  # room for the z label inside the figure
            for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
                axis.set_major_locator(MaxNLocator(3))
            ax3.tick_params(labelsize=7, pad=1)
            ax3.set_xlabel("x [mm]", labelpad=2, fontsize=8)
            ax3.set_ylabel("y [mm]", labelpad=2, fontsize=8)
            ax3.set_zlabel("z [mm]", labelpad=4, fontsize=8)
            ax3.set_title(lab + " (in space)", fontsize=9)
    if any(_clearance_mm(ds) is not None for _, ds in pairs):
        first.legend(loc="upper right", fontsize=7)
    fig.suptitle(title)
    return _save(fig, path)


def _clearance_mm(ds):
    if "radial_clearance" not in ds:
        return None
    c = ds["radial_clearance"]
    return float(c.sel(bearing="upper") if "bearing" in c.dims else c) * MM


def _histories(series, ylabel, title, path, panels=None):
    """series: [(panel, label, ds, variable, scale)] time histories."""
    series = [s for s in series if s[2] is not None and s[3] in s[2]]
    if not series:
        return None
    names = panels or sorted({s[0] for s in series})
    fig = Figure(figsize=(7.5, 3.2 * len(names)))
    axes = {p: fig.add_subplot(len(names), 1, i + 1) for i, p in enumerate(names)}
    for panel, label, ds, var, scale in series:
        y = _bearing(ds, var) if var != "rotor_z" else np.asarray(ds[var].values, float)
        axes[panel].plot(_t_ms(ds), y * scale, lw=0.7, label=label)
    for p, ax in axes.items():
        ax.set_title(p, fontsize=9)
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7, loc="best")
    list(axes.values())[-1].set_xlabel("time after the drop [ms]")
    fig.suptitle(title)
    return _save(fig, path)


def _heatmaps(ds, table, path, title):
    """Maxima over the table's axis × the eccentric angle. The colour limits are robust
    (robust_limits: one outlying cell does not flatten the rest); cells beyond them are drawn
    in the end colour, outlined and marked ▲/▼, and the colour bar is extended."""
    axis, label, unit = _AXIS[table]
    vars_ = [("paper.peak_axial_force_N", "max axial force [N]"),
             ("paper.peak_radial_force_upper_N", "max radial force [N]")]
    vars_ = [(v, lab) for v, lab in vars_ if v in ds]
    if not vars_ or axis not in ds.dims or ANGLE not in ds.dims:
        return None
    fig = Figure(figsize=(6.0 * len(vars_), 4.4), layout="constrained")
    notes = []
    for k, (v, lab) in enumerate(vars_):
        ax = fig.add_subplot(1, len(vars_), k + 1)
        z = ds[v].transpose(axis, ANGLE).values
        lo, hi, outliers = robust_limits(z)
        im = ax.imshow(z.T, origin="lower", aspect="auto", cmap="viridis", vmin=lo, vmax=hi)
        ax.set_xticks(range(ds.sizes[axis]), [f"{x:g}" for x in ds[axis].values])
        ax.set_yticks(range(ds.sizes[ANGLE]), [f"{x:g}" for x in ds[ANGLE].values])
        ax.set_xlabel(f"{label} [{unit}]")
        ax.set_ylabel("eccentric angle [deg]")
        ax.set_title(lab, fontsize=9)
        for i in range(z.shape[0]):
            for j in range(z.shape[1]):
                if not np.isfinite(z[i, j]):
                    continue
                shade = im.norm(z[i, j])
                colour = "black" if np.clip(shade, 0, 1) > 0.6 else "white"
                text = f"{z[i, j]:.0f}"
                if outliers[i, j]:
                    text += " ▲" if z[i, j] > hi else " ▼"
                    ax.add_patch(Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False, ec="red", lw=1.5))
                ax.text(i, j, text, ha="center", va="center", fontsize=6, color=colour,
                        fontweight="bold" if outliers[i, j] else "normal")
        extend = {(False, False): "neither", (True, False): "min", (False, True): "max", (True, True): "both"}[
            (bool((outliers & (z < lo)).any()), bool((outliers & (z > hi)).any()))]
        fig.colorbar(im, ax=ax, shrink=0.8, extend=extend)
        if outliers.any():
            notes.append(f"{lab.split(' [')[0]}: {int(outliers.sum())} outside the colour range")
    if notes:
        fig.supxlabel("outlined ▲/▼: beyond the colour range (2nd to 98th percentile of the cells); "
                      + "; ".join(notes), fontsize=7)
    fig.suptitle(title)
    return _save(fig, path)


def _ecc_vs_nonecc(ds, table, path, title, variables=None):
    axis, label, unit = _AXIS[table]
    variables = variables or [("paper.peak_axial_force_N", "max axial force [N]", 1.0),
                              ("paper.peak_radial_force_upper_N", "max radial force [N]", 1.0)]
    variables = [v for v in variables if v[0] in ds]
    if not variables or ANGLE not in ds.dims:
        return None
    angles = np.asarray(ds[ANGLE].values, float)
    i0 = np.flatnonzero(np.isclose(angles, 0.0))
    i5 = np.flatnonzero(np.isclose(angles, ECC))
    if not i0.size or not i5.size:
        return None
    x = np.asarray(ds[axis].values, float)
    fig = Figure(figsize=(5.5 * len(variables), 3.8))
    for k, (v, lab, scale) in enumerate(variables):
        ax = fig.add_subplot(1, len(variables), k + 1)
        ax.plot(x, ds[v].isel({ANGLE: i0[0]}).values * scale, "o-", label="non-eccentric")
        ax.plot(x, ds[v].isel({ANGLE: i5[0]}).values * scale, "s-", label="eccentric 0.05°")
        ax.set_xlabel(f"{label} [{unit}]")
        ax.set_ylabel(lab)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)


_HELD = {"rotor.mass": "m", "drop.speed": "", "upper.clearance.axial": "Δa"}


def _conditions(ds) -> str:
    """' (Δa = 0.25 mm, 20 000 r/min)': what a table holds fixed (its study_set attr)."""
    try:
        fixed = json.loads(ds.attrs.get("study_set", "{}"))
    except ValueError:
        return ""
    parts = []
    for path, name in _HELD.items():
        if path in fixed:
            value = str(fixed[path]).replace("rpm", "r/min")
            parts.append(f"{name} = {value}" if name else value)
    return f" ({', '.join(parts)})" if parts else ""


def paper_figures(out_dir) -> list[Path]:
    """Draw every figure whose cases exist; returns the files written."""
    import xarray as xr

    out = Path(out_dir)
    fdir = out / "figures"
    fdir.mkdir(parents=True, exist_ok=True)
    studies = {}
    for t in _AXIS:
        p = out / t / "study.nc"
        if p.exists():
            with xr.open_dataset(p, engine="h5netcdf") as ds:
                studies[t] = ds.load()
    t2, t3, t4 = (out / t for t in ("table2", "table3", "table4"))
    made, skipped = [], []

    def add(name, path):
        (made if path is not None else skipped).append(path or name)

    b0 = case_dataset(t3, drop__speed=20000.0, eccentric__angle=0.0)
    b5 = case_dataset(t3, drop__speed=20000.0, eccentric__angle=ECC)
    base = "45 kg, 20000 r/min, 0.2 mm"
    add("fig05_orbits", _orbit_panels([("non-eccentric", b0), ("eccentric 0.05°", b5)],
                                      f"Fig. 5 analogue: rotor axis at the upper bearing ({base})",
                                      fdir / "fig05_orbits.png", space=True))
    add("fig06_axial_force", _histories([("upper bearing", "non-eccentric", b0, "axial_force", 1.0),
                                         ("upper bearing", "eccentric 0.05°", b5, "axial_force", 1.0)],
                                        "axial force [N]", f"Fig. 6 analogue: axial contact force ({base})",
                                        fdir / "fig06_axial_force.png"))
    add("fig07_radial_force", _histories([("(a) non-eccentric", "upper", b0, "radial_force", 1.0),
                                          ("(b) eccentric 0.05°", "upper", b5, "radial_force", 1.0)],
                                         "radial force [N]", f"Fig. 7 analogue: radial contact force ({base})",
                                         fdir / "fig07_radial_force.png",
                                         panels=["(a) non-eccentric", "(b) eccentric 0.05°"]))
    # Table 2: axial displacement per mass
    series = []
    for coords, d in _cases_with_files(t2):
        with xr.open_dataset(d / "results.nc", engine="h5netcdf") as ds:
            ds = ds.load()
        a = coords.get(ANGLE)
        panel = "(a) non-eccentric" if np.isclose(a, 0) else "(b) eccentric 0.05°" if np.isclose(a, ECC) else None
        if panel:
            series.append((panel, f"{coords['rotor.mass']:g} kg", ds, "rotor_z", MM))
    add("fig08_axial_displacement", _histories(series, "axial displacement [mm]",
                                               "Fig. 8 analogue: axial displacement per rotor mass (Δa 0.25 mm, 20000 r/min)",
                                               fdir / "fig08_axial_displacement.png",
                                               panels=["(a) non-eccentric", "(b) eccentric 0.05°"]))
    if "table2" in studies:
        add("fig09_displacement", _ecc_vs_nonecc(studies["table2"], "table2", fdir / "fig09_displacement.png",
                                                 "Fig. 9 analogue: (a) max axial displacement, (b) depth amplitude 0.2-0.5 s",
                                                 [("paper.max_axial_displacement_m", "max axial displacement [mm]", MM),
                                                  ("paper.axial_depth_amplitude_m", "depth amplitude 0.2-0.5 s [mm]", MM)]))
    for table, fig_hm, fig_cmp in (("table2", 10, 11), ("table3", 14, 15), ("table4", 18, 19)):
        if table not in studies:
            skipped += [f"fig{fig_hm}", f"fig{fig_cmp}"]
            continue
        held = _conditions(studies[table])
        add(f"fig{fig_hm}_maxima", _heatmaps(studies[table], table, fdir / f"fig{fig_hm}_maxima_{table}.png",
                                             f"Fig. {fig_hm} analogue: maxima over {_AXIS[table][1]} × eccentric angle{held}"))
        add(f"fig{fig_cmp}_ecc_vs_nonecc", _ecc_vs_nonecc(studies[table], table, fdir / f"fig{fig_cmp}_ecc_vs_nonecc_{table}.png",
                                                         f"Fig. {fig_cmp} analogue: eccentric 0.05° vs non-eccentric maxima{held}"))
    # Table 3: orbits at the lowest and highest speed, axial force histories per speed
    speeds = sorted({c["drop.speed"] for c, _ in _cases_with_files(t3)})
    if speeds:
        lo, hi = speeds[0], speeds[-1]
        add("fig12_orbits_speed", _orbit_panels(
            [(f"{lo:g} r/min non-eccentric", case_dataset(t3, drop__speed=lo, eccentric__angle=0.0)),
             (f"{hi:g} r/min non-eccentric", case_dataset(t3, drop__speed=hi, eccentric__angle=0.0)),
             (f"{lo:g} r/min eccentric 0.05°", case_dataset(t3, drop__speed=lo, eccentric__angle=ECC)),
             (f"{hi:g} r/min eccentric 0.05°", case_dataset(t3, drop__speed=hi, eccentric__angle=ECC))],
            "Fig. 12 analogue: orbits at the upper bearing per speed", fdir / "fig12_orbits_speed.png"))
        series = []
        for s in speeds:
            series.append(("(a) non-eccentric", f"{s:g} r/min", case_dataset(t3, drop__speed=s, eccentric__angle=0.0), "axial_force", 1.0))
            series.append(("(b) eccentric 0.05°", f"{s:g} r/min", case_dataset(t3, drop__speed=s, eccentric__angle=ECC), "axial_force", 1.0))
        add("fig13_axial_force_speed", _histories(series, "axial force [N]", "Fig. 13 analogue: axial force per speed",
                                                  fdir / "fig13_axial_force_speed.png",
                                                  panels=["(a) non-eccentric", "(b) eccentric 0.05°"]))
    # Table 4: orbits per clearance
    clear = sorted({c["upper.clearance.axial"] for c, _ in _cases_with_files(t4)})
    for fig, angle, tag in ((16, 0.0, "non-eccentric"), (17, ECC, "eccentric 0.05°")):
        add(f"fig{fig}_orbits_clearance", _orbit_panels(
            [(f"Δa {c:g} mm", case_dataset(t4, upper__clearance__axial=c, eccentric__angle=angle)) for c in clear],
            f"Fig. {fig} analogue: orbits per axial clearance ({tag})", fdir / f"fig{fig}_orbits_clearance.png"))
    # Fig. 23: outer-ring force
    add("fig23_housing_force", _histories([("upper bearing outer ring", "non-eccentric", b0, "housing_force_axial", 1.0),
                                           ("upper bearing outer ring", "eccentric 0.05°", b5, "housing_force_axial", 1.0)],
                                          "housing axial force [N]", f"Fig. 23 analogue: force on the outer ring ({base})",
                                          fdir / "fig23_housing_force.png"))
    note = ["# Figures of the paper study", "", "Written:", ""] + [f"- {p.name}" for p in made]
    if skipped:
        note += ["", "Skipped (cases or variables missing):", ""] + [f"- {s}" for s in skipped]
    (fdir / "README.md").write_text("\n".join(note) + "\n", encoding="utf-8")
    return made


def robust_limits(z, q: float = 2.0, keep: float = 0.9):
    """Colour limits of a heat map that one outlying cell cannot saturate, and the mask of the
    cells beyond them (drawn in the end colour, outlined and annotated).

    The limits are the q-th and (100 − q)-th percentiles of the finite cells (q = 2, as
    xarray's ``robust=True``), used only when they cut more than 1 − `keep` of the data's
    range; otherwise the extremes take no more than 10 % of the scale and the limits stay the
    data's own range, with no cell marked."""
    z = np.asarray(z, float)
    finite = z[np.isfinite(z)]
    if not finite.size:
        return None, None, np.zeros(z.shape, bool)
    full_lo, full_hi = float(finite.min()), float(finite.max())
    lo, hi = (float(v) for v in np.percentile(finite, [q, 100.0 - q]))
    if full_hi <= full_lo or hi - lo >= keep * (full_hi - full_lo):
        return full_lo, full_hi, np.zeros(z.shape, bool)
    with np.errstate(invalid="ignore"):
        outliers = np.isfinite(z) & ((z < lo) | (z > hi))
    return lo, hi, outliers
