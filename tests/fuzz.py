"""Seeded mutation fuzzing of every input uvms reads: each outcome is valid or a located InputError.

The shipped missions, variants, sweeps, robot and site files and ``--set`` strings are mutated
(keys deleted and renamed, types changed, huge / tiny / negative / NaN / inf numbers, long and
unicode strings, deep nesting, alias bombs, duplicate keys, BOM, binary garbage, truncation, wrong
ids, durations needing billions of steps, hostile expressions, heightmaps, sweep sizes...). Each
case is validated as ``uvms validate`` / ``uvms sweep --dry-run`` do (load, compile, and for
sweeps every point) in a worker subprocess with a time and memory limit. Anything but "valid" or an
``InputError`` whose every problem names a file and a field or a line is a failure: a traceback,
a located-less problem, a warning, a hang, a crash, a memory blow-up.

    python -m tests.fuzz --n 5000               # a table of outcomes by kind
    python -m tests.fuzz --seed 0 --case 123    # one case, in this process, with its traceback

Cases are a pure function of ``(seed, index)``: a failure is reproduced from the two numbers.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import re
import resource
import selectors
import shutil
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parent.parent
MISSIONS = sorted((REPO / "missions").glob("*.yaml")) + sorted((REPO / "missions" / "variants").glob("*.yaml"))
SWEEPS = sorted((REPO / "missions" / "sweeps").glob("*.yaml"))
ROBOTS = {path.stem: path for path in sorted((REPO / "uvms_mission" / "data" / "robots").glob("*.yaml"))}
SITES = {path.stem: path for path in sorted((REPO / "uvms_mission" / "data" / "sites").glob("*.yaml"))}

DEFAULT_TIMEOUT = 20.0  # [s] per case; validation of a shipped file takes milliseconds
MEMORY_LIMIT = 1536 << 20  # address space of a worker [bytes]

OK_OUTCOMES = ("valid", "located")

# A billion laughs in one flow sequence: 9 levels of 9 (every anchor defined before it is used).
ALIAS_BOMB = (
    "[&l0 [x, x, x, x, x, x, x, x, x]"
    + "".join(f", &l{level} [{', '.join([f'*l{level - 1}'] * 9)}]" for level in range(1, 9))
    + "]"
)
EXPRESSIONS = (
    "-" * 6250 + "1",
    "1+" * 5000 + "1",
    "10**400",
    "(-8)**0.5",
    "9**9**9",
    "pi/0",
    "2**-2000",
    "(" * 300 + "1" + ")" * 300,
    "pi/2 +",
    "__import__('os').system('true')",
    "1" * 5000,
    "1e999",
    "pi*" * 60 + "pi",
)
STRANGE_TEXT = (
    "é",
    "名前",
    "\u202e",
    "\ud800",
    "\x00",
    "\x1b[31m",
    ":x:",
    "[red]x[/red]",
    "[/bold]",
    "../../etc",
    "/",
    ".",
    "",
    " ",
    "\n",
    "🚀",
)
HUGE = (1e308, 1.7976931348623157e308, 10**400, 2**63, 1e30, "10**400", "9**9**9", 10**20)
TINY = (1e-300, 5e-324, 1e-12, 1e-9, "1e-300", 2**-1074)
ODD_VALUES = (None, True, False, "text", 42, 1.5, [], {}, [1, 2, 3], {"a": 1}, "pi", [[1]], -0.0)
OVERRIDE_VALUES = (
    "--1",
    "{a: 1, a: 2}",
    ALIAS_BOMB,
    "[" * 100 + "]" * 100,
    "abc",
    "1e999",
    ".nan",
    "-.inf",
    "[1, 2",
    "!!python/object/apply:os.system [true]",
    '"\\ud800"',
    "\ud800",
    "10**400",
    "(-8)**0.5",
    "-" * 6250 + "1",
    "0",
    "-1",
    "1e-12",
    "~",
    "",
    "x" * 100000,
    "&a [*a]",
    "*undefined",
)


@dataclass
class Case:
    """One fuzz case: files to write in an empty folder, what to validate there, and how it was made."""

    seed: int
    index: int
    kind: str
    base: str  # the shipped file mutated, relative to the repository
    files: dict[str, bytes]
    entry: str  # the file to validate, relative to the case folder
    what: str  # mission | sweep
    overrides: list[str] = field(default_factory=list)
    note: str = ""

    @property
    def reproduce(self) -> str:
        """The command that runs this case again, in process, with its traceback."""
        return f"python -m tests.fuzz --seed {self.seed} --case {self.index}"


# ------------------------------------------------------------------------------------ mutation


Path_ = tuple[Any, ...]


def _paths(node: Any, path: Path_ = ()) -> Iterator[tuple[Path_, Any]]:
    yield path, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, (*path, key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield from _paths(value, (*path, index))


def _get(node: Any, path: Path_) -> Any:
    for part in path:
        node = node[part]
    return node


def _set(node: Any, path: Path_, value: Any) -> None:
    _get(node, path[:-1])[path[-1]] = value


def _numbers(data: Any) -> list[Path_]:
    return [p for p, v in _paths(data) if p and isinstance(v, int | float) and not isinstance(v, bool)]


def _strings(data: Any) -> list[Path_]:
    return [p for p, v in _paths(data) if p and isinstance(v, str)]


def _leaves(data: Any) -> list[Path_]:
    return [p for p, v in _paths(data) if p and not isinstance(v, dict | list)]


def _mappings(data: Any) -> list[Path_]:
    return [p for p, v in _paths(data) if isinstance(v, dict) and v]


def _typo(rng: random.Random, text: str) -> str:
    if not text:
        return "x"
    position = rng.randrange(len(text))
    choice = rng.randrange(3)
    if choice == 0:
        return text[:position] + text[position + 1 :] or "x"
    if choice == 1:
        return text[:position] + rng.choice("abcxyz_") + text[position:]
    return text[:position] + text[position:][::-1] if len(text) > 1 else text + "x"


class _Raw:
    """Text put into the dumped YAML as it is (snippets yaml.safe_dump cannot make: aliases, depth)."""

    def __init__(self) -> None:
        self.snippets: dict[str, str] = {}

    def token(self, snippet: str) -> str:
        token = f"RAWSNIPPET{len(self.snippets)}X"
        self.snippets[token] = snippet
        return token

    def dump(self, data: Any) -> str:
        text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=1000)
        for token, snippet in self.snippets.items():
            text = text.replace(token, snippet)
        return text


def _mutate_data(rng: random.Random, kind: str, data: Any, raw: _Raw) -> str:
    """Apply a structural mutation of ``kind`` to ``data`` in place; returns what was done."""
    leaves, numbers, strings, mappings = _leaves(data), _numbers(data), _strings(data), _mappings(data)
    if kind == "delete_key" and mappings:
        where = rng.choice(mappings)
        key = rng.choice(list(_get(data, where)))
        del _get(data, where)[key]
        return f"deleted {(*where, key)}"
    if kind == "rename_key" and mappings:
        where = rng.choice(mappings)
        mapping = _get(data, where)
        key = rng.choice(list(mapping))
        new = rng.choice([_typo(rng, str(key)), rng.choice(STRANGE_TEXT) or "k", "x" * 300])
        mapping[new if new not in mapping else new + "_"] = mapping.pop(key)
        return f"renamed {(*where, key)} to {new!r}"
    if kind == "change_type" and leaves + mappings:
        where = rng.choice([p for p in leaves + mappings if p])
        value = rng.choice(ODD_VALUES)
        _set(data, where, value)
        return f"{where} = {value!r}"
    pools: dict[str, tuple[Any, ...]] = {
        "huge_number": HUGE,
        "tiny_number": TINY,
        "zero": (0, 0.0, -0.0),
        "nan": (math.nan,),
        "inf": (math.inf, -math.inf),
    }
    if kind in pools and numbers:
        where = rng.choice(numbers)
        value = rng.choice(pools[kind])
        _set(data, where, value)
        return f"{where} = {value!r}"
    if kind == "negative_number" and numbers:
        where = rng.choice(numbers)
        value = -abs(_get(data, where)) or -1
        _set(data, where, rng.choice([value, -1, -1e9]))
        return f"{where} negative"
    if kind == "expression" and numbers:
        where = rng.choice(numbers)
        value = rng.choice(EXPRESSIONS)
        _set(data, where, value)
        return f"{where} = {value[:40]!r}"
    if kind == "long_string" and leaves:
        where = rng.choice(strings or leaves)
        length = rng.choice([300, 5000, 100_000])
        _set(data, where, "x" * length)
        return f"{where} = 'x' * {length}"
    if kind == "unicode_string" and leaves:
        where = rng.choice(strings or leaves)
        current = _get(data, where)
        value = rng.choice(STRANGE_TEXT)
        _set(data, where, (current + value) if isinstance(current, str) and rng.random() < 0.5 else value)
        return f"{where} with {value!r}"
    if kind == "deep_nesting" and leaves:
        where = rng.choice(leaves)
        depth = rng.choice([65, 400, 5000])
        snippet = rng.choice(
            [
                "[" * depth + "1" + "]" * depth,
                "{a: " * depth + "1" + "}" * depth,
                "{all: [" * depth + "{time_in_phase: 1}" + "]}" * depth,
            ]
        )
        _set(data, where, raw.token(snippet))
        return f"{where} nested {depth} deep"
    if kind == "alias_bomb" and leaves:
        where = rng.choice(leaves)
        _set(data, where, raw.token(ALIAS_BOMB))
        return f"{where} = billion laughs"
    if kind == "wrong_id" and strings:
        where = rng.choice(strings)
        value = _typo(rng, _get(data, where))
        _set(data, where, value)
        return f"{where} = {value!r}"
    if kind == "billions_of_steps" and isinstance(data, dict):
        simulation = data.get("simulation")
        if isinstance(simulation, dict):
            choice = rng.randrange(3)
            if choice == 0:
                simulation["dt"] = rng.choice([1e-9, 1e-12, 1e-300, 5e-324])
            elif choice == 1:
                simulation["duration"] = rng.choice([1e12, 1e300, 1.7976931348623157e308])
            else:
                simulation.update(dt=1e-9, duration=1e6, log_every=1)
            return f"simulation = {simulation}"
        if "parameters" in data:
            data["parameters"] = {"simulation.dt": [rng.choice([1e-9, 1e-12, 1e-300])]}
            return "parameters: tiny dt"
    if kind == "sweep_size" and isinstance(data, dict) and "parameters" in data:
        choice = rng.randrange(5)
        first = next(iter(data["parameters"]))
        if choice == 0:
            data["parameters"][first] = {"linspace": [0, 1, rng.choice([10**9, 10**6, 100_001, 10**30])]}
        elif choice == 1:
            data["parameters"] = {f"tasks.t{i}.gain": list(range(100)) for i in range(6)}
        elif choice == 2:
            data.update(mode="random", n=rng.choice([10**9, 10**12, -1, 0]))
            data["parameters"][first] = {"uniform": [0, 1]}
        elif choice == 3:
            data.update(mode="random", n=3, seed=rng.choice([-1, 2**64, 10**100, "x"]))
            data["parameters"][first] = {"uniform": [0, 1]}
        else:
            data["parameters"][first] = {"logspace": [0, rng.choice([400, 308, 1e308]), 3]}
        return f"sweep size {choice}"
    # Nothing of that kind to mutate: change a type instead.
    return _mutate_data(rng, "change_type", data, raw) if kind != "change_type" else "unchanged"


def _mutate_text(rng: random.Random, kind: str, text: str) -> tuple[bytes, str]:
    """A byte-level mutation of ``kind`` of a file's text."""
    content = text.encode("utf-8")
    if kind == "bom":
        return b"\xef\xbb\xbf" * rng.choice([1, 1, 2]) + content, "BOM"
    if kind == "binary_garbage":
        garbage = rng.randbytes(rng.choice([1, 16, 256, 4096]))
        if rng.random() < 0.2:
            return garbage, "only garbage"
        position = rng.randrange(len(content) + 1)
        return content[:position] + garbage + content[position:], f"garbage at {position}"
    if kind == "truncation":
        position = rng.randrange(len(content))
        return content[:position], f"cut at {position}"
    if kind == "latin1":
        accented = re.sub(r"(description: \"?)", r"\1Évaluée à ", text, count=1)
        if accented == text:
            accented = "# É\n" + text
        return accented.encode("latin-1", "replace"), "latin-1"
    if kind == "duplicate_key":
        lines = text.splitlines(keepends=True)
        candidates = [i for i, line in enumerate(lines) if re.match(r"^\s*[A-Za-z_][\w.]*:\s", line)]
        if candidates:
            index = rng.choice(candidates)
            lines.insert(index + 1, lines[index])
            return "".join(lines).encode("utf-8"), f"line {index + 1} twice"
    return content, "unchanged"


