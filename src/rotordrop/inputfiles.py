"""Reading the user's TOML files (scenarios, studies): every failure is one InputError line."""

from __future__ import annotations

import re
import tempfile
import tomllib
from pathlib import Path

from .errors import InputError

__all__ = ["check_output_dir", "parse_toml", "read_text", "read_toml"]


def read_text(path: Path, field: str) -> str:
    """The UTF-8 text of `path`; InputError naming `field` if it cannot be read or decoded."""
    try:
        raw = Path(path).read_bytes()
    except IsADirectoryError:
        raise InputError(field, str(path), "a TOML file, not a directory") from None
    except OSError as exc:
        raise InputError(field, str(path), f"a readable TOML file ({exc.strerror or exc})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(field, str(path), f"must be UTF-8 text, but byte 0x{raw[exc.start]:02x} at offset "
                         f"{exc.start} is not UTF-8 (a binary file, or text saved in another encoding?)") from None


#: a line such as `mass = 60 kg` or `values = [40 kg]`: a number and a unit, unquoted
_UNQUOTED_UNIT = re.compile(r"[=\[,]\s*[-+]?[\d.][\w.+-]*\s+[A-Za-z°µ]")


def parse_toml(text: str, name: str, field: str) -> dict:
    """The TOML document `text` (from `name`) as a dict; InputError on a syntax error, quoting
    the line (and, for `mass = 60 kg`, that a value with a unit is a quoted string)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = re.search(r"at line (\d+)", str(exc))
        lines = text.splitlines()
        line = lines[int(where.group(1)) - 1].strip() if where and int(where.group(1)) <= len(lines) else ""
        hint = f"; in `{line}`" if line else ""
        if _UNQUOTED_UNIT.search(line):
            hint += ': a value with a unit is a quoted string ("60 kg")'
        raise InputError(field, name, f"not valid TOML: {exc}{hint}") from None


def read_toml(path, field: str) -> tuple[str, dict]:
    """(text, data) of the TOML file `path`."""
    text = read_text(Path(path), field)
    return text, parse_toml(text, str(path), field)


def check_output_dir(path, field: str = "--out") -> Path:
    """Fail now, before any work, if `path` cannot become a directory to write results into.

    Creates nothing: the nearest existing folder must be a writable directory (a probe file
    is written and removed there), and `path` itself, if it exists, a directory."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(field, str(path), "an existing file; give a directory to write the results into")
    folder = path.absolute()
    while not folder.exists():
        folder = folder.parent
    if not folder.is_dir():
        raise InputError(field, str(path), f"{folder} is a file, so no directory can be made below it")
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise InputError(field, str(path), f"a writable directory; cannot write in {folder} "
                         f"({exc.strerror or exc})") from None
    return path
