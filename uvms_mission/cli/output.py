"""The CLI's output for scripts: JSON documents (the consoles are in :mod:`uvms_mission.cli.consoles`)."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from typing import Any

from uvms_mission.errors import InputError, UvmsMissionError


def finite(value: Any) -> Any:
    """``value`` with every NaN or infinite float replaced by None (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [finite(item) for item in value]
    return value


def print_json(document: dict[str, Any]) -> None:
    """Print one JSON document on stdout, and nothing else: what ``--json`` gives scripts."""
    sys.stdout.write(json.dumps(finite(document), indent=2, allow_nan=False, default=str) + "\n")
    sys.stdout.flush()


def error_document(error: UvmsMissionError) -> dict[str, Any]:
    """What ``--json`` prints for a failure: ``ok: false`` and the problems (or the error)."""
    if isinstance(error, InputError):
        return {"ok": False, "problems": [dataclasses.asdict(problem) for problem in error.problems]}
    return {"ok": False, "error": str(error)}
