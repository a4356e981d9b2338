"""Plain names: what a mission or a sweep may be called, since the name becomes a folder name.

A plain name is letters, digits, ``_``, ``-`` and ``.``, does not start with a dot and holds no
separator, so ``runs/<name>`` is always one folder directly under ``runs/``.
"""

from __future__ import annotations

import re
from typing import Annotated

from pydantic import AfterValidator, WithJsonSchema

MAX_NAME_LENGTH = 100
NAME_PATTERN = r"^[A-Za-z0-9_-][A-Za-z0-9_.-]*$"
_NAME = re.compile(NAME_PATTERN)


def check_plain_name(name: str) -> str:
    """``name`` itself when it is a plain name.

    Raises:
        ValueError: empty, too long, starting with a dot, or holding any other character than
            letters, digits, ``_``, ``-`` and ``.``; the message says which.
    """
    if not name:
        raise ValueError("a name cannot be empty")
    if len(name) > MAX_NAME_LENGTH:
        raise ValueError(f"a name has at most {MAX_NAME_LENGTH} characters (this one has {len(name)})")
    if name.startswith("."):
        raise ValueError("a name cannot start with a dot")
    if not _NAME.fullmatch(name):
        bad = next(char for char in name if not (char.isascii() and (char.isalnum() or char in "_-.")))
        raise ValueError(f"a name is letters, digits, '_', '-' and '.' only, not {bad!r} (it names a folder)")
    return name


PlainName = Annotated[
    str,
    AfterValidator(check_plain_name),
    WithJsonSchema(
        {
            "type": "string",
            "pattern": NAME_PATTERN,
            "minLength": 1,
            "maxLength": MAX_NAME_LENGTH,
            "description": "letters, digits, _ - . (not starting with a dot); names the run folder",
        }
    ),
]
"""A string that must be a plain name (see :func:`check_plain_name`)."""
