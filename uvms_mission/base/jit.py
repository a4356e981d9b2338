"""Compiled kernels on demand: numba is imported, and kernels compiled or loaded, only when needed.

A *kernel* is a plain Python function written in the subset numba compiles, marked with
:func:`kernel`. Until the first computation that needs compiled code calls :func:`activate`,
nothing imports numba: ``uvms validate``, ``uvms tasks``, ``uvms schema`` and ``uvms --help`` stay
quick, and a kernel called from Python in that state runs as plain Python (the same code). Once
active, calling a kernel runs its compiled form; compiled code that calls a kernel by name (in its
own module or after a from-import) is typed as a call of that compiled form, so no module's names
are ever rebound.

A kernel marked with a ``signature`` is a *unit*: compiled for that one signature, it can be
handed to compiled code as a function pointer (:mod:`uvms_mission.simulation.parts`). Compiled code that
calls a kernel directly carries a copy of it; a unit is compiled once and only called.

Every kernel is cached on disk under a key of its own code and of everything it reads at compile
time: the constants of its module and, recursively, the kernels it calls (:func:`content_key`).
An edit to a module without kernels changes no key; an edit to a kernel recompiles it and the
kernels that call it, nothing else; a second install of the same sources finds the same entries.
The cache folder is the user's (``$NUMBA_CACHE_DIR``, ``$XDG_CACHE_HOME`` or ``~/.cache``, under
``uvms-mission/kernels``), used only when the user owns it and nobody else may write it; else a
private temporary folder of the same kind; else none (kernels compile in memory), each said in
one ``note:`` line. A cache entry that cannot be read (corrupt, truncated) is compiled again.
"""

from __future__ import annotations

import contextlib
import enum
import hashlib
import os
import stat
import sys
import tempfile
import types as python_types
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

F = TypeVar("F", bound=Callable[..., Any])

_PACKAGE = __name__.partition(".")[0]
# Bumped when the way keys are made changes: old entries are then never matched.
_KEY_VERSION = b"uvms-kernel-key-4"
# LLVM's optimisation level of our kernels, unless ``$NUMBA_OPT`` sets one: at 1 (numba's default is
# 3) the shipped missions compile in about a sixth less time and step as fast (docs/compiling.md).
OPTIMIZATION_LEVEL = 1


class Kernel:
    """A marked function: plain Python until :func:`activate`, then run by its compiled dispatcher.

    Attributes:
        py_func: the Python function.
        signature: a callable returning the numba signature of a unit (None: compiled per call types).
        inline: compiled callers take the body in whole instead of calling it.
        from_python: the compiled form can be called from Python (else only compiled code calls it,
            and from Python it runs as plain Python).
    """

    def __init__(
        self,
        function: Callable[..., Any],
        signature: Callable[[], Any] | None = None,
        inline: bool = False,
        from_python: bool = True,
    ) -> None:
        self.py_func = function
        self.signature = signature
        self.inline = inline
        self.from_python = from_python
        self._dispatcher: Any = None
        # What numba's inliner reads of a dispatcher, so that it inlines a marked helper in whole.
        self.targetoptions = {"inline": "always"} if inline else {}
        self.locals: dict[str, Any] = {}
        self.__name__ = function.__name__
        self.__qualname__ = function.__qualname__
        self.__module__ = function.__module__
        self.__doc__ = function.__doc__
        self.__wrapped__ = function
        _marked[id(function)] = self

    def dispatcher(self) -> Any:
        """The compiled form (numba's dispatcher); activates the core, compiles a unit on first use."""
        if self._dispatcher is None:
            activate()
            self._dispatcher = _make_dispatcher(self)
        return self._dispatcher

    @property
    def is_compiled(self) -> bool:
        """Whether the compiled form exists in this process."""
        return self._dispatcher is not None

    def __call__(self, *args: Any) -> Any:
        """Run the kernel: compiled once the core is active, else as plain Python."""
        if _state["active"] and self.from_python:
            return self.dispatcher()(*args)
        return self.py_func(*args)

    def __repr__(self) -> str:
        state = "compiled" if self._dispatcher is not None else "not compiled"
        return f"<kernel {self.__module__}.{self.__qualname__} ({state})>"