TEXT_KINDS = ("bom", "binary_garbage", "truncation", "latin1", "duplicate_key")
DATA_KINDS = (
    "delete_key",
    "rename_key",
    "change_type",
    "huge_number",
    "tiny_number",
    "negative_number",
    "zero",
    "nan",
    "inf",
    "expression",
    "long_string",
    "unicode_string",
    "deep_nesting",
    "alias_bomb",
    "wrong_id",
    "billions_of_steps",
)
SPECIAL_KINDS = ("override", "heightmap", "sweep_size", "file_type")
KINDS = DATA_KINDS + TEXT_KINDS + SPECIAL_KINDS


def _override_case(rng: random.Random, mission: Path) -> tuple[list[str], str]:
    data = yaml.safe_load(mission.read_text(encoding="utf-8"))
    paths = [".".join(str(part) for part in path) for path in _leaves(data) + _mappings(data) if path]
    overrides = []
    for _ in range(rng.choice([1, 1, 2, 3])):
        choice = rng.randrange(6)
        if choice == 0:
            path = rng.choice(paths)
        elif choice == 1:
            path = rng.choice(paths) + "." + rng.choice(["x", "0", "99", "1.2", "²"])
        elif choice == 2:
            path = rng.choice(["tasks.nope.gain", "hierarchy.2", "hierarchy.99", "name", "tasks.x.joints.1"])
        elif choice == 3:
            path = rng.choice(["", ".", "a..b", "=", " " * 3, ".".join(["a"] * 100)])
        else:
            path = rng.choice(paths)
        value = rng.choice(OVERRIDE_VALUES) if choice != 5 else _typo(rng, "landing")
        overrides.append(path if rng.random() < 0.05 else f"{path}={value}")
    return overrides, "; ".join(o[:60] for o in overrides)


