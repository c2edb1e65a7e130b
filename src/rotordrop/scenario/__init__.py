"""Scenarios: the validated, SI description of one drop."""

from .load import list_presets, load_scenario, parse_override, scenario_of_results
from .schema import Scenario

__all__ = ["Scenario", "load_scenario", "list_presets", "parse_override", "scenario_of_results"]
