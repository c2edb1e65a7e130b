"""Self-contained HTML report of a run directory or a study directory (docs/outputs.md).

A run directory holds `summary.json`, `results.nc` and the run figures (PNG); a study directory
holds `study.nc` and/or `comparison.md` and figures (the paper study: `figures/` and one study
per table in `table2/` …). The pages are jinja2 templates (``report/templates``); markdown is
rendered by markdown-it-py; numbers are shown in engineering units
(:mod:`rotordrop.units_display`); every image is embedded (base64) and plotly.js is inlined
once, so the single `report.html` opens without a network and can be mailed or archived.
Paths in the page are relative to the reported directory.
"""

from __future__ import annotations

import base64
import datetime as _dt
import json
from pathlib import Path

import xarray as xr
from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape
from markdown_it import MarkdownIt

from rotordrop import __version__
from rotordrop.errors import InputError, OutputError
from rotordrop.fsutil import atomic_write_text
from rotordrop.rundir import RunDir

__all__ = ["write_report", "REPORT_FILE", "KNOWN_FIGURES", "render_markdown"]

REPORT_FILE = "report.html"

#: figures the report knows, in page order, with their captions; other PNGs follow by name
KNOWN_FIGURES = {
    "orbit.png": "rotor axis orbit at each bearing plane, with the radial clearance circle",
    "orbit_3d.png": "orbit of the rotor axis at the upper bearing plane against time",
    "forces.png": "axial contact force (upper bearing) and radial contact force of each bearing",
    "hertz_pressure.png": "maximum Hertz pressure over time per bearing and raceway, with the limit",
    "housing_force.png": "force into the housing support, axial (down positive) and radial",
    "axial_displacement.png": "rotor axial displacement with the axial clearance",
    "speeds.png": "rotor and inner-ring speeds",
    "energy.png": "energy audit: each term's change from t = 0, kinetic energy on its own axis, "
    "and the residual",
    "whirl.png": "orbit radius in the inner ring and whirl rate over the spin speed",
    "temperatures.png": "node temperatures of each bearing's thermal network, with the steel limit",
    "fig05_orbits.png": "Fig. 5 analogue: orbits at the upper bearing, non-eccentric and eccentric",
    "fig06_axial_force.png": "Fig. 6 analogue: axial contact force",
    "fig07_radial_force.png": "Fig. 7 analogue: radial contact force",
    "fig08_axial_displacement.png": "Fig. 8 analogue: axial displacement per rotor mass",
    "fig09_displacement.png": "Fig. 9 analogue: maximum axial displacement and depth amplitude",
    "fig10_maxima_table2.png": "Fig. 10 analogue: maxima over rotor mass × eccentric angle",
    "fig11_ecc_vs_nonecc_table2.png": "Fig. 11 analogue: eccentric vs non-eccentric, per mass",
    "fig12_orbits_speed.png": "Fig. 12 analogue: orbits per drop speed",
    "fig13_axial_force_speed.png": "Fig. 13 analogue: axial force per drop speed",
    "fig14_maxima_table3.png": "Fig. 14 analogue: maxima over drop speed × eccentric angle",
    "fig15_ecc_vs_nonecc_table3.png": "Fig. 15 analogue: eccentric vs non-eccentric, per speed",
    "fig16_orbits_clearance.png": "Fig. 16 analogue: orbits per axial clearance, non-eccentric",
    "fig17_orbits_clearance.png": "Fig. 17 analogue: orbits per axial clearance, eccentric",
    "fig18_maxima_table4.png": "Fig. 18 analogue: maxima over axial clearance × eccentric angle",
    "fig19_ecc_vs_nonecc_table4.png": "Fig. 19 analogue: eccentric vs non-eccentric, per clearance",
    "fig23_housing_force.png": "Fig. 23 analogue: force on the outer ring",
}

_ENV = Environment(
    loader=PackageLoader("rotordrop.report", "templates"),
    autoescape=select_autoescape(["j2", "html"]),
    undefined=StrictUndefined,
    trim_blocks=True,
    lstrip_blocks=True,
)
_MARKDOWN = MarkdownIt("commonmark", {"html": False}).enable("table")


