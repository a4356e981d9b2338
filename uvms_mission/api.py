"""The Python API the CLI is a thin layer over (and notebooks use).

>>> from uvms_mission import api
>>> result = api.run("missions/ex3.yaml", overrides=["simulation.duration=20"])  # doctest: +SKIP
>>> result.column("z"), result.summary["completed"]  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import TYPE_CHECKING

from uvms_mission.base.exports import lazy_exports
from uvms_mission.formats.mission.compile import compile_mission
from uvms_mission.formats.mission.loader import LoadedMission, load_mission
from uvms_mission.simulation.plan import Plan

if TYPE_CHECKING:
    from uvms_mission.runs.folders import NewRunFolder, StagedRun
    from uvms_mission.runs.results import MoreFiles, effective_mission_text, write_run_directory
    from uvms_mission.simulation.live import LiveLink
    from uvms_mission.simulation.run_result import RunResult
    from uvms_mission.simulation.simulate import NoticeCallback, ProgressCallback

__all__ = ["compile", "effective_mission_text", "load", "run", "write_run_directory"]

# Re-exported from the run files' module, imported when first read (it imports the step loop's results).
__getattr__ = lazy_exports(
    __name__,
    {"effective_mission_text": "uvms_mission.runs.results", "write_run_directory": "uvms_mission.runs.results"},
)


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
    output: str | Path | NewRunFolder | None = None,
    force: bool = False,
    progress: ProgressCallback | None = None,
    link: LiveLink | None = None,
    notice: NoticeCallback | None = None,
    more_files: MoreFiles | None = None,
) -> RunResult:
    """Load (if needed), compile and simulate a mission; optionally write its run folder.

    The output place is checked (refusals, writable) and its staging folder made before the
    simulation starts, so a run never fails at the end for a reason known at the start.

    Args:
        mission: a mission file or an already loaded mission.
        overrides: ``dotted.path=value`` overrides (only with a file).
        output: run folder to write (``results.csv``, ``summary.json``, ``mission.yaml``,
            ``scene.json``), or a :class:`~uvms_mission.runs.folders.NewRunFolder` (its ``path``
            says where the run went).
        force: replace an existing run folder (only one this program wrote).
        progress: ``progress(t, phase)`` callback.
        link: a live companion of the run (a viewer, a real-time pacer); see :mod:`uvms_mission.simulation.live`.
        notice: called with a one-line message when something slow happens once (compiling the kernels).
        more_files: with ``output``, more files of the run folder made from the finished run (e.g.
            :func:`uvms_mission.export.run_mcap_files`, the MCAP file).

    Returns:
        The run's table and summary.

    Raises:
        InputError: invalid mission or overrides.
        OutputExistsError: ``output`` holds something and ``force`` is false, or holds what
            ``force`` may not replace (checked before simulating).
        OutputError: ``output`` is a refused place or cannot be written (checked before simulating).
        SimulationError: the simulation diverged.
    """
    # The step loop and the run files are imported by the first run, not by `load` and `compile`
    # (which `uvms validate` calls).
    from uvms_mission.runs.provenance import utc_now
    from uvms_mission.runs.results import add_provenance, checked_mission_text, run_folder_files, write_run_files
    from uvms_mission.simulation.simulate import simulate

    loaded = mission if isinstance(mission, LoadedMission) else load_mission(mission, overrides)
    with _staging(output, force) as staged:
        plan = compile_mission(loaded)
        mission_text = checked_mission_text(plan, loaded.record()) if staged is not None else ""
        started_at = utc_now()
        result = simulate(plan, progress=progress, link=link, notice=notice)
        add_provenance(result, loaded.record(), started_at)
        if staged is not None:
            write_run_files(
                staged, result, mission_text, extra=run_folder_files(plan, result, mission_text, more_files)
            )
            staged.commit()
    return result


def _staging(output: str | Path | NewRunFolder | None, force: bool) -> AbstractContextManager[StagedRun | None]:
    """Where a run's files are staged until it is done (:func:`~uvms_mission.runs.folders.stage_run`); None: nowhere.

    Raises:
        OutputExistsError: ``output`` holds something ``force`` does not allow to replace.
        OutputError: ``output`` is a refused place or cannot be written.
    """
    if output is None:
        return nullcontext()
    from uvms_mission.runs.folders import NewRunFolder, stage_run

    return stage_run(output if isinstance(output, NewRunFolder) else Path(output), force)
