"""Compiled kernels on demand: numba is imported, and kernels compiled or loaded, only when needed.

A *kernel* is a plain Python function written in the subset numba compiles, marked with
:func:`kernel`. Until the first computation that needs compiled code calls :func:`activate`,
nothing imports numba: ``uvms validate``, ``uvms tasks``, ``uvms schema`` and ``uvms --help`` stay
quick, and a kernel called from Python in that state runs as plain Python (the same code).
:func:`activate` imports numba once per process and replaces every marked function, in every
module that holds it, by its compiled dispatcher; compilation (or loading from the disk cache)
then happens at each kernel's first call, so a run loads only the kernels it uses.

Kernels call each other by plain names (``cross3(a, b)``) or through their module; both resolve
to the dispatchers once active.

The disk cache lives in a directory named after a hash of the package's sources (and of the
Python version): numba's own cache does not notice that a kernel called from another file
changed, so a change anywhere compiles everything afresh instead of running stale code. The
directory is the user's cache folder (``$XDG_CACHE_HOME`` or ``~/.cache``) under ``uvms-mission``,
or ``$NUMBA_CACHE_DIR`` when the user set it; where neither can be written (a read-only install
for a user without a writable home), a temporary folder, and failing that no disk cache, each
said once on stderr.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

F = TypeVar("F", bound=Callable[..., Any])

_PACKAGE = __name__.partition(".")[0]


class _Kernel:
    """A marked function: plain Python until :func:`activate`, then its compiled dispatcher."""

    def __init__(self, function: Callable[..., Any], inline: bool = False) -> None:
        self.py_func = function
        self.inline = inline
        self.compiled: Any = None
        self.__name__ = function.__name__
        self.__qualname__ = function.__qualname__
        self.__module__ = function.__module__
        self.__doc__ = function.__doc__
        self.__wrapped__ = function

    def __call__(self, *args: Any) -> Any:
        if self.compiled is not None:
            return self.compiled(*args)
        return self.py_func(*args)

    def __repr__(self) -> str:
        state = "compiled" if self.compiled is not None else "not compiled"
        return f"<kernel {self.__module__}.{self.__qualname__} ({state})>"


_KERNELS: list[_Kernel] = []
_state: dict[str, Any] = {"active": False, "cache_dir": None, "note": None}


def kernel(function: F | None = None, *, inline: bool = False) -> Any:
    """Mark a function as a kernel (see the module docstring); returns the marked function.

    ``@kernel(inline=True)`` marks a small helper that compiled callers take in whole instead of
    calling: no call boundary, no reference counting of the arrays it is given, in a hot loop.
    """

    def mark(target: F) -> F:
        marked = _Kernel(target, inline)
        _KERNELS.append(marked)
        if _state["active"]:
            # Marked after activate() (a module imported later): activate() will not rebind this
            # name, so hand out the dispatcher itself: compiled callers can only type that.
            _compile(marked)
            return cast(F, marked.compiled)
        return cast(F, marked)

    return mark if function is None else mark(function)


def compiled_form(function: Any) -> Any:
    """A kernel's compiled dispatcher once the core is active (compiled code can call it); else itself."""
    if isinstance(function, _Kernel) and function.compiled is not None:
        return function.compiled
    return function


def is_active() -> bool:
    """Whether numba is loaded and kernels run compiled."""
    return bool(_state["active"])


def cache_dir() -> Path | None:
    """The disk cache of compiled kernels in use (``None`` before :func:`activate` or without cache)."""
    return _state["cache_dir"]


def _package_imports(path: Path, package: Path) -> set[Path]:
    """The package's modules that the module at ``path`` imports (statically, at any depth of its body)."""
    import ast

    found: set[Path] = set()
    tree = ast.parse(path.read_bytes())
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        for name in names:
            head, _, rest = name.partition(".")
            if head != _PACKAGE or not rest:
                continue
            relative = Path(*rest.split("."))
            for candidate in (package / relative / "__init__.py", package / relative.with_suffix(".py")):
                if candidate.is_file():
                    found.add(candidate)
    return found


def _source_hash() -> str:
    """A hash of the package's kernel modules, what they import from the package, and Python's version.

    Compiled code depends on the kernels' sources and on the constants and types they read from
    other modules, so the key covers every module that holds a kernel and, transitively, the
    package modules those import; an edit elsewhere (a command, a help text) keeps the cache.
    Kernels of other packages (plug-ins) are cached by numba's own rule: their file's stamp.
    """
    package = Path(__file__).parent
    pending = [path for path in sorted(package.rglob("*.py")) if b"@kernel" in path.read_bytes()]
    closure: set[Path] = set()
    while pending:
        path = pending.pop()
        if path in closure:
            continue
        closure.add(path)
        pending.extend(_package_imports(path, package) - closure)
    digest = hashlib.sha256()
    for path in sorted(closure):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    digest.update(sys.version.encode())
    return digest.hexdigest()[:16]


