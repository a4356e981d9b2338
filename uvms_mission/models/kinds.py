"""Registries of named kinds (integrators, disturbance shapes, plants): one declaration per kind.

A kind's name is written once, in its declaration; the mission schema's choices (a ``Literal``
of the names), the default, the descriptions the JSON Schema and the docs show, the lookup
errors and the checks every kind must pass are all read from its :class:`Kinds` registry.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Generic, Literal, Protocol, TypeVar

from uvms_mission.errors import UnknownNameError


class Declaration(Protocol):
    """What every declaration of a kind has."""

    @property
    def name(self) -> str:
        """The kind's name in mission files."""
        ...

    @property
    def summary(self) -> str:
        """One line saying what the kind does."""
        ...


D = TypeVar("D", bound=Declaration)


class Kinds(Generic[D]):
    """The declarations of one family of kinds, by name, in declaration order (the first is the default).

    Args:
        family: what a kind of this family is called in messages (``integrator``).
        declarations: one per kind; names must be distinct lower-case identifiers.

    Raises:
        ValueError: a name repeated or not a lower-case identifier (a mistake in the declarations).
    """

    def __init__(self, family: str, *declarations: D) -> None:
        self.family = family
        self._by_name: dict[str, D] = {}
        for declaration in declarations:
            name = declaration.name
            if not name.isidentifier() or name != name.lower() or name in self._by_name:
                raise ValueError(f"{family} {name!r}: a name must be a new lower-case identifier")
            self._by_name[name] = declaration
        if not self._by_name:
            raise ValueError(f"no {family} is declared")

    @property
    def names(self) -> tuple[str, ...]:
        """Every name, in declaration order."""
        return tuple(self._by_name)

    @property
    def default(self) -> str:
        """The name of the first declaration: what a mission that names none gets."""
        return self.names[0]

    def __getitem__(self, name: str) -> D:
        """The declaration of ``name``.

        Raises:
            UnknownNameError: an unknown name; the message lists the valid ones.
        """
        try:
            return self._by_name[name]
        except KeyError:
            raise UnknownNameError(self.family, name, self.names) from None

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __iter__(self) -> Iterator[D]:
        return iter(self._by_name.values())

    def __len__(self) -> int:
        return len(self._by_name)

    def literal(self) -> Any:
        """``Literal[name, ...]``: the schema's type of a field that names a kind."""
        return Literal[self.names]

    def described(self, lead: str) -> str:
        """``lead``, then every kind with its summary: a field's description in the schema."""
        return f"{lead}: " + "; ".join(f"{kind.name}, {kind.summary}" for kind in self)

    def markdown(self) -> str:
        """Every kind as a Markdown list item, ``- `name`: summary`` (for the docs)."""
        return "".join(f"- `{kind.name}`: {kind.summary}\n" for kind in self)
