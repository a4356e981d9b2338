"""Reading a study: a study file, or a mission file with ``--param`` ranges and an objective.

Validated like a sweep: every problem as ``FILE:LINE:COLUMN: field: message`` (or against the
option that set it), the base mission with the fixed overrides, the objective and the constraint
(metric names resolved for the mission), and each parameter at its bounds and at each choice, so
that a path that is not in the mission or a bound it refuses is reported before any trial runs.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uvms_mission.errors import InputError, Problem, shorten
from uvms_mission.formats.mission.compile import compile_mission
from uvms_mission.formats.mission.loader import DEFAULT_MAX_STEPS, load_mission, mission_from_data
from uvms_mission.formats.yamlfile import Positions, load_yaml, read_text, read_yaml
from uvms_mission.study.schema import Choices, Range, StudySpec
from uvms_mission.sweep.loader import (
    SweepSource,
    command_line,
    condition_metrics,
    equivalent_file,
    validated_with_mission,
)
from uvms_mission.sweep.metrics import default_metric_names, resolve_metric
from uvms_mission.sweep.point_run import PointRecipe, overrides_of
from uvms_mission.sweep.success import Condition

PARAM_OPTION = "--param"
_RANGE = re.compile(r"\s*([^:,\[\]{}]+):([^:,\[\]{}]+)((?::(?:log|int))*)\s*")


@dataclass(frozen=True)
class LoadedStudy:
    """A validated study.

    Attributes:
        spec: the validated study (command-line additions included).
        path: the study file (the mission file for a study built on the command line).
        mission_path: the base mission file.
        metric_names: the metrics of every trial (objective and constraint included).
        constraint: the parsed constraint, if any.
        text: what ``DIR/study.yaml`` holds: the study file, or the equivalent study file.
        source: where each field came from, to locate problems.
        max_steps: the most steps a trial's mission may need.
        mission_data: the base mission file's data and positions, read once.
    """

    spec: StudySpec
    path: Path
    mission_path: Path
    metric_names: list[str]
    constraint: Condition | None
    text: str
    source: SweepSource = field(default_factory=lambda: SweepSource(""))
    max_steps: int = DEFAULT_MAX_STEPS
    mission_data: tuple[Any, Positions] | None = None

    def recipe(self, timeout: float | None = None) -> PointRecipe:
        """What every trial shares, for the workers."""
        return PointRecipe(
            self.mission_path,
            self.mission_data,
            dict(self.spec.overrides),
            self.max_steps,
            tuple(self.metric_names),
            timeout,
        )


def is_study_file(path: str | Path) -> bool:
    """Whether a YAML file is a study file (a mapping with ``mission`` and ``minimize`` or ``maximize``), by content.

    Raises:
        InputError: the file cannot be read or parsed.
    """
    data, _ = read_yaml(Path(path))
    return isinstance(data, dict) and "mission" in data and ("minimize" in data or "maximize" in data)


def is_range_text(text: str) -> bool:
    """Whether a ``--param`` text is a range (``path=LOW:HIGH...``) rather than choices."""
    return "=" in text and _RANGE.fullmatch(text.split("=", 1)[1]) is not None


def parse_search_parameter(text: str) -> tuple[str, dict[str, Any]]:
    """``path=LOW:HIGH[:log][:int]`` (a range) or ``path=A,B,C`` (choices, YAML values) of ``uvms tune --param``.

    Raises:
        InputError: not ``path=values``, or values that are not YAML.
    """
    if "=" not in text or not text.split("=", 1)[0].strip():
        problem = "a parameter is dotted.path=LOW:HIGH[:log][:int] or dotted.path=A,B,C"
        raise InputError([Problem(PARAM_OPTION, 0, 0, text, problem)])
    path, values_text = (part.strip() for part in text.split("=", 1))
    match = _RANGE.fullmatch(values_text)
    try:
        if match is not None:
            low, high = (load_yaml(bound, PARAM_OPTION)[0] for bound in match.group(1, 2))
            flags = set(match.group(3).split(":")) - {""}
            return path, {"low": low, "high": high, "log": "log" in flags, "integer": "int" in flags}
        values, _ = load_yaml(f"[{values_text}]", PARAM_OPTION)
    except InputError as error:
        raise InputError(
            [Problem(PARAM_OPTION, 0, 0, path, f"values {shorten(values_text)!r}: {p.message}") for p in error.problems]
        ) from None
    return path, {"choice": values}


def _probe_values(space: Range | Choices) -> list[Any]:
    """The values of a parameter that validation tries: its bounds, or each choice."""
    if isinstance(space, Choices):
        return list(space.choice)
    return [int(space.low), int(space.high)] if space.integer else [space.low, space.high]


def _build(data: Any, source: SweepSource, path: Path, base: Path, text: str, max_steps: int) -> LoadedStudy:
    spec, mission_path, mission_data, plan = validated_with_mission(data, source, base, StudySpec, "study", max_steps)
    names = list(spec.metrics) if spec.metrics is not None else default_metric_names(plan)
    problems = []
    for index, name in enumerate(names):
        try:
            resolve_metric(name, plan)
        except ValueError as error:
            problems.append(source.problem(("metrics", index), str(error)))
    try:
        resolve_metric(spec.objective, plan)
        if spec.objective not in names:
            names.insert(0, spec.objective)
    except ValueError as error:
        problems.append(source.problem((spec.direction,), str(error)))
    constraint = None
    if spec.constraint is not None:
        try:
            constraint, read = condition_metrics(spec.constraint, plan, names)
            names += [metric.name for metric in read]
        except ValueError as error:
            problems.append(source.problem(("constraint",), str(error)))
    for parameter, space in spec.parameters.items():
        for value in _probe_values(space):
            overrides = overrides_of({**spec.overrides, parameter: value})
            try:
                compile_mission(mission_from_data(*mission_data, mission_path, overrides, max_steps))
            except InputError as error:
                for problem in error.problems:
                    message = f"{parameter} = {shorten(json.dumps(value))}: {problem.message}"
                    problems.append(source.problem(("parameters", parameter), message))
                break
    if problems:
        raise InputError(problems)
    return LoadedStudy(spec, path, mission_path, names, constraint, text, source, max_steps, mission_data)


def load_study(
    path: str | Path,
    overrides: Sequence[str] = (),
    parameters: Sequence[str] = (),
    fields: dict[str, Any] | None = None,
    max_steps: int = DEFAULT_MAX_STEPS,
) -> LoadedStudy:
    """Read and validate a study file, with command-line additions.

    Args:
        path: the study file.
        overrides: ``dotted.path=value`` fixed overrides on top of the file's (``--set``).
        parameters: ``dotted.path=LOW:HIGH`` or ``dotted.path=A,B,C`` added to (or replacing) the file's.
        fields: other fields set on the command line (``trials``, ``sampler``, ``seed``, ``minimize``...).
        max_steps: the most steps a trial's mission may need.

    Raises:
        InputError: every problem, located in the study file (or the mission file, or the option).
    """
    path = Path(path)
    data, positions = read_yaml(path)
    fixed, searched = command_line(overrides, parameters, parse_search_parameter)
    given = {key: value for key, value in (fields or {}).items() if value is not None}
    if {"minimize", "maximize"} & set(given) and isinstance(data, dict):
        data = {key: value for key, value in data.items() if key not in ("minimize", "maximize")}
    source = SweepSource(str(path), positions, frozenset(searched), frozenset(fixed), frozenset(given))
    text = read_text(path)
    if isinstance(data, dict) and (fixed or searched or given):
        data = {**data, **given}
        data["parameters"] = {**(data.get("parameters") or {}), **searched}
        data["overrides"] = {**(data.get("overrides") or {}), **fixed}
        options = " ".join(
            [
                *(f"--set {t}" for t in overrides),
                *(f"--param {t}" for t in parameters),
                *(f"--{key} {json.dumps(value)}" for key, value in given.items()),
            ]
        )
        resolved = {**data, "mission": str((path.parent / str(data.get("mission", ""))).resolve())}
        text = equivalent_file(resolved, f"# {path} with {options}\n")
    return _build(data, source, path, path.parent, text, max_steps)


def study_from_options(
    mission: str | Path,
    parameters: Sequence[str],
    fields: dict[str, Any],
    overrides: Sequence[str] = (),
    max_steps: int = DEFAULT_MAX_STEPS,
) -> LoadedStudy:
    """A study of a mission file built from command-line options, as a study file would describe it.

    Args:
        mission: the mission file.
        parameters: ``dotted.path=LOW:HIGH[:log][:int]`` or ``dotted.path=A,B,C`` (``--param``).
        fields: the study's other fields (``minimize`` or ``maximize``, ``trials``, ``name``...; None: default).
        overrides: ``dotted.path=value`` fixed overrides (``--set``).
        max_steps: the most steps a trial's mission may need.

    Raises:
        InputError: every problem, against the options or the mission file.
    """
    mission_path = Path(mission).resolve()
    fixed, searched = command_line(overrides, parameters, parse_search_parameter)
    if not searched:
        raise InputError([Problem(PARAM_OPTION, 0, 0, "", "a study of a mission file needs at least one --param")])
    given = {key: value for key, value in fields.items() if value is not None}
    if "name" not in given:
        given["name"] = f"{load_mission(mission_path, overrides_of(fixed), max_steps).spec.name}_tune"
    name = given.pop("name")
    data = {"name": name, "mission": str(mission_path), "parameters": searched, **given, "overrides": fixed}
    source = SweepSource(PARAM_OPTION, {}, frozenset(searched), frozenset(fixed), frozenset({*given, "name"}))
    options = " ".join([*(f"--param {t}" for t in parameters), *(f"--set {t}" for t in overrides)])
    text = equivalent_file(data, f"# uvms tune {mission} {options}\n")
    return _build(data, source, mission_path, Path("."), text, max_steps)
