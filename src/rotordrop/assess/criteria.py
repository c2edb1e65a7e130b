"""One evaluated limit (docs/assessment.md): the value a run reached, the limit it is held to,
the margin and pass/fail. Every verdict module returns these; the assessment block of
summary.json lists them governing first."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Literal

__all__ = ["Check", "governing"]


@dataclass(frozen=True)
class Check:
    #: what is judged, e.g. "hertz_pressure_inner" (one key per limit)
    criterion: str
    #: "upper"/"lower", or None for the whole machine
    bearing: str | None
    value: float
    limit: float
    #: SI unit of value and limit
    unit: str
    #: "max": the value must not exceed the limit; "min": it must not fall below it
    sense: Literal["max", "min"] = "max"

    @property
    def margin(self) -> float:
        """Relative margin: (limit − value)/limit for a maximum, (value − limit)/limit for a
        minimum; ≥ 0 passes. NaN when the value is unknown (NaN); an infinite value has an
        infinite margin (s0 of a bearing that carried no load passes)."""
        if math.isnan(self.value):
            return math.nan
        d = self.limit - self.value if self.sense == "max" else self.value - self.limit
        return d / abs(self.limit) if self.limit != 0 else (math.inf if d >= 0 else -math.inf)

    @property
    def passed(self) -> bool:
        return self.margin >= 0  # NaN fails

    def as_dict(self) -> dict:
        return {**asdict(self), "margin": self.margin, "passed": self.passed}


def is_flag(check: dict) -> bool:
    """Whether a check (as its dict) is a flag that must stay 0, such as whirl_runaway: unit 1,
    limit 0, a maximum. Its value reads yes / no."""
    return (
        check.get("unit") == "1" and check.get("limit") == 0 and check.get("sense", "max") == "max"
    )


def flag_text(x) -> str:
    """A flag's value in words: no (0), yes (1, or an unbounded end of an interval), or a share
    of drops (an ensemble's median between the two); — for none."""
    if x is None:
        return "—"
    return "no" if x <= 0 else "yes" if x >= 1 else f"{x:g}"


def governing(checks: list[Check]) -> list[Check]:
    """The checks ordered worst first: failures before passes, smallest margin first (an unknown
    value counts as a failure)."""
    return sorted(checks, key=lambda c: (c.passed, -math.inf if math.isnan(c.margin) else c.margin))