def _heightmap_case(rng: random.Random, site: dict[str, Any]) -> tuple[dict[str, bytes], str]:
    grids = {
        "empty": b"",
        "comments": b"# nothing\n\n",
        "nan": b"1,2\nnan,2\n",
        "ragged": b"1,2,3\n1,2\n",
        "text": b"1,2\n3,secret\n",
        "binary": rng.randbytes(64),
        "latin1": "1,2\n3,é\n".encode("latin-1"),
        "big": b"".join([b",".join([b"1"] * 1100) + b"\n"] * 1000),
        "good": b"-31,-31.5\n-31.2,-31\n",
    }
    name = rng.choice([*grids, "/dev/zero", "/dev/null", ".", "missing.csv", "x" * 300 + ".csv"])
    files = {}
    if name in grids:
        files["grid.csv"] = grids[name]
        file = "grid.csv"
    else:
        file = name
    spacing = rng.choice([[1, 1], [1, 1], [math.nan, 1], [0, 1], [-1, 1], [math.inf, 1], [1e-300, 1e-300]])
    site["seafloor"] = {"type": "heightmap", "file": file, "origin": [0, 0], "spacing": spacing}
    return files, f"heightmap {name}, spacing {spacing}"


def make_case(seed: int, index: int) -> Case:
    """The fuzz case ``index`` of ``seed``: kinds in turn, everything else drawn from a seeded generator."""
    rng = random.Random(seed * 1_000_003 + index)
    kind = KINDS[index % len(KINDS)]
    family = rng.choices(["mission", "sweep", "robot", "site"], weights=[5, 2, 2, 2])[0]
    if kind == "override":
        family = "mission"
    if kind == "sweep_size":
        family = "sweep"
    if kind == "heightmap":
        family = "site"
    if kind == "billions_of_steps" and family in ("robot", "site"):
        family = "mission"
    mission = rng.choice(MISSIONS)
    mission_text = mission.read_text(encoding="utf-8")
    files: dict[str, bytes] = {}
    overrides: list[str] = []
    raw = _Raw()

    def mutated(text: str) -> tuple[bytes, str]:
        if kind in TEXT_KINDS:
            return _mutate_text(rng, kind, text)
        data = yaml.safe_load(text)
        note = _mutate_data(rng, kind, data, raw)
        return raw.dump(data).encode("utf-8", "surrogatepass"), note

    if kind == "file_type":
        target = rng.choice(["/dev/zero", "/dev/null", "/dev/urandom", "/", ".", "x" * 300, "a\x00b", ""])
        field_name = rng.choice(["robot", "environment"])
        line = f"{field_name}: {json.dumps(target)}"
        text = re.sub(rf"(?m)^{field_name}: .*$", lambda _: line, mission_text)
        files["mission.yaml"] = text.encode("utf-8")
        note = f"{field_name}: {target!r}"
        return Case(seed, index, kind, _relative(mission), files, "mission.yaml", "mission", [], note)
    if kind == "override":
        overrides, note = _override_case(rng, mission)
        files["mission.yaml"] = mission_text.encode("utf-8")
        return Case(seed, index, kind, _relative(mission), files, "mission.yaml", "mission", overrides, note)
    if family == "sweep":
        sweep = rng.choice(SWEEPS)
        data = yaml.safe_load(sweep.read_text(encoding="utf-8"))
        base_mission = sweep.parent / data["mission"]
        files[Path(data["mission"]).name] = base_mission.read_bytes()
        content, note = mutated(sweep.read_text(encoding="utf-8"))
        files["sweeps/sweep.yaml"] = content
        return Case(seed, index, kind, _relative(sweep), files, "sweeps/sweep.yaml", "sweep", [], note)
    data = yaml.safe_load(mission_text)
    if family == "mission":
        content, note = mutated(mission_text)
        files["mission.yaml"] = content
        return Case(seed, index, kind, _relative(mission), files, "mission.yaml", "mission", [], note)
    if family == "robot":
        robot = ROBOTS[data["robot"]]
        content, note = mutated(robot.read_text(encoding="utf-8"))
        files["robot.yaml"] = content
        text = re.sub(r"(?m)^robot: .*$", "robot: robot.yaml", mission_text)
        files["mission.yaml"] = text.encode("utf-8")
        return Case(seed, index, kind, _relative(robot), files, "mission.yaml", "mission", [], note)
    site_path = SITES[data["environment"]]
    if kind == "heightmap":
        site = yaml.safe_load(site_path.read_text(encoding="utf-8"))
        files, note = _heightmap_case(rng, site)
        content = yaml.safe_dump(site, sort_keys=False).encode("utf-8")
    else:
        content, note = mutated(site_path.read_text(encoding="utf-8"))
    files["site.yaml"] = content
    text = re.sub(r"(?m)^environment: .*$", "environment: site.yaml", mission_text)
    files["mission.yaml"] = text.encode("utf-8")
    return Case(seed, index, kind, _relative(site_path), files, "mission.yaml", "mission", [], note)


