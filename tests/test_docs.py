"""The docs stand on their own: what ships cites sections of docs/, and each citation resolves.

Two guards. (1) No file a user gets names the project's internal specification files (the
shared physics, data and design notes), which are not shipped. (2) Every citation of the form
`docs/<file>.md §N` (in docs/ also the relative `<file>.md §N` and `[<file>.md](<file>.md) §N`)
names a file that exists and a numbered heading N in it (`## 4. …`, `### 4.2 …`).
"""

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rotordrop.cli import app
from rotordrop.scenario import list_presets

ROOT = Path(__file__).resolve().parents[1]
SELF = Path(__file__).resolve().relative_to(ROOT)

# where users look: the package (code, presets, catalogue), the docs, the examples, the README;
# the tests and benchmarks cite the docs too
SCANNED = ("src", "docs", "examples", "benchmarks", "tests", "README.md")
TEXT_SUFFIXES = {".py", ".md", ".toml", ".txt", ".json", ".cfg", ".ini", ".yaml", ".yml", ".html"}

# Files exempt from both checks (none: keep it that way)
PENDING_REWRITE: set[str] = set()

INTERNAL_NOTES = re.compile(r"\b(?:PHYSICS|DATA|DESIGN)\.md\b")
_NUM = r"\d+(?:\.\d+)*"
# a path, an optional markdown link target, then § with one number, a range or a list
CITATION = re.compile(
    r"(?P<path>[\w./-]+)\.md(?:\]\([^)\s]*\))?\)?\s*§\s*"
    rf"(?P<nums>{_NUM}(?:\s*(?:[–-]|,|and)\s*§?\s*{_NUM})*)"
)
HEADING = re.compile(rf"^#{{1,6}}\s+({_NUM})\.?\s")


def _skipped(rel: Path) -> bool:
    generated = any(part == "__pycache__" or part.endswith(".egg-info") for part in rel.parts)
    # this file holds deliberately broken examples; PENDING_REWRITE files are checked once emptied
    return generated or rel.as_posix() in PENDING_REWRITE or rel == SELF


def _text_files():
    for name in SCANNED:
        top = ROOT / name
        paths = [top] if top.is_file() else sorted(top.rglob("*"))
        for p in paths:
            if p.is_file() and p.suffix in TEXT_SUFFIXES and not _skipped(p.relative_to(ROOT)):
                yield p


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def _headings(md: Path) -> set[str]:
    """Section numbers of the markdown headings of `md`, fenced code blocks left out."""
    numbers, fenced = set(), False
    for line in md.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced and (m := HEADING.match(line)):
            numbers.add(m.group(1))
    return numbers


def _target(source: Path, cited: str) -> Path:
    """`docs/…` is from the repository root; a bare name is relative to the citing file."""
    return ROOT / f"{cited}.md" if cited.startswith("docs/") else source.parent / f"{cited}.md"


def _citations(source: Path, text: str):
    for m in CITATION.finditer(text):
        for number in re.findall(_NUM, m.group("nums")):
            yield m.group("path"), number


def _broken(source: Path, text: str) -> list[str]:
    bad = []
    for cited, number in _citations(source, text):
        target = _target(source, cited)
        if not target.is_file():
            bad.append(f"{cited}.md §{number}: no such file")
        elif number not in _headings(target):
            bad.append(f"{cited}.md §{number}: no heading {number} in {_rel(target)}")
    return bad


def test_nothing_cites_the_internal_notes():
    hits = []
    for p in _text_files():
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            if INTERNAL_NOTES.search(line):
                hits.append(f"{_rel(p)}:{i}: {line.strip()[:100]}")
    assert not hits, "cite a docs/ section instead:\n" + "\n".join(hits)


def test_every_docs_citation_resolves():
    bad = []
    for p in _text_files():
        bad += [f"{_rel(p)}: {b}" for b in _broken(p, p.read_text(encoding="utf-8"))]
    assert not bad, "\n".join(bad)


def test_the_citation_check_sees_what_it_should():
    here = ROOT / "src" / "x.py"
    assert _broken(here, "see docs/model.md §3.1 and docs/data.md §1.2–1.4") == []
    assert _broken(here, "see docs/model.md §99") == ["docs/model.md §99: no heading 99 in docs/model.md"]
    assert _broken(here, "see docs/nowhere.md §1") == ["docs/nowhere.md §1: no such file"]
    inside = ROOT / "docs" / "x.md"
    assert _broken(inside, "[laws.md](laws.md) §6, §7 and [solver.md](solver.md) §3.1") == []
    assert _broken(inside, "(model.md) §3.9") == ["model.md §3.9: no heading 3.9 in docs/model.md"]
    assert INTERNAL_NOTES.search("as in " + "PHYSICS" + ".md §2")


@pytest.mark.parametrize("preset", sorted(list_presets()))
def test_show_cites_only_what_ships(preset):
    result = CliRunner().invoke(app, ["show", preset])
    assert result.exit_code == 0, result.output
    assert not INTERNAL_NOTES.search(result.output)
    assert _broken(ROOT / "src" / "show.txt", result.output) == []


def test_the_contracts_table_is_the_output_registry():
    from rotordrop.output_registry import markdown_table

    text = (ROOT / "docs" / "dev" / "contracts.md").read_text(encoding="utf-8")
    assert markdown_table() in text, "regenerate the table: rotordrop.output_registry.markdown_table()"


def test_the_fields_page_is_the_schema():
    from rotordrop.scenario.fields import markdown_reference

    text = (ROOT / "docs" / "fields.md").read_text(encoding="utf-8")
    assert markdown_reference() in text, "regenerate the table: rotordrop.scenario.fields.markdown_reference()"
