"""The Python API the CLI is a thin layer over (and notebooks use).

>>> from uvms_mission import api
>>> result = api.run("missions/ex3.yaml", overrides=["simulation.duration=20"])  # doctest: +SKIP
>>> result.column("z"), result.summary["completed"]  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from uvms_mission.live import LiveLink
from uvms_mission.mission.compile import compile_mission
from uvms_mission.mission.loader import LoadedMission, load_mission
from uvms_mission.plan import Plan
from uvms_mission.provenance import PROVENANCE_KEY, provenance, utc_now
from uvms_mission.results import check_writable, effective_mission_text, write_run_directory
from uvms_mission.run_result import RunResult
from uvms_mission.simulate import ProgressCallback, simulate

__all__ = ["compile", "effective_mission_text", "load", "run", "write_run_directory"]


def load(path: str | Path, overrides: Sequence[str] = ()) -> LoadedMission:
    """Load and validate a mission file with ``dotted.path=value`` overrides.

    Raises:
        InputError: every problem of the file and overrides.
    """
    return load_mission(path, overrides)


def compile(mission: LoadedMission) -> Plan:
    """Compile a validated mission into numeric objects.

    Raises:
        InputError: names that do not resolve against the robot and site.
    """
    return compile_mission(mission)


def run(
    mission: str | Path | LoadedMission,
    overrides: Sequence[str] = (),
    output: str | Path | None = None,
    force: bool = False,
    progress: ProgressCallback | None = None,
    link: LiveLink | None = None,
) -> RunResult:
    """Load (if needed), compile and simulate a mission; optionally write its run directory.

    Args:
        mission: a mission file or an already loaded mission.
        overrides: ``dotted.path=value`` overrides (only with a file).
        output: run directory to write (``results.csv``, ``summary.json``, ``mission.yaml``).
        force: replace an existing run directory.
        progress: ``progress(t, phase)`` callback.
        link: a live companion of the run (a viewer, a real-time pacer); see :mod:`uvms_mission.live`.

    Returns:
        The run's table and summary (with its provenance under ``summary["provenance"]``).

    Raises:
        InputError: invalid mission or overrides.
        OutputExistsError: ``output`` exists and ``force`` is false (checked before simulating).
        SimulationError: the simulation diverged.
    """
    loaded = mission if isinstance(mission, LoadedMission) else load_mission(mission, overrides)
    if output is not None:
        check_writable(Path(output), force)
    started_at = utc_now()
    plan = compile_mission(loaded)
    result = simulate(plan, progress=progress, link=link)
    result.summary[PROVENANCE_KEY] = provenance(loaded, started_at)
    if output is not None:
        write_run_directory(output, plan, loaded, result, force=force)
    return result