def _relative(path: Path) -> str:
    return str(path.relative_to(REPO))


def write_case(case: Case, folder: Path) -> Path:
    """Write the case's files under ``folder``; returns the file to validate."""
    for name, content in case.files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content)
    return folder / case.entry


# ---------------------------------------------------------------------------------- validation


def _located(problem: Any) -> bool:
    return bool(problem.file) and (problem.line > 0 or bool(problem.field))


def validate(entry: Path, what: str, overrides: list[str]) -> tuple[str, str]:
    """Validate one input as the CLI does; ``(outcome, detail)``.

    Outcomes: ``valid``, ``located`` (an InputError, every problem located), ``unlocated`` (an
    InputError with a problem that names no field and no line), ``warning`` (something warned),
    ``error`` (any other exception: what would be a traceback).
    """
    from uvms_mission.errors import InputError
    from uvms_mission.formats.mission.compile import compile_mission
    from uvms_mission.formats.mission.loader import load_mission
    from uvms_mission.sweep import load_sweep, validate_sweep

    if what == "crash":  # the harness's own test: a worker that dies
        os.abort()
    if what == "hang":  # ... and one that never answers
        time.sleep(3600)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if what == "sweep":
                validate_sweep(load_sweep(entry))
            else:
                compile_mission(load_mission(entry, overrides))
        except InputError as error:
            unlocated = [str(problem) for problem in error.problems if not _located(problem)]
            if unlocated:
                outcome, detail = "unlocated", unlocated[0]
            else:
                outcome, detail = "located", str(error.problems[0]) if error.problems else "no problem listed"
            if not error.problems:
                outcome = "unlocated"
        except Exception as error:  # everything else would reach the user as a traceback
            outcome = "error"
            frames = traceback.extract_tb(error.__traceback__)[-4:]
            where = " <- ".join(f"{Path(frame.filename).name}:{frame.lineno}" for frame in reversed(frames))
            detail = f"{type(error).__name__}: {error}"[:300] + " | " + where
        else:
            outcome, detail = "valid", ""
    if caught and outcome in OK_OUTCOMES:
        warning = caught[0]
        outcome, detail = "warning", f"{warning.category.__name__}: {warning.message} ({Path(warning.filename).name})"
    return outcome, detail[:500]


