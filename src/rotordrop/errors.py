"""Exceptions that reach the user.

`InputError` is a user mistake (bad field, unit, geometry): the CLI prints its message and exits
with status 2. `SolverError` is a failed integration; it carries the results computed so far.
"""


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
