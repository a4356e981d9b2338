"""The example missions and sweeps shipped in the package, found by name.

They are the repository's ``missions/`` folder (missions, ``variants/``, ``sweeps/``, ``studies/``), installed
as ``uvms_mission/data/missions`` with the JSON Schemas beside them in ``data/schemas``, so the
relative references they hold (``$schema=../schemas/...``, a sweep's ``mission: ../ex3.yaml``)
resolve in an installed package as in a checkout.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from uvms_mission.base.files import write_text_atomic
from uvms_mission.errors import InputError, OutputExistsError, Problem, UnknownNameError

EXAMPLES_DIR = Path(__file__).parent.parent / "data" / "missions"
SCHEMAS_DIR = Path(__file__).parent.parent / "data" / "schemas"

MISSION = "mission"
VARIANT = "variant"
SWEEP = "sweep"
STUDY = "study"
_KIND_DIRS = {MISSION: ".", VARIANT: "variants", SWEEP: "sweeps", STUDY: "studies"}
_SCHEMA_COMMENT = re.compile(r"^#\s*yaml-language-server:\s*\$schema=(\S+)\s*$")
_NAME_LINE = re.compile(r"^name:.*$", re.MULTILINE)


@dataclass(frozen=True)
class Example:
    """One shipped example.

    Attributes:
        name: its file name without ``.yaml`` (``ex3``, ``ex3_tool_only``, ``ex3_alignment_gain``).
        kind: ``mission``, ``variant`` (a mission that changes one thing of another), ``sweep`` or ``study``.
        path: the file.
        description: the first sentence of its comment header.
    """

    name: str
    kind: str
    path: Path
    description: str

    @property
    def is_mission(self) -> bool:
        """A mission (or variant) that ``uvms run`` takes, as opposed to a sweep or a study."""
        return self.kind not in (SWEEP, STUDY)


def header_description(text: str) -> str:
    """The first sentence of a YAML file's leading comment block (the ``$schema`` line skipped)."""
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        if _SCHEMA_COMMENT.match(line):
            continue
        lines.append(line.lstrip("#").strip())
        if lines[-1].endswith("."):
            break
    return " ".join(lines)


def examples() -> list[Example]:
    """Every shipped example: missions, then variants, sweeps and studies, each by name."""
    found = []
    for kind, folder in _KIND_DIRS.items():
        for path in sorted((EXAMPLES_DIR / folder).glob("*.yaml")):
            found.append(Example(path.stem, kind, path, header_description(path.read_text(encoding="utf-8"))))
    return found


def find_example(name: str, missions: bool = True) -> Example:
    """The shipped mission (or sweep) called ``name`` (``ex3``, ``ex3.yaml``, ``variants/ex3_tool_only``).

    Args:
        name: the example's name, with or without ``.yaml`` or its folder.
        missions: look among missions and variants (true) or among sweeps and studies (false).

    Raises:
        UnknownNameError: no such example; the message lists the valid names.
    """
    wanted = name.removesuffix(".yaml")
    candidates = [example for example in examples() if example.is_mission == missions]
    for example in candidates:
        if wanted in (example.name, example.path.relative_to(EXAMPLES_DIR).with_suffix("").as_posix()):
            return example
    kind = "example mission" if missions else "example sweep or study"
    raise UnknownNameError(kind, name, [e.name for e in candidates])


def resolve_input(argument: Path, missions: bool = True) -> tuple[Path, Example | None]:
    """The file a command line argument names: an existing file, else a shipped example of that name.

    Returns:
        ``(path, example)``: ``example`` is None when ``argument`` is used as a path (a file, or
        a path into a folder: the caller then reports what is wrong with it).

    Raises:
        InputError: a bare name (``ex9``) that is neither a file here nor an example; the message
            lists the examples.
    """
    try:
        if argument.is_file():
            return argument, None
    except OSError:  # a name the file system cannot look up (too long): the loader reports it
        return argument, None
    try:
        example = find_example(str(argument), missions)
    except UnknownNameError as error:
        if argument.parent != Path(".") or argument.suffix not in ("", ".yaml"):
            return argument, None
        message = f"no such file, nor a shipped example of that name; valid examples: {', '.join(error.choices)}"
        raise InputError([Problem(str(argument), 0, 0, "", message)]) from None
    return example.path, example


def _yaml_scalar(text: str) -> str:
    """``text`` as a YAML scalar that reads back as the same string."""
    return text if yaml.safe_load(f"name: {text}") == {"name": text} else json.dumps(text)


def new_mission_text(example: Example, path: Path) -> str:
    """The text of the new mission file ``path`` started from a shipped example.

    The example's comments are kept; the ``$schema`` comment points at the installed schema (the
    new file lives elsewhere, so its relative path would not resolve) and ``name`` is the file's stem.
    """
    name = path.stem
    lines = example.path.read_text(encoding="utf-8").splitlines(keepends=True)
    schema_line = 0 if lines and _SCHEMA_COMMENT.match(lines[0].rstrip("\n")) else None
    schema = (SCHEMAS_DIR / "mission.schema.json").resolve()
    intro = [
        f"# yaml-language-server: $schema={schema}\n",
        f"# Started from the shipped example {example.name} (uvms new {path.with_suffix('')} --from {example.name}).\n",
        f"# Check it with `uvms validate {path}`, run it with `uvms run {path}`;\n",
        "# `uvms tasks` lists the task types and their parameters.\n",
    ]
    body = "".join(lines[1:] if schema_line == 0 else lines)
    body, count = _NAME_LINE.subn(f"name: {_yaml_scalar(name)}", body, count=1)
    if count == 0:
        body = f"name: {_yaml_scalar(name)}\n" + body
    return "".join(intro) + body


def write_new_mission(target: str | Path, template: str) -> Path:
    """Write a new mission file started from the shipped example ``template``; never overwrites.

    Args:
        target: the new file (``.yaml`` is added when missing); its stem becomes the mission's name.
        template: the example's name (``uvms examples`` lists them).

    Returns:
        The file written.

    Raises:
        UnknownNameError: ``template`` is not a shipped mission.
        OutputExistsError: the file exists.
    """
    path = Path(target)
    if path.suffix != ".yaml":
        path = path.with_name(path.name + ".yaml")
    example = find_example(template, missions=True)
    if path.exists():
        raise OutputExistsError(f"{path} already exists; choose another name")
    return write_text_atomic(path, new_mission_text(example, path))
