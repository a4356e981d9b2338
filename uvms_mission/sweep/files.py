"""Telling a sweep file from a mission file, by content.

Apart from the loader so that ``uvms validate`` of a mission file does not import the sweep's
schema and points.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from uvms_mission.formats.yamlfile import read_yaml


def is_sweep_file(path: str | Path) -> bool:
    """Whether a YAML file is a sweep file (a mapping with ``mission`` and ``parameters``), by content.

    Raises:
        InputError: the file cannot be read or parsed.
    """
    data, _ = read_yaml(Path(path))
    return is_sweep_data(data)


def is_study_data(data: Any) -> bool:
    """Whether the data of a YAML file is a study's (``uvms tune``): a mission and an objective."""
    return isinstance(data, dict) and "mission" in data and ("minimize" in data or "maximize" in data)


def is_sweep_data(data: Any) -> bool:
    """Whether the data of a YAML file (as :func:`~uvms_mission.formats.yamlfile.read_yaml` gave it) is a sweep's.

    A study file (``uvms tune``) has ``mission`` and ``parameters`` too, and an objective.
    """
    return isinstance(data, dict) and "mission" in data and "parameters" in data and not is_study_data(data)
