"""The built-in scenario files and their one-line descriptions.

Kept apart from :mod:`~aeroswarm.scenarios.loading` so that ``aeroswarm list`` reads the
files without importing the schema (and through it every vehicle, autopilot, Numba and
SciPy).
"""

from __future__ import annotations

from importlib import resources

import yaml

SCENARIO_PACKAGE = "aeroswarm.config.scenarios"


def builtin_scenarios() -> dict[str, str]:
    """Built-in scenario names and their one-line descriptions."""
    found = {}
    for entry in sorted(resources.files(SCENARIO_PACKAGE).iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".yaml"):
            data = yaml.safe_load(entry.read_text()) or {}
            found[entry.name[: -len(".yaml")]] = str(data.get("description", ""))
    return found