def _worker() -> None:
    """Validate cases read as JSON lines on stdin; one JSON line per case on stdout."""
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    sys.setrecursionlimit(3000)
    # Import once, before the first case's clock starts.
    import uvms_mission.formats.mission.compile
    import uvms_mission.sweep  # noqa: F401

    out = sys.stdout
    out.write("ready\n")
    out.flush()
    for line in sys.stdin:
        request = json.loads(line)
        outcome, detail = validate(Path(request["entry"]), request["what"], request["overrides"])
        out.write(json.dumps({"index": request["index"], "outcome": outcome, "detail": detail}) + "\n")
        out.flush()


# ------------------------------------------------------------------------------------- the run


@dataclass
class Result:
    """The outcome of one case."""

    case: Case
    outcome: str
    detail: str
    seconds: float

    @property
    def failed(self) -> bool:
        """Anything but valid or a located input error."""
        return self.outcome not in OK_OUTCOMES


@dataclass
class Report:
    """The outcomes of a fuzz run."""

    seed: int
    results: list[Result]
    seconds: float

    @property
    def failures(self) -> list[Result]:
        """The failed cases."""
        return [result for result in self.results if result.failed]

    def table(self) -> str:
        """Outcomes by kind, as text."""
        outcomes = ["valid", "located", "unlocated", "error", "warning", "hang", "crash"]
        counts = Counter((result.case.kind, result.outcome) for result in self.results)
        width = max(len(kind) for kind in KINDS)
        lines = [f"{'kind':{width}}  " + "  ".join(f"{name:>9}" for name in outcomes)]
        for kind in KINDS:
            lines.append(f"{kind:{width}}  " + "  ".join(f"{counts[kind, name]:9d}" for name in outcomes))
        totals = Counter(result.outcome for result in self.results)
        lines.append(f"{'total':{width}}  " + "  ".join(f"{totals[name]:9d}" for name in outcomes))
        slowest = max(self.results, key=lambda result: result.seconds, default=None)
        if slowest is not None:
            lines.append(
                f"{len(self.results)} cases, seed {self.seed}, {self.seconds:.0f} s; slowest case "
                f"{slowest.seconds:.2f} s ({slowest.case.kind}, index {slowest.case.index})"
            )
        return "\n".join(lines)

    def describe_failures(self) -> str:
        """One paragraph per failure, with the command that reproduces it."""
        return "\n".join(
            f"{r.outcome}: {r.detail}\n  kind {r.case.kind} of {r.case.base} ({r.case.note[:120]!r})\n"
            f"  reproduce: {r.case.reproduce}"
            for r in self.failures
        )


