"""The Python API the CLI is a thin layer over (and notebooks use).

>>> from uvms_mission import api
>>> result = api.run("missions/ex3.yaml", overrides=["simulation.duration=20"])  # doctest: +SKIP
>>> result.column("z"), result.summary["completed"]  # doctest: +SKIP
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import yaml

from uvms_mission.live import LiveLink
from uvms_mission.mission.compile import compile_mission
from uvms_mission.mission.loader import LoadedMission, load_mission
from uvms_mission.plan import Plan
from uvms_mission.provenance import PROVENANCE_KEY, provenance, utc_now
from uvms_mission.results import SCENE_FILE, check_writable, write_run
from uvms_mission.run_result import RunResult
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


def write_run_directory(
    run_dir: str | Path,
    plan: Plan,
    mission: LoadedMission,
    result: RunResult,
    force: bool = False,
    extra: dict[str, Any] | None = None,
    started_at: datetime | None = None,
) -> Path:
    """Write a run directory: results, summary (with its provenance), effective mission and scene, atomically.

    Args:
        run_dir: where the run goes.
        plan: the compiled mission.
        mission: the validated mission.
        result: the run.
        force: replace an existing run directory.
        extra: more files to write, name -> text.
        started_at: when the run started (default: now less the run's wall time, for runs that
            come back from a worker); ignored when the summary already has its provenance.

    Raises:
        OutputExistsError: ``run_dir`` exists and ``force`` is false.
    """
    if PROVENANCE_KEY not in result.summary:
        started_at = started_at or utc_now() - timedelta(seconds=round(result.summary.get("wall_time_s", 0.0)))
        result.summary[PROVENANCE_KEY] = provenance(mission, started_at)
    scene = json.dumps(scene_description(plan, result), allow_nan=False) + "\n"
    return write_run(
        Path(run_dir), result, effective_mission_text(mission), force=force, extra={SCENE_FILE: scene, **(extra or {})}
    )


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
