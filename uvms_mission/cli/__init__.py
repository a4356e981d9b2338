"""The ``uvms`` command line: parse, call the library, report with rich. One module per command group."""

from uvms_mission.cli import catalogue, examples, figures, run, runs, sweep, tune, validate
from uvms_mission.cli.app import app, main

__all__ = ["app", "catalogue", "examples", "figures", "main", "run", "runs", "sweep", "tune", "validate"]
