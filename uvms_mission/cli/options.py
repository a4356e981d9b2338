"""The options that several commands declare alike, written once (``Annotated`` aliases typer reads).

``--max-steps`` is in :mod:`uvms_mission.cli.app`: ``uvms validate`` takes it and imports nothing
else of the CLI. The executor's options are gathered in :class:`ExecutorOptions` for the commands
that run on the sweep executors (``sweep``, ``tune``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from uvms_mission.sweep import Executor

DEFAULT_POINT_TIMEOUT_S = 3600.0

WorkersOption = Annotated[
    int | None, typer.Option("--workers", "-w", min=1, metavar="N", help="worker processes (default: one per core)")
]
"""``--workers`` of the commands that run on the sweep executors (``sweep``, ``tune``)."""
DaskOption = Annotated[
    str | None,
    typer.Option(
        "--dask", metavar="ADDRESS", help="Dask scheduler address (tcp://host:8786), or 'local' for a LocalCluster"
    ),
]
"""``--dask`` of the commands that run on the sweep executors."""
QuietOption = Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar and no table")]
"""``--quiet`` of the commands that show a progress bar and a table (``sweep``, ``tune``)."""


@dataclass(frozen=True)
class ExecutorOptions:
    """Where the points of a sweep or the trials of a study run: ``--workers``, ``--dask``, ``--point-timeout``."""

    workers: int | None
    dask: str | None
    point_timeout: float  # [s]; 0: none

    def executor(self) -> Executor:
        """The executor asked for, to be used as a context manager (it starts and stops its workers).

        Raises:
            UvmsMissionError: Dask asked for but not installed, or its scheduler unreachable.
        """
        from uvms_mission.sweep import make_executor

        return make_executor(self.workers, self.dask, self.point_timeout or None)


@dataclass(frozen=True)
class RunsOptions:
    """Where the runs of a sweep or a study go and run: ``--output``, the executor, ``--resume``, ``--force``."""

    output: Path | None
    executor: ExecutorOptions
    resume: bool
    force: bool

    def folder(self, name: str) -> Path:
        """The folder of the sweep or study called ``name``: ``--output``, else ``runs/<name>``."""
        from uvms_mission.runs.folders import default_folder

        return self.output if self.output is not None else default_folder(name)
