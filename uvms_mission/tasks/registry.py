"""The task registry: every task type, built in or from a plug-in, by its YAML ``type`` name.

Built-in types are the modules listed in :data:`BUILTIN_MODULES` (adding one is one new module
and one line here). Other packages add types through the entry-point group
``uvms_mission.tasks``: each entry point names a :class:`~uvms_mission.tasks.task.Task` subclass
(``my_package.my_module:MyTask``). Code can also call :func:`register` directly. A plug-in that
fails to load is recorded in :func:`plugin_failures` (one line each) and everything else works.

The mission schema, ``uvms tasks``, the JSON Schema, units, scene entries, the compiled
measurements the step loop is given (one unit per type, :mod:`uvms_mission.simulation.parts`) and the checks
in the test suite are all derived from this registry.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Mapping
from dataclasses import dataclass, fields, is_dataclass
from typing import Any

from uvms_mission.base.jit import as_kernel
from uvms_mission.errors import UnknownNameError, UvmsMissionError
from uvms_mission.models.kinematics import needs_read_by
from uvms_mission.tasks.forms import TaskArgumentError, parameter_fields
from uvms_mission.tasks.task import ALL_COMMON_FIELDS, Task, measure_signature

ENTRY_POINT_GROUP = "uvms_mission.tasks"
BUILTIN_SOURCE = "uvms-mission"
BUILTIN_MODULES = (
    "vehicle_position",
    "vehicle_orientation",
    "horizontal_attitude",
    "minimum_altitude",
    "altitude",
    "alignment",
    "tool_position",
    "tool_orientation",
    "vehicle_null_velocity",
    "vehicle_velocity",
    "joint_limits",
    "manipulability",
    "preferred_shape",
)


class TaskDeclarationError(UvmsMissionError):
    """A task type's declaration is incomplete or clashes with a registered one."""


@dataclass(frozen=True)
class RegisteredType:
    """A task type in the registry.

    Attributes:
        cls: the task class (its declaration).
        source: ``uvms-mission`` for built-in types, else the distribution (or module) it comes from.
    """

    cls: type[Task]
    source: str

    @property
    def name(self) -> str:
        """The YAML ``type``."""
        return self.cls.name

    @property
    def builtin(self) -> bool:
        """Whether the type ships with uvms-mission."""
        return self.source == BUILTIN_SOURCE


_registry: dict[str, RegisteredType] = {}
_failures: dict[str, str] = {}  # entry-point name -> why it failed to load ("ModuleNotFoundError: ...")
_loaded = {"builtins": False, "plugins": False}
_version = [0]


def check_declaration(cls: Any) -> None:
    """Check that ``cls`` declares a task type completely.

    Raises:
        TaskDeclarationError: what is missing or wrong.
    """
    if not (inspect.isclass(cls) and issubclass(cls, Task)):
        raise TaskDeclarationError(f"{cls!r} is not a subclass of uvms_mission.tasks.Task")
    for attribute in ("name", "summary", "unit"):
        if not isinstance(getattr(cls, attribute, None), str) or not getattr(cls, attribute):
            raise TaskDeclarationError(f"{cls.__name__} declares no {attribute} (a non-empty string)")
    if not cls.name.isidentifier() or cls.name != cls.name.lower():
        raise TaskDeclarationError(f"{cls.__name__}.name {cls.name!r} must be a lower-case identifier")
    if not is_dataclass(cls.Parameters):
        raise TaskDeclarationError(f"{cls.__name__}.Parameters must be a dataclass")
    clash = {field.name for field in fields(cls.Parameters)} & ({"type"} | set(cls.common_fields))
    if clash:
        raise TaskDeclarationError(f"{cls.__name__}.Parameters redefines common fields: {', '.join(sorted(clash))}")
    # A field reads as an attribute of the task: it may not hide one of the base's.
    hidden = {field.name for field in fields(cls.Parameters)} & (set(dir(Task)) | {"parameters", "gain"})
    if hidden:
        raise TaskDeclarationError(f"{cls.__name__}.Parameters uses names of Task: {', '.join(sorted(hidden))}")
    try:
        parameter_fields(cls.Parameters)
    except TaskArgumentError as error:
        raise TaskDeclarationError(str(error)) from None
    unknown = set(cls.defaults) - set(ALL_COMMON_FIELDS)
    if unknown:
        raise TaskDeclarationError(f"{cls.__name__}.defaults names unknown fields: {', '.join(sorted(unknown))}")
    if inspect.isabstract(cls):
        missing = ", ".join(sorted(cls.__abstractmethods__))
        raise TaskDeclarationError(f"{cls.__name__} does not implement: {missing}")