def render_markdown(text: str, demote: int = 2) -> str:
    """CommonMark with pipe tables, raw HTML escaped (comparison.md and other notes); headings
    `demote` levels down, under the page's own h1 and h2."""
    tokens = _MARKDOWN.parse(text)
    for token in tokens:
        if token.type in ("heading_open", "heading_close"):
            token.tag = f"h{min(6, int(token.tag[1]) + demote)}"
    return _MARKDOWN.renderer.render(tokens, _MARKDOWN.options, {})


def write_report(directory: str | Path) -> Path:
    """Write `report.html` into a run or study directory and return its path.

    A run directory holds `summary.json` and/or `results.nc` (a killed streamed run leaves only
    its results.nc, marked incomplete: the report summarises it and says so). A commit that a
    kill interrupted is finished first. Raises `InputError` when `directory` is neither a run
    directory nor a study directory (with `study.nc` or `comparison.md`).
    """
    from .pages import run_context, study_context

    directory = Path(directory)
    notes = _recover_run_dir(directory) if directory.is_dir() else []
    if directory.is_dir() and any(
        (directory / f).is_file() for f in ("summary.json", "results.nc")
    ):
        template, context = "run.html.j2", run_context(directory, notes)
    elif directory.is_dir() and (
        (directory / "study.nc").is_file() or (directory / "comparison.md").is_file()
    ):
        template, context = "study.html.j2", study_context(directory)
    else:
        raise InputError(
            "directory",
            str(directory),
            ("" if directory.is_dir() else "no such directory; ")
            + "expected a run directory (summary.json or results.nc) or a study directory "
            "(study.nc or comparison.md)",
        )
    page = render_page(template, directory, context)
    path = directory / REPORT_FILE
    try:
        atomic_write_text(path, page)
    except OSError as exc:
        raise OutputError(
            directory, f"cannot write {REPORT_FILE} ({exc.strerror or exc})"
        ) from None
    return path


def render_page(template: str, directory: Path, context: dict) -> str:
    """The page of `template` with the header every report has (name, date, version)."""
    from .interactive import plotly_js

    now = _dt.datetime.now(_dt.UTC).replace(microsecond=0)
    interactive = context.pop("interactive", False)
    return _ENV.get_template(template).render(
        directory=directory.resolve().name,
        generated=now.strftime("%Y-%m-%d %H:%M UTC"),
        generated_iso=now.isoformat(),
        version=__version__,
        plotly_js=plotly_js() if interactive else None,
        **context,
    )


def _recover_run_dir(directory: Path) -> list[str]:
    """Finish an interrupted commit of a run's files; a note if a run is writing there now."""
    if not any((directory / n).exists() for n in (".rotordrop-commit.json", ".rotordrop-staging")):
        return []
    try:
        RunDir(directory).recover_now()
    except OutputError as exc:
        return [f"an interrupted write of this run's files could not be finished now: {exc}"]
    return []


def figure_items(directory: Path, interactive: dict | None = None) -> list[dict]:
    """Every PNG of the directory (and of its figures/ folder: `rotordrop paper`), the known
    ones first in KNOWN_FIGURES' order; `interactive` maps a file name to its plotly HTML."""
    pngs = {
        p.name: p
        for pattern in ("*.png", "figures/*.png")
        for p in sorted(directory.glob(pattern))
        if p.is_file()
    }
    names = [n for n in KNOWN_FIGURES if n in pngs] + sorted(
        n for n in pngs if n not in KNOWN_FIGURES
    )
    interactive = interactive or {}
    return [
        {
            "name": name,
            "anchor": Path(name).stem,
            "caption": KNOWN_FIGURES.get(name, Path(name).stem.replace("_", " ")),
            "png": base64.b64encode(pngs[name].read_bytes()).decode("ascii"),
            "interactive": interactive.get(name),
        }
        for name in names
    ]


def read_json(path: Path):
    """A JSON file, or {"<name> could not be read": why} (a damaged file must not stop a report)."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return {f"{path.name} could not be read": str(exc)}


def open_dataset(path: Path) -> xr.Dataset:
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()
