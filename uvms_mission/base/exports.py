"""Names a package re-exports from its modules, imported on first use (PEP 562).

A package's ``__init__`` re-exports its family's names; importing them all at once would make
importing one member (``uvms_mission.sweep.loader``) import every other (the executors, dask...).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(package: str, exports: Mapping[str, str]) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package``: each name of ``exports`` imported from its module when first read.

    Args:
        package: the package's ``__name__``.
        exports: name -> the module that defines it.
    """
    namespace = sys.modules[package].__dict__

    def attribute(name: str) -> Any:
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(exports[name]), name)
        namespace[name] = value  # read once: later reads do not come here
        return value

    return attribute