def kernel(
    function: F | None = None,
    *,
    signature: Callable[[], Any] | None = None,
    inline: bool = False,
    from_python: bool = True,
) -> Any:
    """Mark a function as a kernel (see the module docstring); returns the marked function.

    Args:
        function: the function (``@kernel``), or None (``@kernel(...)``).
        signature: for a unit, a callable returning its numba signature (called once numba is loaded).
        inline: for a small helper of a hot loop: compiled callers take it in whole (no call, no
            reference counting of the arrays it is given).
        from_python: False for a unit that only compiled code calls: it gets no wrapper that
            converts Python objects (a second or so of compiling for a unit that takes the
            layout's ~40 arrays); called from Python, it runs as plain Python.
    """

    def mark(target: F) -> F:
        return Kernel(target, signature, inline, from_python)  # type: ignore[return-value]

    return mark if function is None else mark(function)


def signature_of(unit: Any) -> Any:
    """The numba signature of a unit (a kernel marked with ``signature``).

    Raises:
        TypeError: ``unit`` is not a kernel with a signature.
    """
    if not isinstance(unit, Kernel) or unit.signature is None:
        raise TypeError(f"{unit!r} is not a unit (a kernel with a signature)")
    return unit.signature()


def as_kernel(function: Any, signature: Callable[[], Any] | None = None) -> Kernel:
    """``function`` as a kernel (a plain function is marked; a kernel without a signature gets one)."""
    if isinstance(function, Kernel):
        if function.signature is None and signature is not None:
            if function.is_compiled:
                raise TypeError(f"{function!r} is already compiled without a signature")
            function.signature = signature
            _keys.clear()  # a unit compiles with a C wrapper: another entry, for it and its callers
        return function
    return Kernel(function, signature)


_state: dict[str, Any] = {"active": False, "cache_dir": None, "note": None, "chosen": False}


def is_active() -> bool:
    """Whether numba is loaded and kernels run compiled."""
    return bool(_state["active"])


def cache_dir() -> Path | None:
    """The disk cache of compiled kernels in use (``None`` before :func:`activate` or without cache)."""
    return _state["cache_dir"]


def optimization_level() -> str:
    """LLVM's optimisation level kernels compile at: ``$NUMBA_OPT`` if set, else :data:`OPTIMIZATION_LEVEL`."""
    given = os.environ.get("NUMBA_OPT", "").strip()
    # numba warns about any other value and uses its default; we use ours
    return given if given in ("0", "1", "2", "3", "max") else str(OPTIMIZATION_LEVEL)


# ------------------------------------------------------------------------------ content keys

_keys: dict[int, str] = {}
_marked: dict[int, Kernel] = {}  # id of a kernel's Python function -> the kernel


def _code_digest(code: python_types.CodeType, digest: Any) -> None:
    digest.update(code.co_code)
    digest.update(repr(code.co_names).encode())
    for constant in code.co_consts:
        if isinstance(constant, python_types.CodeType):
            _code_digest(constant, digest)
        else:
            digest.update(repr(constant).encode())


def _names(code: python_types.CodeType) -> set[str]:
    names = set(getattr(code, "co_names", ()))
    for constant in _nested_code(code):
        names |= set(constant.co_names)
    return names


def _value_digest(value: Any, digest: Any, visiting: set[int]) -> None:
    """What compiled code may freeze of a global: kernels by key, constants by value."""
    if isinstance(value, Kernel):
        digest.update(_content_key(value.py_func, visiting).encode())
    elif isinstance(value, python_types.ModuleType):
        # ``module.name`` reads: the module's kernels and constants, by name.
        if value.__name__.partition(".")[0] == _PACKAGE:
            for name, member in sorted(vars(value).items()):
                if isinstance(member, Kernel | int | float | str | bool | tuple | np.ndarray):
                    digest.update(name.encode())
                    _value_digest(member, digest, visiting)
        else:
            digest.update(value.__name__.encode())
    elif isinstance(value, np.ndarray):
        digest.update(str(value.dtype).encode() + repr(value.shape).encode() + value.tobytes())
    elif isinstance(value, int | float | str | bool | bytes | complex) or value is None:
        digest.update(repr(value).encode())
    elif isinstance(value, tuple):
        if hasattr(value, "_fields"):  # a named tuple's fields are read by name: part of what is frozen
            digest.update(repr(value._fields).encode())
        for item in value:
            _value_digest(item, digest, visiting)
    elif isinstance(value, type) and issubclass(value, enum.Enum):  # members are frozen by value
        digest.update(f"{value.__module__}.{value.__qualname__}".encode())
        digest.update(repr([(member.name, member.value) for member in value]).encode())
    elif isinstance(value, type):
        digest.update(f"{value.__module__}.{value.__qualname__}{getattr(value, '_fields', '')}".encode())
    elif callable(value) and hasattr(value, "__code__"):
        digest.update(_content_key(value, visiting).encode())
    else:
        digest.update(type(value).__qualname__.encode())


