"""Exceptions that reach the user.

`InputError` is a user mistake (bad field, unit, geometry): the CLI prints its message and exits
with status 2. `OutputError` (an InputError) is an output that cannot be written (unwritable,
locked or full target), reported the same way. `SolverError` is a failed integration; it carries
the results computed so far (the CLI writes them and exits with status 1). `Interrupted` (a
KeyboardInterrupt) is Ctrl-C during an integration; it carries the same (exit status 130).
"""

import difflib


def did_you_mean(value, names) -> str:
    """The hint "; did you mean '71913C'?" for the one of `names` a misspelt or miscased `value`
    most likely meant (difflib's closeness, 0.6), or "" where none is close."""
    lower = {str(n).lower(): str(n) for n in names}
    close = difflib.get_close_matches(str(value).lower(), list(lower), n=1, cutoff=0.6)
    return f"; did you mean {lower[close[0]]!r}?" if close else ""


class RotordropError(Exception):
    """Base class of every error rotordrop raises on purpose."""


class InputError(RotordropError, ValueError):
    """A user input is invalid. The message names the field, the value and what is allowed."""

    def __init__(self, field: str, value, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r}: {allowed}")


class SolverError(RotordropError, RuntimeError):
    """The integration failed. `partial` holds the Result computed up to the failure (or None)."""

    def __init__(self, message: str, partial=None):
        self.partial = partial
        super().__init__(message)


class Interrupted(KeyboardInterrupt):  # not an Exception: `except Exception` must not catch it
    """Ctrl-C during a compiled integration. `run`: the Integration of the samples emitted up to
    it (solver status 5); `partial`: the Result made of them, where `simulate` makes one (not for
    a streamed run, whose file is left as a kill leaves it). A caller that wants them catches
    this; any other sees the KeyboardInterrupt it always did (a study stops, and resumes the
    case later)."""

    STATUS = 5  # its solver_status

    def __init__(self, run):
        super().__init__("interrupted (Ctrl-C)")
        self.run = run
        self.partial = None


class OutputError(InputError):
    """An output cannot be written: the directory is unwritable, locked by another program or
    another rotordrop process, or the disk is (about to be) full. Reported like an InputError
    (one line, exit status 2); whatever was already on disk is left intact."""

    def __init__(self, target, problem: str):
        super().__init__("out", str(target), problem)
