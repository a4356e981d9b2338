"""Files written whole: under a temporary name, then renamed, so a reader never sees half of one."""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

PARTIAL_SUFFIX = ".partial"  # a temporary name is ``.NAME.<writer>.partial``, next to NAME


@contextmanager
def written_whole(path: Path) -> Iterator[Path]:
    """A temporary path next to ``path`` to write in the block; renamed to ``path`` once the block ends.

    If the block raises, the temporary file is removed and ``path`` is left as it was. The name
    is unique to this writer (process and a random part), so two writers of one file (two
    ``uvms report`` of one run) never write into each other's file; the last rename wins whole.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}{PARTIAL_SUFFIX}")
    try:
        yield staging
        os.replace(staging, path)
    except BaseException:
        staging.unlink(missing_ok=True)
        raise


def write_text_atomic(path: Path, text: str) -> Path:
    """Write a text file under a temporary name and rename it: never a half-written file."""
    with written_whole(path) as staging:
        staging.write_text(text, encoding="utf-8")
    return path