def _content_key(function: Any, visiting: set[int]) -> str:
    cached = _keys.get(id(function))
    if cached is not None:
        return cached
    if id(function) in visiting:  # recursion: the cycle is covered by the outer key
        return function.__qualname__
    visiting = visiting | {id(function)}
    digest = hashlib.sha256(_KEY_VERSION)
    digest.update(f"{function.__module__}.{function.__qualname__}".encode())
    marked = _marked.get(id(function))
    if marked is not None:  # how it compiles: inlined into callers, wrappers
        digest.update(repr((marked.inline, marked.from_python, marked.signature is not None)).encode())
    code = function.__code__
    _code_digest(code, digest)
    namespace = function.__globals__
    for name in sorted(_names(code)):
        if name in namespace:
            digest.update(name.encode())
            _value_digest(namespace[name], digest, visiting)
    if function.__closure__:
        for cell in function.__closure__:
            _value_digest(cell.cell_contents, digest, visiting)
    if function.__defaults__:  # an omitted argument's default is compiled in as a constant
        digest.update(b"defaults")
        _value_digest(function.__defaults__, digest, visiting)
    digest.update(sys.version.encode())
    digest.update(optimization_level().encode())  # the same code at another level is another entry
    key = digest.hexdigest()[:20]
    _keys[id(function)] = key
    return key


def content_key(function: Callable[..., Any]) -> str:
    """The cache key of a kernel: its code, the constants it reads and, recursively, the kernels it calls."""
    target = function.py_func if isinstance(function, Kernel) else function
    return _content_key(target, set())


def code_size(function: Any) -> int:
    """Bytes of bytecode in a kernel's compiled form: its own and that of every kernel it calls by name, once each.

    A measure of what compiling it costs (its callees are compiled into it, not called through
    pointers), to compile the heaviest units first.
    """
    seen: set[int] = set()

    def size(target: Any) -> int:
        if id(target) in seen:
            return 0
        seen.add(id(target))
        code = target.__code__
        names = _names(code)
        total = len(code.co_code) + sum(len(constant.co_code) for constant in _nested_code(code))
        namespace = getattr(target, "__globals__", {})
        for name in names:
            value = namespace.get(name)
            if isinstance(value, python_types.ModuleType) and value.__name__.partition(".")[0] == _PACKAGE:
                members = [getattr(value, attribute, None) for attribute in names]  # ``module.kernel``
            else:
                members = [value]
            total += sum(size(member.py_func) for member in members if isinstance(member, Kernel))
        return total

    return size(function.py_func if isinstance(function, Kernel) else function)


def _nested_code(code: python_types.CodeType) -> list[python_types.CodeType]:
    found = []
    for constant in getattr(code, "co_consts", ()):
        if isinstance(constant, python_types.CodeType):
            found += [constant, *_nested_code(constant)]
    return found


# ------------------------------------------------------------------------------ the cache folder

# Set by activate(): the folder this process chose, inherited by the processes it starts (sweep
# workers), so that they use the same one.
_CHOSEN = "UVMS_MISSION_KERNEL_CACHE"


def private_folder(path: Path, create: bool = True) -> str | None:
    """Make sure ``path`` is a folder only this user may write; why not (None: it is one).

    A missing folder is created with mode 0700 (its missing parents too, with the same mode). An
    existing one must be a real directory (not a symbolic link), owned by this user and writable by
    nobody else; a folder of ours with looser bits is tightened.
    """
    uid = os.getuid() if hasattr(os, "getuid") else None
    try:
        if create and not os.path.lexists(path):
            os.makedirs(path, mode=0o700, exist_ok=True)
        info = os.lstat(path)
    except OSError as error:
        return f"{path}: {error.strerror or error}"
    if stat.S_ISLNK(info.st_mode):
        return f"{path} is a symbolic link"
    if not stat.S_ISDIR(info.st_mode):
        return f"{path} is not a directory"
    if uid is not None and info.st_uid != uid:
        return f"{path} belongs to another user"
    if info.st_mode & 0o077:
        try:
            os.chmod(path, 0o700)
        except OSError as error:
            return f"{path} is writable by others and cannot be restricted ({error.strerror})"
    if not os.access(path, os.W_OK | os.X_OK):
        return f"{path} is not writable"
    return None


