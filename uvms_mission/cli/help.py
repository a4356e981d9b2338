"""How ``uvms ... --help`` reads: values by word placeholders (``PATH``, ``KEY=VALUE``), flags as flags.

Typer labels every parameter with its Python type (``--force <bool>``, ``--set <list[str]>``,
``{file}``), which reads as if a flag took a value. Commands and groups of the ``uvms`` app use
these classes instead: a flag shows no placeholder, an option shows its ``metavar`` (or its name
in capitals), an argument shows its ``metavar`` and no type, and the usage line reads
``uvms run [OPTIONS] FILE``.
"""

from __future__ import annotations

import functools
from typing import Any

from typer.core import TyperArgument, TyperCommand, TyperGroup, TyperOption


def _no_type(ctx: Any) -> None:
    return None


def _usage(param: TyperArgument, ctx: Any = None) -> list[str]:
    """``FILE`` (required), ``[KIND]`` (optional), ``FILE...`` (several)."""
    piece = str(param.metavar) + ("..." if param.nargs != 1 else "")
    return [piece if param.required else f"[{piece}]"]


def _readable(param: Any) -> None:
    """Give a parameter a word placeholder, or none for a flag (idempotent)."""
    if isinstance(param, TyperOption):
        if param.is_flag or param.count:
            param.metavar = ""
        elif param.metavar is None:
            long_names = [opt for opt in param.opts if opt.startswith("--")] or param.opts
            param.metavar = long_names[0].lstrip("-").replace("-", "_").upper()
    elif isinstance(param, TyperArgument):
        if param.metavar is None:
            param.metavar = param.name.upper() if param.name else "ARG"
        # The argument's name column already shows its placeholder: no type column beside it.
        param.display_type_rich = _no_type  # type: ignore[method-assign]
        param.get_usage_pieces = functools.partial(_usage, param)  # type: ignore[method-assign]


class _ReadableHelp:
    """What commands and groups share: every parameter readable, including those typer adds late."""

    def get_params(self, ctx: Any) -> list[Any]:
        """The parameters (``--help`` and the completion options included), made readable."""
        params = super().get_params(ctx)  # type: ignore[misc]
        for param in params:
            _readable(param)
        return params


class ReadableCommand(_ReadableHelp, TyperCommand):
    """A typer command whose help shows placeholders as words and flags as flags."""


class ReadableGroup(_ReadableHelp, TyperGroup):
    """A typer group whose help shows placeholders as words and flags as flags."""