def register(cls: type[Task], source: str | None = None) -> type[Task]:
    """Add a task type to the registry (usable as a class decorator).

    Args:
        cls: the task class.
        source: where it comes from (default: its module).

    Returns:
        ``cls``.

    Raises:
        TaskDeclarationError: an incomplete declaration, or a name already taken by another class.
    """
    check_declaration(cls)
    existing = _registry.get(cls.name)
    if existing is not None and existing.cls is not cls:
        raise TaskDeclarationError(
            f"task type {cls.name!r} is already registered by {existing.source} ({existing.cls.__qualname__})"
        )
    if cls.compiled is not None:
        # Every compiled measurement is a unit of one signature: the step loop calls it through a
        # function pointer, so a new type compiles only its own kernel.
        cls.compiled = as_kernel(cls.compiled, measure_signature)
    # What the measurement reads is what the step computes for it, whatever ``needs`` says: a part
    # read but not declared would be stale or zero, silently.
    cls.needs = cls.needs | needs_read_by(cls.compiled, cls.measure, owner=cls)
    _registry[cls.name] = RegisteredType(cls, source or cls.__module__)
    _version[0] += 1
    return cls


def unregister(name: str) -> None:
    """Remove a task type (plug-in tests; built-in types stay)."""
    entry = _registry.get(name)
    if entry is not None and not entry.builtin:
        del _registry[name]
        _version[0] += 1


def _load_builtins() -> None:
    if _loaded["builtins"]:
        return
    _loaded["builtins"] = True
    for module_name in BUILTIN_MODULES:
        module = importlib.import_module(f"uvms_mission.tasks.{module_name}")
        declared = [
            value
            for value in vars(module).values()
            if inspect.isclass(value)
            and issubclass(value, Task)
            and value.__module__ == module.__name__
            and not inspect.isabstract(value)  # a base that types of the module share
        ]
        for cls in declared:
            register(cls, BUILTIN_SOURCE)


def _load_plugins() -> None:
    if _loaded["plugins"]:
        return
    _loaded["plugins"] = True
    from importlib.metadata import entry_points  # only when a plug-in is looked for

    for entry in entry_points(group=ENTRY_POINT_GROUP):
        distribution = entry.dist.name if entry.dist is not None else entry.module
        try:
            register(entry.load(), distribution)
        except Exception as error:  # a broken plug-in must not take the others down
            _failures[entry.name] = f"{type(error).__name__}: {error}".replace("\n", " ")


def registered(include_plugins: bool = True) -> Mapping[str, RegisteredType]:
    """Every registered task type by name: built-in first, then plug-ins, in registration order.

    Args:
        include_plugins: also load the entry-point plug-ins (built-in types and types registered
            by :func:`register` are always included).
    """
    _load_builtins()
    if include_plugins:
        _load_plugins()
        return dict(_registry)
    return {name: entry for name, entry in _registry.items() if entry.builtin}


def task_types(include_plugins: bool = True) -> dict[str, type[Task]]:
    """Task classes by YAML ``type``."""
    return {name: entry.cls for name, entry in registered(include_plugins).items()}


def task_class(type_name: str) -> type[Task]:
    """The task class registered under a YAML ``type``.

    Raises:
        UnknownNameError: an unknown type; the message lists the registered ones.
    """
    types_by_name = task_types()
    try:
        return types_by_name[type_name]
    except KeyError:
        raise UnknownNameError("task type", type_name, list(types_by_name)) from None


def plugin_failures() -> list[str]:
    """One line per plug-in that failed to load (``plug-in NAME: error``)."""
    return [f"plug-in {name}: {reason}" for name, reason in failed_plugins().items()]


def failed_plugins() -> dict[str, str]:
    """The plug-ins that failed to load: entry-point name (by convention the type's name) -> why."""
    registered()
    return dict(_failures)


def version() -> int:
    """A number that changes whenever the registry does (for caches derived from it)."""
    registered()
    return _version[0]