def _writable(directory: Path) -> bool:
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=directory, prefix=".probe-"):
            pass
    except OSError:
        return False
    return True


# Set by activate(): the folder this process chose, inherited by the processes it starts (sweep
# workers), so that they use the same one instead of nesting a new one in NUMBA_CACHE_DIR.
_CHOSEN = "UVMS_MISSION_KERNEL_CACHE"


def _choose_cache_dir(source_hash: str) -> tuple[Path | None, str | None]:
    """Where the compiled kernels are cached, and a note for the user when it is not the usual place."""
    leaf = f"kernels-{source_hash}"
    inherited = os.environ.get(_CHOSEN)
    if inherited and Path(inherited).name == leaf and _writable(Path(inherited)):
        return Path(inherited), None
    given = os.environ.get("NUMBA_CACHE_DIR") if not inherited else None
    if given:
        usual = Path(given) / "uvms-mission" / leaf
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
        usual = base / "uvms-mission" / leaf
    if _writable(usual):
        return usual, None
    temporary = Path(tempfile.gettempdir()) / f"uvms-mission-{os.getuid() if hasattr(os, 'getuid') else 'user'}" / leaf
    if _writable(temporary):
        return temporary, f"note: {usual.parent} is not writable; compiled kernels are cached in {temporary}"
    return None, f"note: no writable cache folder ({usual.parent}, {temporary.parent}); kernels compile in every run"


def _install_package_locator(directory: Path, source_hash: str) -> None:
    """Cache the package's kernels by module, not by where the package is installed.

    numba keys a cache by the source file's path and modification time, so a second install of
    the same sources (a wheel next to a checkout, another virtual environment) would compile
    everything again. The folder is already named after the package's content: inside it, a
    kernel is found by its module's path within the package and its freshness is that content.
    Other files (plug-ins, the generated dispatch) keep numba's own rule.
    """
    from numba.core import caching

    package = Path(__file__).resolve().parent

    class PackageCacheLocator(caching._CacheLocator):  # type: ignore[misc, name-defined]
        def __init__(self, py_func: Any, py_file: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            relative = Path(py_file).resolve().relative_to(package)
            self._cache_path = str(directory / "package" / relative.parent)

        def get_cache_path(self) -> str:
            return self._cache_path

        def get_source_stamp(self) -> str:
            return source_hash

        def get_disambiguator(self) -> str:
            return str(self._lineno)

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            try:
                Path(py_file).resolve().relative_to(package)
            except ValueError:
                return None
            locator = cls(py_func, py_file)
            try:
                locator.ensure_cache_path()
            except OSError:
                return None
            return locator

    implementation = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # type: ignore[attr-defined]
    implementation._locator_classes.insert(0, PackageCacheLocator)


def _compile(marked: _Kernel) -> None:
    import numba

    # Code built in memory (no source file) cannot be cached on disk.
    cacheable = _state["cache_dir"] is not None and os.path.isfile(marked.py_func.__code__.co_filename)
    options: dict[str, Any] = {"inline": "always"} if marked.inline else {}
    marked.compiled = numba.njit(cache=cacheable, **options)(marked.py_func)


def activate() -> None:
    """Load numba and switch every kernel to its compiled form (once per process; cheap afterwards)."""
    if _state["active"]:
        return
    source_hash = _source_hash()
    directory, note = _choose_cache_dir(source_hash)
    _state["cache_dir"], _state["note"] = directory, note
    if directory is not None:
        os.environ["NUMBA_CACHE_DIR"] = str(directory)
        os.environ[_CHOSEN] = str(directory)
        _install_package_locator(directory, source_hash)
    if note is not None:
        print(note, file=sys.stderr)
    for marked in _KERNELS:
        _compile(marked)
    compiled = {id(marked): marked.compiled for marked in _KERNELS}
    # Rebind every name that holds a marked function, so that compiled code calling it by
    # name (in its own module or after a from-import) finds the dispatcher.
    holders = {marked.__module__ for marked in _KERNELS}
    for name, module in list(sys.modules.items()):
        if module is None or not (name == _PACKAGE or name.startswith(_PACKAGE + ".") or name in holders):
            continue
        namespace = vars(module)
        for attribute, value in list(namespace.items()):
            if isinstance(value, _Kernel):
                namespace[attribute] = compiled[id(value)]
    _state["active"] = True


def has_cached(marked: Callable[..., Any]) -> bool:
    """Whether a kernel's compiled code is already in the disk cache (so its first call loads, not compiles)."""
    directory = _state["cache_dir"]
    if directory is None:
        return False
    stem = f"{marked.__module__.rpartition('.')[2]}.{marked.__qualname__}"
    return any(path.name.startswith(stem + "-") and path.suffix == ".nbi" for path in Path(directory).rglob("*.nbi"))
