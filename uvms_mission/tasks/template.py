"""A new task-type plug-in package to start from (``uvms new --task NAME``).

The package holds one compiled task type (the vehicle origin held at a world depth), its entry
point, and a test that runs :func:`uvms_mission.testing.check_task_type` on it: it installs with
``pip install -e`` and passes its checks as written, and every name in it is the new type's.
"""

from __future__ import annotations

import re
from pathlib import Path

from uvms_mission.base.files import write_text_atomic
from uvms_mission.errors import InputError, OutputExistsError, Problem

PYPROJECT = """[build-system]
requires = ["setuptools>=77"]
build-backend = "setuptools.build_meta"

[project]
name = "{distribution}"
version = "0.1.0"
description = "The {name} task type for uvms-mission"
requires-python = ">=3.11"
dependencies = ["uvms-mission"]

[project.optional-dependencies]
test = ["pytest>=8"]

[project.entry-points."uvms_mission.tasks"]
{name} = "{package}.task:{cls}"

[tool.setuptools]
packages = ["{package}"]
"""

MODULE = '''"""``{name}``: the vehicle origin at a world depth (a compiled task type; edit it into yours).

Control variable: the vehicle's world z [m]. Jacobian ``J = [0, (vRw k)^T, 0]``: the world
vertical speed of the vehicle from its body velocity (columns ``[qdot (n), v (3), omega (3)]``).
Error ``depth - z``; value ``|depth - z|`` [m]. See docs/plugins.md of uvms-mission for the
contract: the declaration, the snapshot's parts and frames, ``needs``, and the checks.
"""

from dataclasses import dataclass

import numpy as np

from uvms_mission.tasks import Task, kernel, parameter, slots, value_of


@dataclass(frozen=True)
class {cls}Parameters:
    """Parameters of ``{name}`` (each written once: construction, checks and packing derive from it)."""

    depth: float = parameter("world z to hold [m] (z up: negative below the surface)")


SLOTS = slots({cls}Parameters)  # where the measurement finds each parameter


@kernel
def measure(snapshot, parameters, integers, J, out, bounded):
    """Fill the row (see the module docstring)."""
    n = snapshot.q.size
    for j in range(3):
        J[0, n + j] = snapshot.vRw[j, 2]
    error = value_of(parameters, SLOTS.depth) - snapshot.position_vehicle_in_world[2]
    out[0] = error
    bounded[0] = abs(error)
    return abs(error), True


class {cls}(Task):
    """The vehicle origin at a world depth."""

    name = "{name}"
    summary = "vehicle origin at a world depth (1 row)"
    unit = "m"
    Parameters = {cls}Parameters
    compiled = measure
    rows = 1

    @classmethod
    def example(cls, robot):
        return cls(depth=-30.0)

    def control_variable(self, kinematics):
        return np.array([kinematics.position_vehicle_in_world[2]])
'''

TEST = """from uvms_mission.testing import check_task_type

from {package}.task import {cls}


def test_{name}_passes_the_checks_every_task_type_passes():
    check_task_type({cls})
"""

README = """# {distribution}

The `{name}` task type for uvms-mission. Install and test:

```bash
pip install -e '.[test]' && python -m pytest -q
```

`uvms tasks {name}` then shows it, and missions use it as `{{type: {name}, depth: -34}}`.
"""


def _class_name(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


def write_task_package(name: str, directory: str | Path = ".") -> Path:
    """Write the plug-in package ``uvms-NAME`` for a new task type ``NAME`` below ``directory``.

    Args:
        name: the new type's YAML ``type`` (a lower-case identifier).
        directory: where the package folder is made.

    Returns:
        The package folder.

    Raises:
        InputError: ``name`` is not a lower-case identifier.
        OutputExistsError: the folder exists.
    """
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
        raise InputError([Problem("--task", 0, 0, "", f"{name!r} is not a lower-case identifier (a-z, 0-9, _)")])
    distribution = f"uvms-{name.replace('_', '-')}"
    root = Path(directory) / distribution
    if root.exists():
        raise OutputExistsError(f"{root} already exists; choose another name")
    names = {"name": name, "distribution": distribution, "package": f"uvms_{name}", "cls": _class_name(name)}
    files = {
        root / "pyproject.toml": PYPROJECT,
        root / "README.md": README,
        root / names["package"] / "__init__.py": f'"""The {name} task type for uvms-mission."""\n',
        root / names["package"] / "task.py": MODULE,
        root / "tests" / f"test_{name}.py": TEST,
    }
    for path, template in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, template.format(**names))
    return root
