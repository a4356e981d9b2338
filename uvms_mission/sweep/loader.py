"""Reading a sweep: a sweep file, or a mission file with ``--param`` options; its points validated.

A sweep is validated like a mission (every problem as ``FILE:LINE:COLUMN: field: message``), and
so is its base mission with the fixed overrides, before anything runs; :func:`validate_sweep`
checks every point's mission too (``uvms sweep --dry-run``, ``uvms validate``), reporting a bad
value at its place in the sweep file, or against ``--param`` / ``--set`` for the command line's.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import pydantic
import yaml

from uvms_mission.errors import InputError, Problem, shorten
from uvms_mission.formats.mission.compile import compile_mission
from uvms_mission.formats.mission.limits import DEFAULT_MAX_STEPS
from uvms_mission.formats.mission.loader import (
    OVERRIDES,
    LoadedMission,
    load_mission,
    mission_from_data,
    parse_override,
    parse_path,
)
from uvms_mission.formats.yamlfile import (
    FieldPath,
    Positions,
    dotted,
    is_regular_file,
    load_yaml,
    located_problem,
    read_text,
    read_yaml,
    validation_messages,
)
from uvms_mission.simulation.plan import Plan
from uvms_mission.sweep.metrics import Metric, default_metric_names, resolve_metric
from uvms_mission.sweep.point_run import PointRecipe, overrides_of, point_mission
from uvms_mission.sweep.points import Origin, Point, Points, parameter_values
from uvms_mission.sweep.schema import GENERATORS, Choice, Linspace, Logspace, SweepSpec, Uniform
from uvms_mission.sweep.success import Condition, parse_condition

if TYPE_CHECKING:
    from uvms_mission.study.schema import StudySpec

PARAM_OPTION = "--param"  # where problems of command-line parameters are reported
FULL_CHECK_POINTS = 2_000  # sweeps up to this size have every point checked; larger ones every value


@dataclass(frozen=True)
class SweepSource:
    """Where each field of a sweep came from: the sweep file, or the command line.

    Attributes:
        file: the sweep file; ``--param`` for a sweep built on the command line.
        positions: line and column of every node of the sweep file (empty without one).
        cli_parameters: parameters given with ``--param``.
        cli_overrides: fixed overrides given with ``--set``.
        cli_fields: other fields given on the command line (``mode``, ``name``).
    """

    file: str
    positions: Positions = field(default_factory=dict)
    cli_parameters: frozenset[str] = frozenset()
    cli_overrides: frozenset[str] = frozenset()
    cli_fields: frozenset[str] = frozenset()

    def problem(self, where: FieldPath, message: str) -> Problem:
        """A problem at field path ``where`` of the sweep, located in the file or against its option."""
        head = where[0] if where else ""
        if head == "parameters" and len(where) > 1 and where[1] in self.cli_parameters:
            return Problem(PARAM_OPTION, 0, 0, dotted(where[1:]), message)
        if head == "overrides" and len(where) > 1 and where[1] in self.cli_overrides:
            return Problem(OVERRIDES, 0, 0, dotted(where[1:]), message)
        if head in self.cli_fields:
            return Problem(f"--{head}", 0, 0, "", message)
        if not self.positions:
            return Problem(self.file, 0, 0, dotted(where), message)
        return located_problem(self.file, self.positions, where, message)


@dataclass(frozen=True)
class LoadedSweep:
    """A validated sweep: its spec, base mission, points and resolved metrics.

    Attributes:
        spec: the validated sweep (command-line parameters and overrides included).
        path: the sweep file (the mission file for a sweep built on the command line).
        mission_path: the base mission file.
        points: the run points, in run order, built when asked for (never all held at once).
        metrics: the columns of the table (the success condition's metrics included).
        text: what ``DIR/sweep.yaml`` holds: the sweep file, or the equivalent sweep file.
        source: where each field came from, to locate problems.
        max_steps: the most steps a point's mission may need.
        mission_data: the base mission file's data and positions, read once.
        success: the success condition, if the sweep declares one.
    """

    spec: SweepSpec
    path: Path
    mission_path: Path
    points: Points
    metrics: list[Metric]
    text: str
    source: SweepSource = field(default_factory=lambda: SweepSource(""))
    max_steps: int = DEFAULT_MAX_STEPS
    mission_data: tuple[Any, Positions] | None = None
    success: Condition | None = None

    @property
    def metric_names(self) -> list[str]:
        """The names of the table's metrics."""
        return [metric.name for metric in self.metrics]


def _as_overrides(values: dict[str, Any]) -> list[str]:
    return overrides_of(values)


def sweep_recipe(sweep: LoadedSweep, timeout: float | None = None, more_files: Any = None) -> PointRecipe:
    """What a sweep's points share, for the workers that run them.

    Args:
        sweep: the sweep.
        timeout: time limit of one simulation [s]; None for none.
        more_files: more files of every point's run folder (``--mcap``).
    """
    return PointRecipe(
        sweep.mission_path,
        sweep.mission_data,
        dict(sweep.spec.overrides),
        sweep.max_steps,
        tuple(sweep.metric_names),
        timeout,
        more_files,
    )


def load_point(sweep: LoadedSweep, point: Point) -> LoadedMission:
    """The validated mission of one point: the base mission with the fixed overrides and the point's values.

    Raises:
        InputError: the point's mission is invalid (problems against ``--set`` or the mission file).
    """
    return point_mission(sweep_recipe(sweep), point)


def _override_key(field_text: str, keys: Iterable[str]) -> str | None:
    """The override (dotted path as written) that a ``--set`` problem at ``field_text`` is about."""
    for key in sorted(keys, key=len, reverse=True):
        prefix = dotted(tuple(parse_path(key)))
        if field_text == prefix or field_text.startswith((prefix + ".", prefix + "[")):
            return key
    return None


def mission_problems(error: InputError, source: SweepSource, overrides: dict[str, Any]) -> list[Problem]:
    """The base mission's problems, those of a fixed override located at it in the sweep (or study)."""
    problems = []
    for problem in error.problems:
        key = _override_key(problem.field, overrides) if problem.file == OVERRIDES else None
        if key is None and problem.file == OVERRIDES:
            key = next((k for k in overrides if f"(with {k}=" in problem.message), None)
        if key is None:
            problems.append(problem)
            continue
        inner = problem.field[len(dotted(tuple(parse_path(key)))) :]
        problems.append(
            source.problem(("overrides", key), f"{inner.lstrip('.')}: {problem.message}" if inner else problem.message)
        )
    return problems


SpecT = TypeVar("SpecT", SweepSpec, "StudySpec")


def validated_with_mission(
    data: Any, source: SweepSource, base: Path, model: type[SpecT], kind: str, max_steps: int
) -> tuple[SpecT, Path, tuple[Any, Positions], Plan]:
    """A sweep's (or study's) data validated as ``model``, and its base mission with the fixed overrides compiled.

    Returns:
        ``(spec, mission path, the mission file's data and positions, the base plan)``.

    Raises:
        InputError: every problem, located by ``source``.
    """
    if not isinstance(data, dict):
        raise InputError([source.problem((), f"a {kind} file is a mapping of fields")])
    try:
        spec = model.model_validate(data)
    except pydantic.ValidationError as error:
        raise InputError(
            [source.problem(where, message) for where, message in validation_messages(error, data)]
        ) from None
    mission_path = base / spec.mission
    if not is_regular_file(mission_path):
        raise InputError([source.problem(("mission",), f"no mission file {mission_path}")])
    mission_data = read_yaml(mission_path)
    try:
        mission = mission_from_data(*mission_data, mission_path, overrides_of(spec.overrides), max_steps)
        plan = compile_mission(mission)
    except InputError as error:
        raise InputError(mission_problems(error, source, spec.overrides)) from None
    return spec, mission_path, mission_data, plan


def _build(data: Any, source: SweepSource, path: Path, base: Path, text: str, max_steps: int) -> LoadedSweep:
    """Validate sweep data, its base mission with the fixed overrides, its metrics, and expand its points."""
    spec, mission_path, mission_data, plan = validated_with_mission(data, source, base, SweepSpec, "sweep", max_steps)
    names = spec.metrics if spec.metrics is not None else default_metric_names(plan)
    metrics, problems = [], []
    for index, name in enumerate(names):
        try:
            metrics.append(resolve_metric(name, plan))
        except ValueError as error:
            problems.append(source.problem(("metrics", index), str(error)))
    if len(set(names)) != len(names):
        problems.append(source.problem(("metrics",), "a metric is listed twice"))
    success = None
    if spec.success is not None:
        try:
            success, read = condition_metrics(spec.success, plan, names)
            metrics += read
        except ValueError as error:
            problems.append(source.problem(("success",), str(error)))
    if problems:
        raise InputError(problems)
    return LoadedSweep(spec, path, mission_path, Points(spec), metrics, text, source, max_steps, mission_data, success)


def condition_metrics(text: str, plan: Plan, known: Sequence[str] = ()) -> tuple[Condition, list[Metric]]:
    """A parsed condition and the metrics it reads that are not among ``known`` (resolved for ``plan``).

    Raises:
        ValueError: the condition is not well formed, or names an unknown metric.
    """
    condition = parse_condition(text)
    metrics = []
    for name in condition.metric_names:
        try:
            metric = resolve_metric(name, plan)
        except ValueError as error:
            raise ValueError(f"in {text!r}: {error}") from None
        if name not in known:
            metrics.append(metric)
    return condition, metrics


def _parse_parameter(text: str) -> tuple[str, Any]:
    """``path=v1,v2,...`` of ``--param``: the values as a YAML flow list (``0.5,1``, ``[1,2],[3,4]``, ``pi/2,pi``).

    A single flow mapping is a generator, as in a sweep file: ``{linspace: [0, 1, 5]}``.

    Raises:
        InputError: not ``path=values``, or values that are not YAML.
    """
    if "=" not in text or not text.split("=", 1)[0].strip():
        raise InputError([Problem(PARAM_OPTION, 0, 0, text, "a parameter is dotted.path=value1,value2,...")])
    path, values_text = (part.strip() for part in text.split("=", 1))
    try:
        values, _ = load_yaml(f"[{values_text}]", PARAM_OPTION)
    except InputError as error:
        raise InputError(
            [Problem(PARAM_OPTION, 0, 0, path, f"values {shorten(values_text)!r}: {p.message}") for p in error.problems]
        ) from None
    if len(values) == 1 and isinstance(values[0], dict) and set(GENERATORS) & set(values[0]):
        return path, values[0]
    return path, values


def command_line(
    overrides: Sequence[str],
    parameters: Sequence[str],
    parse: Callable[[str], tuple[str, Any]] | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """``--set`` and ``--param`` options as overrides and parameters (dotted path as written -> value).

    Args:
        overrides: ``--set`` texts.
        parameters: ``--param`` texts.
        parse: reads one ``--param`` text; default a sweep's (``path=v1,v2,...``).

    Raises:
        InputError: every problem, against the option.
    """
    parse = parse or _parse_parameter
    fixed: dict[str, Any] = {}
    varied: dict[str, Any] = {}
    problems: list[Problem] = []
    for text in overrides:
        try:
            override = parse_override(text)
        except InputError as error:
            problems += error.problems
            continue
        fixed[".".join(override.keys)] = override.value
    for text in parameters:
        try:
            path, values = parse(text)
        except InputError as error:
            problems += error.problems
            continue
        if path in varied:
            problems.append(Problem(PARAM_OPTION, 0, 0, path, "this parameter is given twice"))
        varied[path] = values
    if problems:
        raise InputError(problems)
    return fixed, varied


def equivalent_file(data: dict[str, Any], comment: str) -> str:
    """The YAML of a sweep (or study) as its file, for ``DIR/sweep.yaml`` (a file name that is not UTF-8 escaped)."""
    text = comment + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, allow_unicode=True)
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def load_sweep(
    path: str | Path,
    overrides: Sequence[str] = (),
    parameters: Sequence[str] = (),
    max_steps: int = DEFAULT_MAX_STEPS,
    success: str | None = None,
) -> LoadedSweep:
    """Read and validate a sweep file, its base mission (with the fixed overrides) and its metrics.

    Args:
        path: the sweep file.
        overrides: ``dotted.path=value`` fixed overrides on top of the file's (``--set``).
        parameters: ``dotted.path=v1,v2,...`` parameters added to (or replacing) the file's (``--param``).
        max_steps: the most steps (``duration / dt``) a point's mission may need.
        success: a success condition replacing the file's (``--success``).

    Raises:
        InputError: every problem, located in the sweep file (or the mission file, or the option).
    """
    path = Path(path)
    data, positions = read_yaml(path)
    fixed, varied = command_line(overrides, parameters)
    cli_fields = frozenset({"success"}) if success is not None else frozenset()
    source = SweepSource(str(path), positions, frozenset(varied), frozenset(fixed), cli_fields)
    text = read_text(path)
    if isinstance(data, dict) and (fixed or varied or success is not None):
        data = dict(data)
        data["parameters"] = {**(data.get("parameters") or {}), **varied}
        data["overrides"] = {**(data.get("overrides") or {}), **fixed}
        if success is not None:
            data["success"] = success
        options = " ".join(
            [
                *(f"--set {t}" for t in overrides),
                *(f"--param {t}" for t in parameters),
                *([f"--success {json.dumps(success)}"] if success is not None else []),
            ]
        )
        comment = f"# {path} with {options}\n"
        text = equivalent_file(
            {**data, "mission": str((path.parent / str(data.get("mission", ""))).resolve())}, comment
        )
    return _build(data, source, path, path.parent, text, max_steps)


def multirun(
    mission: str | Path,
    parameters: Sequence[str],
    mode: str = "grid",
    name: str | None = None,
    overrides: Sequence[str] = (),
    max_steps: int = DEFAULT_MAX_STEPS,
    n: int | None = None,
    seed: int | None = None,
    success: str | None = None,
) -> LoadedSweep:
    """A sweep of a mission file built from command-line options, as a sweep file would describe it.

    Args:
        mission: the mission file.
        parameters: ``dotted.path=v1,v2,...``, one per varied parameter (``--param``).
        mode: ``grid`` (every combination), ``zip`` (the i-th value of each) or ``random`` (``n`` draws).
        name: the sweep's name; default ``<mission name>_multirun``.
        overrides: ``dotted.path=value`` fixed overrides (``--set``).
        max_steps: the most steps a point's mission may need.
        n: mode random: the number of runs (``--n``).
        seed: mode random: the seed of the draws (``--seed``).
        success: a condition on a run's metrics (``--success``).

    Raises:
        InputError: every problem, against ``--param``, ``--set``, ``--mode``, ``--name`` or the mission file.
    """
    mission_path = Path(mission).resolve()
    fixed, varied = command_line(overrides, parameters)
    if not varied:
        raise InputError([Problem(PARAM_OPTION, 0, 0, "", "a sweep of a mission file needs at least one --param")])
    if name is None:
        base = load_mission(mission_path, _as_overrides(fixed), max_steps)
        name = f"{base.spec.name}_multirun"
    data: dict[str, Any] = {"name": name, "mission": str(mission_path), "mode": mode, "parameters": varied}
    data |= {key: value for key, value in (("n", n), ("seed", seed), ("success", success)) if value is not None}
    data["overrides"] = fixed
    cli_fields = frozenset({"mode", "name", "n", "seed", "success"})
    source = SweepSource(PARAM_OPTION, {}, frozenset(varied), frozenset(fixed), cli_fields)
    options = " ".join(
        [
            *(f"--param {t}" for t in parameters),
            *(f"--set {t}" for t in overrides),
            *(f"--{key} {data[key]}" for key in ("mode", "n", "seed") if key in data and data[key] != "grid"),
            *([f"--success {json.dumps(success)}"] if success is not None else []),
        ]
    )
    text = equivalent_file(data, f"# uvms sweep {mission} {options}\n")
    return _build(data, source, mission_path, Path("."), text, max_steps)


def _value_text(value: Any) -> str:
    return shorten(json.dumps(value))


def _probes(sweep: LoadedSweep) -> Iterator[tuple[Point, Origin]]:
    """The points that check every value of a large sweep: the first point with one parameter changed at a time.

    Each listed value (and choice) is tried; a linspace or logspace at both ends, a uniform draw
    at its low end and just under its high end, a normal draw at its bounds (its mean without).
    """
    first, first_origin = next(sweep.points.with_origins())
    for path, values in sweep.spec.parameters.items():
        candidates: list[tuple[Any, int | None]]
        if isinstance(values, list | Linspace | Logspace):
            listed = parameter_values(values)
            indices = range(len(listed)) if isinstance(values, list) else sorted({0, len(listed) - 1})
            candidates = [(listed[i], i) for i in indices]
        elif isinstance(values, Choice):
            candidates = list(zip(values.choice, range(len(values.choice)), strict=True))
        elif isinstance(values, Uniform):
            low, high = values.uniform
            candidates = [(float(low), None), (math.nextafter(float(high), float(low)), None)]
        else:
            bounds = values.bounds or (values.normal[0],)
            candidates = [(float(bound), None) for bound in bounds]
        for value, index in candidates:
            yield {**first, path: value}, {**first_origin, path: index}


def point_problems(sweep: LoadedSweep) -> list[Problem]:
    """The problems of the points' missions (load and compile), located at the parameter value that causes each.

    A sweep of at most :data:`FULL_CHECK_POINTS` points has every point checked, and identical
    problems of several points are reported once, naming the points. A larger one has every
    value of every parameter checked, one parameter at a time (see :func:`_probes`), so that
    checking 100,000 points takes as long as checking their values; a point whose combination
    of values alone is invalid then fails when it runs, with its reason in the table.
    """
    found: dict[tuple[str, int, int, str, str], list[int]] = {}
    full = len(sweep.points) <= FULL_CHECK_POINTS
    checked = enumerate(sweep.points.with_origins()) if full else ((-1, probe) for probe in _probes(sweep))
    for index, (point, origin) in checked:
        try:
            compile_mission(load_point(sweep, point))
        except InputError as error:
            for problem in error.problems:
                located = _point_problem(sweep, point, origin, problem)
                key = (located.file, located.line, located.column, located.field, located.message)
                found.setdefault(key, []).append(index)
    problems = []
    for (file, line, column, field_text, message), indices in sorted(found.items(), key=lambda item: item[0][:3]):
        if not full:
            problems.append(Problem(file, line, column, field_text, message))
            continue
        shown = ", ".join(str(i) for i in indices[:10]) + (
            f" and {len(indices) - 10} more" if len(indices) > 10 else ""
        )
        problems.append(
            Problem(file, line, column, field_text, f"point{'s' if len(indices) > 1 else ''} {shown}: {message}")
        )
    return problems


def _point_problem(sweep: LoadedSweep, point: Point, origin: Origin, problem: Problem) -> Problem:
    """A problem of a point's mission, moved to the parameter value (or fixed override) that set it."""
    if problem.file != OVERRIDES:
        values = ", ".join(f"{path} = {_value_text(value)}" for path, value in point.items())
        return Problem(problem.file, problem.line, problem.column, problem.field, f"with {values}: {problem.message}")
    key = _override_key(problem.field, point)
    if key is None and not _override_key(problem.field, sweep.spec.overrides):
        key = next((k for k in point if f"(with {k}=" in problem.message), None)
    if key is None:
        return mission_problems(InputError([problem]), sweep.source, sweep.spec.overrides)[0]
    inner = problem.field[len(dotted(tuple(parse_path(key)))) :].lstrip(".")
    value_index = origin.get(key)
    listed = isinstance(sweep.spec.parameters[key], list) and value_index is not None
    where: FieldPath = ("parameters", key, value_index) if listed else ("parameters", key)  # type: ignore[assignment]
    message = f"{inner}: {problem.message}" if inner else problem.message
    return sweep.source.problem(where, f"{key} = {_value_text(point[key])}: {message}")


def validate_sweep(sweep: LoadedSweep) -> LoadedSweep:
    """The sweep itself when every one of its points is a valid mission (as ``uvms sweep --dry-run`` checks).

    Raises:
        InputError: every problem of every point, located at the parameter value that causes it.
    """
    problems = point_problems(sweep)
    if problems:
        raise InputError(problems)
    return sweep