class _Worker:
    """A long-lived validation subprocess (its memory limited); replaced when it hangs or dies."""

    def __init__(self, folder: Path) -> None:
        self.stderr = tempfile.TemporaryFile()  # noqa: SIM115  (closed in stop())
        self.process = subprocess.Popen(
            [sys.executable, "-m", "tests.fuzz", "--worker"],
            cwd=REPO,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.stderr,
            text=True,
            env={**os.environ, "PYTHONWARNINGS": "default"},
        )
        self.folder = folder
        self.case: Case | None = None
        self.started = 0.0
        assert self.process.stdout is not None
        ready = self.process.stdout.readline()
        if ready.strip() != "ready":
            self.stderr.seek(0)
            raise RuntimeError(f"fuzz worker did not start: {self.stderr.read().decode(errors='replace')[-2000:]}")

    def send(self, case: Case) -> None:
        case_dir = self.folder / f"case-{case.index}"
        shutil.rmtree(case_dir, ignore_errors=True)
        entry = write_case(case, case_dir)
        request = {"index": case.index, "entry": str(entry), "what": case.what, "overrides": case.overrides}
        assert self.process.stdin is not None
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()
        self.case, self.started = case, time.monotonic()

    def finish(self) -> Case:
        case, self.case = self.case, None
        assert case is not None
        shutil.rmtree(self.folder / f"case-{case.index}", ignore_errors=True)
        return case

    def last_words(self) -> str:
        self.stderr.seek(0)
        lines = self.stderr.read().decode(errors="replace").strip().splitlines()
        return lines[-1] if lines else "(nothing on stderr)"

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()
        self.stderr.close()


