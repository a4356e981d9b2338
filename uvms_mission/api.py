"""The Python API the CLI is a thin layer over (and notebooks use).

>>> from uvms_mission import api
>>> result = api.run("missions/ex3.yaml", overrides=["simulation.duration=20"])  # doctest: +SKIP
>>> result.column("z"), result.summary["completed"]  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from contextlib import ExitStack
from pathlib import Path

import numpy as np
import yaml

from uvms_mission.errors import OutputError
from uvms_mission.live import LiveLink
from uvms_mission.mission.compile import compile_mission
from uvms_mission.mission.loader import LoadedMission, load_mission
from uvms_mission.plan import Plan
from uvms_mission.results import MISSION_FILE, SCENE_FILE, json_text, write_run, write_run_files
from uvms_mission.run_folders import NewRunFolder, stage_run
from uvms_mission.run_result import RunResult, result_columns
from uvms_mission.scene import scene_description
from uvms_mission.simulate import ProgressCallback, simulate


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


def effective_mission_text(mission: LoadedMission) -> str:
    """The mission as validated (defaults filled in, overrides applied), as YAML."""
    data = mission.spec.model_dump(mode="json", by_alias=True)
    header = (
        f"# effective mission of {mission.path}"
        + (f" with overrides {list(mission.overrides)}" if mission.overrides else "")
        + "\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False)


def _scene_text(plan: Plan, result: RunResult) -> str:
    try:
        return json_text(scene_description(plan, result), indent=None)
    except (TypeError, ValueError, RecursionError) as error:
        raise OutputError(f"the run's {SCENE_FILE} cannot be written: {error}") from None


def _initial_state(plan: Plan) -> RunResult:
    """A one-row run at the initial state: what the scene can be drawn from before simulating."""
    columns = result_columns(plan)
    row = np.full(len(columns), np.nan)
    row[columns.index("t")] = 0.0
    row[columns.index("phase")] = 0.0
    for name, value in zip(("x", "y", "z", "roll", "pitch", "yaw"), plan.initial_pose, strict=True):
        row[columns.index(name)] = value
    for index, value in enumerate(plan.initial_joints):
        row[columns.index(f"q{index + 1}")] = value
    return RunResult(columns, row[np.newaxis, :], [phase.name for phase in plan.phases], {})


def _mission_text_checked(plan: Plan, mission: LoadedMission) -> str:
    """The effective mission's text, once the run's files are known to be writable (before simulating).

    Raises:
        OutputError: ``mission.yaml`` or ``scene.json`` could not be written after the run.
    """
    try:
        text = effective_mission_text(mission)
        text.encode("utf-8")
    except (RecursionError, yaml.YAMLError, UnicodeError) as error:
        raise OutputError(f"the run's {MISSION_FILE} cannot be written: {error}") from None
    _scene_text(plan, _initial_state(plan))
    return text


def write_run_directory(
    run_dir: str | Path | NewRunFolder,
    plan: Plan,
    mission: LoadedMission,
    result: RunResult,
    force: bool = False,
    extra: Mapping[str, str] | None = None,
) -> Path:
    """Write a run folder: results, summary, effective mission and scene, swapped in when complete.

    Raises:
        OutputExistsError: ``run_dir`` holds something and ``force`` is false, or holds what
            ``force`` may not replace.
        OutputError: the place is refused or cannot be written.
    """
    files = {SCENE_FILE: _scene_text(plan, result), **(extra or {})}
    destination = run_dir if isinstance(run_dir, NewRunFolder) else Path(run_dir)
    return write_run(destination, result, effective_mission_text(mission), force=force, extra=files)


def run(
    mission: str | Path | LoadedMission,
    overrides: Sequence[str] = (),
    output: str | Path | NewRunFolder | None = None,
    force: bool = False,
    progress: ProgressCallback | None = None,
    link: LiveLink | None = None,
) -> RunResult:
    """Load (if needed), compile and simulate a mission; optionally write its run folder.

    The output place is checked (refusals, writable) and its staging folder made before the
    simulation starts, so a run never fails at the end for a reason known at the start.

    Args:
        mission: a mission file or an already loaded mission.
        overrides: ``dotted.path=value`` overrides (only with a file).
        output: run folder to write (``results.csv``, ``summary.json``, ``mission.yaml``,
            ``scene.json``), or a :class:`~uvms_mission.run_folders.NewRunFolder` (its ``path``
            says where the run went).
        force: replace an existing run folder (only one this program wrote).
        progress: ``progress(t, phase)`` callback.
        link: a live companion of the run (a viewer, a real-time pacer); see :mod:`uvms_mission.live`.

    Returns:
        The run's table and summary.

    Raises:
        InputError: invalid mission or overrides.
        OutputExistsError: ``output`` holds something and ``force`` is false, or holds what
            ``force`` may not replace (checked before simulating).
        OutputError: ``output`` is a refused place or cannot be written (checked before simulating).
        SimulationError: the simulation diverged.
    """
    loaded = mission if isinstance(mission, LoadedMission) else load_mission(mission, overrides)
    with ExitStack() as stack:
        staged = None
        if output is not None:
            destination = output if isinstance(output, NewRunFolder) else Path(output)
            staged = stack.enter_context(stage_run(destination, force))
        plan = compile_mission(loaded)
        mission_text = _mission_text_checked(plan, loaded) if staged is not None else None
        result = simulate(plan, progress=progress, link=link)
        if staged is not None:
            write_run_files(staged, result, mission_text, extra={SCENE_FILE: _scene_text(plan, result)})
            staged.commit()
    return result
