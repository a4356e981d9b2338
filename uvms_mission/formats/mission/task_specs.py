"""The mission file's task definitions, derived from the task types' declarations.

Each registered task type (:mod:`uvms_mission.tasks.registry`) gets a pydantic model built from
its declaration: ``type``, the common parameters it uses with its own defaults, and its own
``Parameters`` dataclass, every ``float`` accepting arithmetic with ``pi`` (``pi/2``). A task in
a mission file is validated by the model of its ``type``, looked up when it is validated, so a
type registered at run time (a plug-in, or a test) is known to the next validation. An unknown
``type`` is reported at the ``type`` field with the known types listed; the JSON Schema says the
same with one ``if``/``then`` per type, so that editors blame the field that is wrong.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import types
import typing
from collections.abc import Callable
from typing import Annotated, Any, ClassVar, Literal, Union, get_args, get_origin

import pydantic
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter
from pydantic_core import InitErrorDetails, PydanticCustomError, ValidationError, core_schema

from uvms_mission.errors import did_you_mean
from uvms_mission.formats.expressions import Number
from uvms_mission.tasks.registry import failed_plugins, task_types
from uvms_mission.tasks.task import CommonParameters, Task, common_problems


class TaskSpec(BaseModel):
    """Base of the models of task definitions (one model per task type, see :func:`task_spec_model`)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    declaration: ClassVar[type[Task]]
    type: str

    @pydantic.model_validator(mode="after")
    def _check_common(self) -> TaskSpec:
        problems = common_problems(self.declaration, self.common())
        if problems:
            raise ValueError(problems[0])
        return self

    def common(self) -> CommonParameters:
        """The common parameters (defaults for those the type does not use)."""
        names = {field.name for field in dataclasses.fields(CommonParameters)}
        return CommonParameters(**{name: getattr(self, name) for name in names if name in type(self).model_fields})

    def parameters(self) -> Any:
        """The type's own parameters, as its ``Parameters`` dataclass."""
        own = self.declaration.Parameters
        return own(**{field.name: _to_plain(getattr(self, field.name)) for field in dataclasses.fields(own)})


# Pydantic models generated for the dataclasses nested in parameters (GoalFrame...), and back.
_nested_models: dict[type, type[BaseModel]] = {}
_nested_dataclasses: dict[type[BaseModel], type] = {}


def _to_plain(value: Any) -> Any:
    """A validated value with generated nested models turned back into their dataclasses."""
    if isinstance(value, BaseModel) and type(value) in _nested_dataclasses:
        target = _nested_dataclasses[type(value)]
        return target(**{name: _to_plain(getattr(value, name)) for name in type(value).model_fields})
    if isinstance(value, list):
        return [_to_plain(item) for item in value]
    return value


def _field_type(annotation: Any) -> Any:
    """The pydantic type for a declared parameter type: every float also takes ``pi`` arithmetic."""
    if annotation is float:
        return Number
    origin = get_origin(annotation)
    if origin is Annotated:
        base, *metadata = get_args(annotation)
        return Annotated[(_field_type(base), *metadata)]  # type: ignore[valid-type]
    if origin in (Union, types.UnionType):
        return Union[tuple(_field_type(arg) for arg in get_args(annotation))]  # noqa: UP007
    if origin is list:
        return list[_field_type(get_args(annotation)[0])]  # type: ignore[misc]
    if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
        return _nested_model(annotation)
    return annotation