def run_fuzz(
    n: int,
    seed: int = 0,
    workers: int = 2,
    timeout: float = DEFAULT_TIMEOUT,
    folder: Path | None = None,
    on_result: Callable[[Result], None] | None = None,
) -> Report:
    """Run cases ``0..n-1`` of ``seed`` on a pool of worker subprocesses.

    A case that does not answer within ``timeout`` seconds is a hang (its worker is killed and
    replaced); a worker that dies is a crash.
    """
    started = time.monotonic()
    owned = folder is None
    folder = Path(tempfile.mkdtemp(prefix="uvms-fuzz-")) if folder is None else folder
    pending = list(range(n - 1, -1, -1))  # indices; each case is made when a worker takes it
    results: list[Result] = []
    pool = [_Worker(folder) for _ in range(min(workers, max(n, 1)))]
    selector = selectors.DefaultSelector()

    def record(worker: _Worker, outcome: str, detail: str) -> None:
        seconds = time.monotonic() - worker.started
        result = Result(worker.finish(), outcome, detail, seconds)
        results.append(result)
        if on_result is not None:
            on_result(result)

    def replace(worker: _Worker) -> _Worker:
        selector.unregister(worker.process.stdout)
        worker.stop()
        starting = time.monotonic()
        fresh = _Worker(folder)
        selector.register(fresh.process.stdout, selectors.EVENT_READ, fresh)
        # The other workers' cases are not to blame for the time a new worker takes to start.
        for other in pool:
            if other is not worker and other.case is not None:
                other.started += time.monotonic() - starting
        return fresh

    try:
        for worker in pool:
            selector.register(worker.process.stdout, selectors.EVENT_READ, worker)
        while pending or any(worker.case is not None for worker in pool):
            for worker in pool:
                if worker.case is None and pending:
                    worker.send(make_case(seed, pending.pop()))
            busy = [worker for worker in pool if worker.case is not None]
            wait = max(0.0, min(worker.started + timeout for worker in busy) - time.monotonic())
            for key, _ in selector.select(timeout=wait):
                worker = key.data
                line = worker.process.stdout.readline()
                if line:
                    answer = json.loads(line)
                    record(worker, answer["outcome"], answer["detail"])
                else:
                    worker.process.wait()
                    record(worker, "crash", f"worker exited with {worker.process.returncode}: {worker.last_words()}")
                    pool[pool.index(worker)] = replace(worker)
            now = time.monotonic()
            for position, worker in enumerate(pool):
                if worker.case is not None and now - worker.started > timeout:
                    record(worker, "hang", f"no answer within {timeout:.0f} s")
                    pool[position] = replace(worker)
    finally:
        for worker in pool:
            worker.stop()
        selector.close()
        if owned:
            shutil.rmtree(folder, ignore_errors=True)
    results.sort(key=lambda result: result.case.index)
    return Report(seed, results, time.monotonic() - started)