def _choose_cache_dir() -> tuple[Path | None, str | None]:
    """Where compiled kernels are cached, and a note for the user when it is not the usual place."""
    inherited = os.environ.get(_CHOSEN)
    if inherited and private_folder(Path(inherited), create=False) is None:
        return Path(inherited), None
    given = os.environ.get("NUMBA_CACHE_DIR")
    base = Path(given) if given else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    usual = base / "uvms-mission"
    problem = private_folder(usual)
    if problem is None and private_folder(usual / "kernels") is None:
        return usual / "kernels", None
    user = os.getuid() if hasattr(os, "getuid") else "user"
    temporary = Path(tempfile.gettempdir()) / f"uvms-mission-{user}"
    fallback = private_folder(temporary)
    if fallback is None and private_folder(temporary / "kernels") is None:
        return temporary / "kernels", f"note: {problem}; compiled kernels are cached in {temporary / 'kernels'}"
    return None, f"note: no private cache folder ({problem}; {fallback}); kernels compile in memory in every run"


# ------------------------------------------------------------------------------ numba's side


def _make_dispatcher(marked: Kernel) -> Any:
    options: dict[str, Any] = {"nopython": True, "boundscheck": None}
    if marked.inline:
        options["inline"] = "always"
    # The C wrapper is what a function pointer points to: only units are handed over as pointers.
    options["no_cfunc_wrapper"] = marked.signature is None
    options["no_cpython_wrapper"] = not marked.from_python
    with _at_optimization_level():  # numba's code generator is made with the first dispatcher
        dispatcher = _state["dispatcher_class"](py_func=marked.py_func, locals={}, targetoptions=options)
    _attach_cache(dispatcher, marked)
    if marked.signature is not None:
        dispatcher.compile(marked.signature())
        dispatcher.disable_compile()
    return dispatcher


def _attach_cache(dispatcher: Any, marked: Kernel) -> None:
    directory = _state["cache_dir"]
    if directory is None or not os.path.isfile(marked.py_func.__code__.co_filename):
        return  # code built in memory (no source file) is compiled in memory
    dispatcher._cache = _state["cache_class"](marked.py_func)


@contextlib.contextmanager
def _at_optimization_level() -> Any:
    """Set numba's optimisation level to ours while our code compiles (numba reads it per compile)."""
    from numba.core import config

    saved = config.OPT  # type: ignore[attr-defined]  # set from the environment at import
    # numba's own type for the level (an int that also knows "max"), made from the value it holds.
    config.OPT = type(saved)(optimization_level())  # type: ignore[attr-defined]
    try:
        yield
    finally:
        config.OPT = saved  # type: ignore[attr-defined]


def _define_dispatcher_class() -> type:
    """The CPU dispatcher of numba, subclassed (nothing of numba is modified) to compile at our level."""
    from numba.core.registry import CPUDispatcher

    class Dispatcher(CPUDispatcher):  # type: ignore[misc]
        """Compiles a kernel, and every kernel it calls by name, at :func:`optimization_level`."""

        def compile(self, sig: Any) -> Any:
            with _at_optimization_level():
                return super().compile(sig)

    return Dispatcher


def _define_cache_classes(directory: Path) -> type:
    """Our cache: numba's classes, subclassed (nothing of numba is modified), keyed by content."""
    from numba.core import caching

    class ContentLocator(caching._CacheLocator):
        """Entries in one private folder, by module, stamped with the kernel's content key."""

        def __init__(self, py_func: Any) -> None:
            self._py_file = py_func.__code__.co_filename  # numba's warnings name it
            self._key = content_key(py_func)
            module = py_func.__module__ or "module"
            self._cache_path = str(directory / module)

        def ensure_cache_path(self) -> None:
            problem = private_folder(Path(self._cache_path))
            if problem is not None:
                raise OSError(problem)

        def get_cache_path(self) -> str:
            return self._cache_path

        def get_source_stamp(self) -> str:
            return self._key

        def get_disambiguator(self) -> str:
            return self._key[:12]

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            locator = cls(py_func)
            try:
                locator.ensure_cache_path()
            except OSError:
                return None
            return locator

    class ContentCacheImpl(caching.CompileResultCacheImpl):  # type: ignore[misc, name-defined]
        _locator_classes = [ContentLocator]  # type: ignore[list-item]  # noqa: RUF012 - numba names it

    class ContentCache(caching.FunctionCache):  # type: ignore[misc, name-defined]
        _impl_class = ContentCacheImpl

        def load_overload(self, sig: Any, target_context: Any) -> Any:
            try:
                return super().load_overload(sig, target_context)
            except Exception:  # a corrupt or truncated entry: compile again (and overwrite it)
                return None

        def save_overload(self, sig: Any, data: Any) -> None:
            try:
                super().save_overload(sig, data)
            except Exception:
                # A corrupt index cannot be added to: start it afresh (once; else stay uncached).
                with contextlib.suppress(Exception):
                    os.unlink(self._cache_file._index_path)
                    super().save_overload(sig, data)

    return ContentCache