def _fields_of(dataclass_type: type, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """``create_model`` field definitions of a dataclass's fields (defaults possibly overridden)."""
    hints = typing.get_type_hints(dataclass_type, include_extras=True)
    definitions: dict[str, Any] = {}
    for field in dataclasses.fields(dataclass_type):
        description = field.metadata.get("description")
        if overrides is not None and field.name in overrides:
            info = Field(default=overrides[field.name], description=description)
        elif field.default is not dataclasses.MISSING:
            info = Field(default=field.default, description=description)
        elif field.default_factory is not dataclasses.MISSING:
            info = Field(default_factory=field.default_factory, description=description)
        else:
            info = Field(description=description)
        definitions[field.name] = (_field_type(hints[field.name]), info)
    return definitions


def _nested_model(dataclass_type: type) -> type[BaseModel]:
    if dataclass_type not in _nested_models:
        model = pydantic.create_model(  # type: ignore[call-overload]
            dataclass_type.__name__,
            __config__=ConfigDict(extra="forbid", frozen=True),
            __doc__=dataclass_type.__doc__,
            **_fields_of(dataclass_type),
        )
        _nested_models[dataclass_type] = model
        _nested_dataclasses[model] = dataclass_type
    return _nested_models[dataclass_type]


@functools.cache
def task_spec_model(declaration: type[Task]) -> type[TaskSpec]:
    """The pydantic model of one task type's definitions in a mission file."""
    common = {
        name: definition
        for name, definition in _fields_of(CommonParameters, dict(declaration.defaults)).items()
        if name in declaration.common_fields
    }
    if "kind" in common:
        kinds: Any = Literal[declaration.kinds]  # type: ignore[name-defined]
        common["kind"] = (kinds, common["kind"][1])
    words = "".join(part.title() for part in declaration.name.split("_"))
    model = pydantic.create_model(  # type: ignore[call-overload]
        f"{words}Spec",
        __base__=TaskSpec,
        __doc__=declaration.summary[0].upper() + declaration.summary[1:] + ".",
        type=(Literal[declaration.name], Field(description=declaration.summary)),  # type: ignore[name-defined,arg-type]
        **common,
        **_fields_of(declaration.Parameters),
    )
    model.declaration = declaration
    return model  # type: ignore[no-any-return]


def task_spec_models(include_plugins: bool = True) -> dict[str, type[TaskSpec]]:
    """The model of every registered task type by its ``type`` name."""
    return {name: task_spec_model(cls) for name, cls in task_types(include_plugins).items()}


def unknown_type_message(value: Any, names: list[str]) -> str:
    """Why ``value`` names no task type: the valid choices, and the plug-ins that failed to load.

    A plug-in whose entry point has the type's name is named as the reason; otherwise every
    failed plug-in is listed, since any of them might have provided the type.
    """
    listed = ", ".join(sorted(names))
    failures = failed_plugins()
    if isinstance(value, str) and value in failures:
        reason = f"plug-in {value} failed to load: {failures[value]}"
        return f"task type {value!r} is not available: {reason}; valid choices: {listed}"
    message = (
        f"unknown task type {value!r}; {did_you_mean(value, names)}valid choices: {listed}"
        if isinstance(value, str)
        else f"a task's type is one of: {listed}"
    )
    if failures:
        failed = "; ".join(f"plug-in {name} failed to load: {reason}" for name, reason in failures.items())
        message += f" (not loaded: {failed})"
    return message


def _unknown_type(value: Any, names: list[str]) -> ValidationError:
    message = unknown_type_message(value, names)
    error = PydanticCustomError("unknown_task_type", message.replace("{", "{{").replace("}", "}}"))
    return ValidationError.from_exception_data("task", [InitErrorDetails(type=error, loc=("type",), input=value)])


def _declaration(type_name: Any) -> type[Task] | None:
    """The task type named ``type_name``; ``None`` for none.

    A plug-in cannot take a built-in type's name (the registry refuses it), so a built-in name is
    looked up without loading the plug-ins: a mission of built-in types is validated without
    scanning every installed distribution for entry points.
    """
    if not isinstance(type_name, str):
        return None
    builtin = task_types(include_plugins=False)
    return builtin[type_name] if type_name in builtin else task_types().get(type_name)


class _TaskDefinition:
    """The annotation of a task definition: validated by the model of its ``type``, when validated."""

    @classmethod
    def __get_pydantic_core_schema__(cls, source: Any, handler: Callable[[Any], Any]) -> core_schema.CoreSchema:
        def validate(value: Any) -> TaskSpec:
            if isinstance(value, TaskSpec):
                return value
            if not isinstance(value, dict):
                raise PydanticCustomError("task", "a task is a mapping with a 'type' and its parameters")
            if "type" not in value:
                raise ValidationError.from_exception_data(
                    "task", [InitErrorDetails(type="missing", loc=("type",), input=value)]
                )
            declaration = _declaration(value["type"])
            if declaration is None:
                raise _unknown_type(value["type"], list(task_types()))
            # Only the models of the types a mission uses are built (each once): building all of
            # them would cost a validation more than validating does.
            return task_spec_model(declaration).model_validate(value)

        return core_schema.no_info_plain_validator_function(
            validate, serialization=core_schema.plain_serializer_function_ser_schema(_dump, info_arg=True)
        )

    @classmethod
    def __get_pydantic_json_schema__(cls, schema: core_schema.CoreSchema, handler: Any) -> dict[str, Any]:
        models = task_spec_models(include_plugins=_json_schema_plugins[0])
        union: TypeAdapter[Any] = TypeAdapter(Annotated[Union[tuple(models.values())], Field(discriminator="type")])  # type: ignore[arg-type]  # noqa: UP007
        generated = handler(union.core_schema)
        mapping = generated["discriminator"]["mapping"]
        return {
            "type": "object",
            "description": "a task: its type and its parameters (uvms tasks lists them)",
            "required": ["type"],
            "properties": {"type": {"enum": list(mapping), "description": "the task type"}},
            "allOf": [
                {"if": {"properties": {"type": {"const": name}}}, "then": {"$ref": ref}}
                for name, ref in mapping.items()
            ],
        }


def _dump(value: Any, info: Any) -> Any:
    return value.model_dump(mode=info.mode, by_alias=info.by_alias) if isinstance(value, BaseModel) else value


# Whether the JSON Schema being generated includes the plug-ins' types (see mission_json_schema).
_json_schema_plugins = [True]

TaskDefinition = Annotated[TaskSpec, _TaskDefinition]


def json_schema_with(include_plugins: bool, generate: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """Run a JSON Schema generation with or without the plug-ins' task types."""
    _json_schema_plugins[0] = include_plugins
    try:
        return generate()
    finally:
        _json_schema_plugins[0] = True


def _default_text(info: Any) -> str:
    if info.is_required():
        return "required"
    value = info.get_default(call_default_factory=True)
    return "-" if value is None else f"`{value}`"


def catalogue_markdown(include_plugins: bool = False) -> str:
    """The task catalogue (``docs/tasks.md``): every type's summary, math and parameters, from the declarations."""
    lines = [
        "# Task types",
        "",
        "Generated from the task types' declarations by `uvms tasks --markdown` (a test keeps this",
        "file current). Common fields: `gain` [1/s], `max_speed` (uniform saturation of the",
        "reference), `kind` (`equality`, `upper`, `lower`, `two_sided`), `maximum` / `minimum` and",
        "`buffer` (the activation ramp, see [iCAT](icat.md)), `description`. The value of a task (its",
        "control variable as one number) is logged as `x.<id>` and read by `error_below` conditions.",
        "",
        "| type | what | value [unit] |",
        "|---|---|---|",
    ]
    entries = task_spec_models(include_plugins)
    for name, model in entries.items():
        lines.append(f"| [`{name}`](#{name}) | {model.declaration.summary} | [{model.declaration.unit}] |")
    for model in entries.values():
        lines += ["", *type_markdown(model)]
    return "\n".join(lines) + "\n"


def type_math(declaration: type[Task]) -> tuple[str, str]:
    """A type's headline and math: its module's docstring (``name: headline``, then the math), else its class's."""
    module = inspect.getmodule(declaration)
    text = inspect.cleandoc(module.__doc__ or declaration.__doc__ or "") if module is not None else ""
    body = text.split("\n", 1)[1].strip() if "\n" in text else ""
    headline = text.split("\n", 1)[0].partition(": ")[2] or declaration.summary
    return headline[:1].upper() + headline[1:], body


def parameter_rows(model: type[TaskSpec]) -> list[tuple[str, str, str]]:
    """``(parameter, default, description)`` of every field a mission may give a type (``type`` aside)."""
    return [
        (field, _default_text(info), info.description or "")
        for field, info in model.model_fields.items()
        if field not in ("type", "description")
    ]


def type_markdown(model: type[TaskSpec]) -> list[str]:
    """The catalogue's section of one type (``uvms tasks NAME --markdown``): headline, math, kinds, parameters."""
    declaration = model.declaration
    headline, body = type_math(declaration)
    lines = [f"## `{declaration.name}`", "", headline, ""]
    if body:
        lines += [body, ""]
    kinds = ", ".join(f"`{kind}`" for kind in declaration.kinds)
    lines += [
        f"Kinds: {kinds}. Value unit: {declaration.unit}.",
        "",
        "| parameter | default | description |",
        "|---|---|---|",
    ]
    lines += [f"| `{field}` | {default} | {description} |" for field, default, description in parameter_rows(model)]
    return lines
