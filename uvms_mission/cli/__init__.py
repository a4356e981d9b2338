"""The ``uvms`` command line: parse, call the library, report with rich. One module per command group."""

from uvms_mission.cli import catalogue, examples, export, figures, run, runs, sweep, validate
from uvms_mission.cli.app import app, main

__all__ = ["app", "catalogue", "examples", "export", "figures", "main", "run", "runs", "sweep", "validate"]