def activate() -> None:
    """Load numba and let kernels run compiled (once per process; cheap afterwards)."""
    if _state["active"]:
        return
    import numba
    from numba.core.errors import NumbaExperimentalFeatureWarning
    from numba.extending import typeof_impl

    # Units are passed as first-class functions, which numba calls experimental.
    warnings.filterwarnings("ignore", category=NumbaExperimentalFeatureWarning)
    directory, note = _choose_cache_dir()
    _state["cache_dir"], _state["note"] = directory, note
    _state["dispatcher_class"] = _define_dispatcher_class()
    if directory is not None:
        os.environ[_CHOSEN] = str(directory)
        _state["cache_class"] = _define_cache_classes(directory)
    if note is not None:
        print(note, file=sys.stderr)

    from uvms_mission.base.interrupts import hold_while_compiling

    hold_while_compiling()

    @typeof_impl.register(Kernel)
    def _typeof_kernel(value: Kernel, context: Any) -> Any:
        return numba.types.Dispatcher(value.dispatcher())

    _state["active"] = True


_HINTED_ARRAYS = {  # hint -> (element type, dimensions) of a C-contiguous array
    "FloatArray": ("float64", 1),
    "IntArray": ("int64", 1),
    "BoolArray": ("boolean", 1),
    "FloatMatrix": ("float64", 2),
    "IntMatrix": ("int64", 2),
}
_HINTED_NUMBERS = {"float": "float64", "int": "int64", "bool": "boolean"}


def record_type(record: type) -> Any:
    """The numba type of a ``NamedTuple`` class's instances, from its hints (no instance needed).

    Hints are the names of :mod:`uvms_mission.base.arrays` (C-contiguous arrays: vectors, or
    matrices for ``FloatMatrix`` and ``IntMatrix``), ``float``, ``int``, ``bool``, or another such
    class of the record's module (its record type). This is the type ``numba.typeof`` gives an
    instance whose arrays are C-contiguous and writable and whose numbers are Python's: units that
    take a record can then be compiled for one signature before any instance exists.

    Raises:
        TypeError: a field's hint is none of these.
    """
    from numba import types

    module = vars(sys.modules[record.__module__])
    fields = []
    for name, hint in record.__annotations__.items():
        # A NamedTuple keeps postponed hints as forward references (their text).
        hint_name = str(getattr(hint, "__forward_arg__", hint))
        if hint_name in _HINTED_ARRAYS:
            element, dimensions = _HINTED_ARRAYS[hint_name]
            fields.append(types.Array(getattr(types, element), dimensions, "C"))
        elif hint_name in _HINTED_NUMBERS:
            fields.append(getattr(types, _HINTED_NUMBERS[hint_name]))
        elif isinstance(module.get(hint_name), type) and hasattr(module[hint_name], "_fields"):
            fields.append(record_type(module[hint_name]))
        else:
            raise TypeError(f"{record.__qualname__}.{name}: no numba type for the hint {hint_name!r}")
    return types.BaseTuple.from_types(fields, record)


def is_cached(marked: Kernel, signature: Any = None) -> bool:
    """Whether a kernel's compiled code is in the disk cache (so that its first use loads, not compiles).

    For a unit, its signature; for another kernel, one compiled for ``signature`` (or for any).
    """
    directory = _state["cache_dir"]
    if marked.is_compiled and (signature is None or tuple(signature) in marked.dispatcher().overloads):
        return True
    if directory is None:
        return False
    key = content_key(marked.py_func)
    folder = directory / (marked.py_func.__module__ or "module")
    stem = Path(marked.py_func.__code__.co_filename).stem
    return any(folder.glob(f"{stem}.{marked.py_func.__qualname__}-{key[:12]}.py*.nbi"))
