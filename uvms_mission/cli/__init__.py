"""The ``uvms`` command line: parse, call the library, report with rich. One module per command group.

It is the top layer: it may import everything below, and nothing imports it.

Only the application is imported here; each command's module is imported when the command runs
(:data:`uvms_mission.cli.app.COMMAND_MODULES`).
"""

from uvms_mission.cli.app import app, main

__all__ = ["app", "main"]
