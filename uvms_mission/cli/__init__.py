"""The ``uvms`` command line: parse, call the library, report with rich. One module per command group."""

from uvms_mission.cli import catalogue, figures, run, sweep, validate
from uvms_mission.cli.app import app, main

__all__ = ["app", "catalogue", "figures", "main", "run", "sweep", "validate"]