def _run_one(seed: int, index: int, keep: Path | None) -> int:
    case = make_case(seed, index)
    folder = keep or Path(tempfile.mkdtemp(prefix="uvms-fuzz-case-"))
    entry = write_case(case, folder)
    print(ascii(f"case {index} of seed {seed}: kind {case.kind} of {case.base}: {case.note}")[1:-1])
    print(f"files in {folder}; validating {entry}" + (f" with --set {case.overrides!a}" if case.overrides else ""))
    outcome, detail = validate(entry, case.what, case.overrides)
    print(ascii(f"{outcome}: {detail}")[1:-1])
    if outcome == "error":  # again, without catching, for the whole traceback
        from uvms_mission.formats.mission.compile import compile_mission
        from uvms_mission.formats.mission.loader import load_mission
        from uvms_mission.sweep import load_sweep, validate_sweep

        if case.what == "sweep":
            validate_sweep(load_sweep(entry))
        else:
            compile_mission(load_mission(entry, case.overrides))
    if keep is None:
        shutil.rmtree(folder, ignore_errors=True)
    return 0 if outcome in OK_OUTCOMES else 1


def main(argv: list[str] | None = None) -> int:
    """``python -m tests.fuzz``: run a fuzz campaign and print its table, or reproduce one case."""
    parser = argparse.ArgumentParser(prog="python -m tests.fuzz", description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=500, help="number of cases")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, help="seconds per case")
    parser.add_argument("--case", type=int, help="run this one case in this process")
    parser.add_argument("--keep", type=Path, help="with --case: write its files here and keep them")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    arguments = parser.parse_args(argv)
    if arguments.worker:
        _worker()
        return 0
    if arguments.case is not None:
        return _run_one(arguments.seed, arguments.case, arguments.keep)
    report = run_fuzz(arguments.n, arguments.seed, arguments.workers, arguments.timeout)
    print(report.table())
    if report.failures:
        print()
        print(report.describe_failures())
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
