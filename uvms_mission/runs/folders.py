"""Run and sweep folders on disk: their markers, what ``force`` may replace, and replacement that survives kill -9.

Every folder this program writes carries a marker file, ``.uvms-run`` in a run folder and
``.uvms-sweep`` in a sweep folder (small JSON: kind, format, package version). A run folder also
holds its manifest, ``.uvms-manifest``: the entries its writer wrote (and those written into it
later: figures, replay and report pages, the MCAP file; see :func:`record_output`). ``force``
replaces a folder only when it is empty, or holds a run marker and nothing but the entries its
manifest lists; anything else is refused and left untouched. A run folder written before
manifests existed (0.1.x: a marker, no manifest) may hold what those versions wrote
(:data:`EARLIER_RUN_ENTRIES`). The current folder, its parents, the home folder and the root are
never written to.

A run is written into a staging folder next to its final place (``.NAME.uvms-new-HOST-PID-XXXX``,
the marker first, then the manifest naming each entry before it is written) and swapped in when
complete: by one atomic exchange of the two folders where the system offers it (Linux
``renameat2``), else by setting the old run aside (``.NAME.uvms-old-HOST-PID-XXXX``) and renaming
the new one into place; the old run is removed last. Whatever instant a process is killed at,
``NAME`` holds the old run or the new one, or (only between the two renames of the fallback)
nothing while the old run is set aside. The next run to the same place recognises these folders by
name: it restores a set-aside run whose replacement died and removes the staging folders of dead
processes (on this host; others are left alone). Swaps into one folder are serialised by a lock on
that folder (``flock``), so concurrent runs to the same place replace each other in turn.

Without ``-o``, runs go to a new folder ``runs/<name>/<UTC start time>`` (see :class:`NewRunFolder`).
"""

from __future__ import annotations

import ctypes
import errno
import functools
import hashlib
import json
import logging
import os
import re
import shutil
import signal
import socket
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from types import TracebackType
from typing import Any

from uvms_mission.base.files import write_text_atomic
from uvms_mission.base.interrupts import sigint_handled
from uvms_mission.errors import OutputError, OutputExistsError
from uvms_mission.version import __version__

logger = logging.getLogger(__name__)

RUN_MARKER = ".uvms-run"
SWEEP_MARKER = ".uvms-sweep"
MARKER_FORMAT = 1
RUNS_FOLDER = Path("runs")  # the default base of run and sweep folders
LATEST = "latest"  # RUNS_FOLDER/<name>/latest -> the newest run of that mission

MANIFEST = ".uvms-manifest"  # a run folder's entries, as its writers recorded them
MANIFEST_FORMAT = 1

# What a run folder written before manifests existed (version 0.1.x) may hold: the files those
# versions wrote into one. Fixed: newer run folders say what they hold in their manifest.
EARLIER_RUN_ENTRIES = frozenset(
    {
        RUN_MARKER,
        "results.csv",
        "summary.json",
        "mission.yaml",
        "scene.json",
        "point.json",
        "figures",
        "replay.html",
        "report.html",
        "run.mcap",
    }
)
# What a sweep folder may hold (and ``--force`` may therefore remove): the sweep runner's files,
# the figure command's and, for a study folder (uvms tune is a sweep folder of trials), the study's.
SWEEP_ENTRIES = frozenset(
    {SWEEP_MARKER, "sweep.csv", "sweep.yaml", "sweep.json", "runs", "figures"}
    | {"study.db", "study.yaml", "study.json", "trials.csv"}
)

_HOST = hashlib.sha1(socket.gethostname().encode(), usedforsecurity=False).hexdigest()[:6]
_SIDE_FOLDER = re.compile(r"^\.(?P<name>.+)\.uvms-(?P<role>new|old)-(?P<host>[0-9a-f]{6})-(?P<pid>\d+)-\w+$")
_PARTIAL_FILE = re.compile(r"^\..+\.partial$")  # base.files.written_whole's temporary names
_EARLIER_STAGING = re.compile(r"^\.(?P<name>.+)\.partial-\w{8}$")  # staging folders of version 0.1.0
_RUN_NUMBER = re.compile(r"^\d+$")
_RUN_TIME = "%Y%m%d-%H%M%S"  # a NewRunFolder's name: its UTC start time, then -2, -3... when taken
_TIMED_RUN = re.compile(r"^(?P<time>\d{8}-\d{6})(?:-(?P<suffix>\d+))?$")


def _version() -> str:
    return __version__


def marker_text(kind: str, **fields: Any) -> str:
    """The JSON of a folder's marker file (``kind`` is ``run`` or ``sweep``)."""
    return json.dumps({"kind": kind, "format": MARKER_FORMAT, "version": _version(), **fields}) + "\n"


def read_marker(folder: Path, kind: str) -> dict[str, Any] | None:
    """The folder's marker of that kind (``run`` or ``sweep``), or None when it has none (or another)."""
    try:
        data = json.loads((folder / (RUN_MARKER if kind == "run" else SWEEP_MARKER)).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("kind") == kind else None


def _foreign_entries(folder: Path, known: frozenset[str]) -> list[str]:
    return sorted(name for name in os.listdir(folder) if name not in known and not _PARTIAL_FILE.match(name))


def name_listing(names: list[str], limit: int = 3) -> str:
    """``a, b, c and 2 more``: the first ``limit`` names and how many others."""
    return ", ".join(names[:limit]) + (f" and {len(names) - limit} more" if len(names) > limit else "")


def manifest_text(entries: Iterable[str]) -> str:
    """The JSON of a run folder's manifest: the entries its writers wrote, sorted."""
    return json.dumps({"kind": "run-manifest", "format": MANIFEST_FORMAT, "entries": sorted(set(entries))}) + "\n"


def read_manifest(folder: Path) -> frozenset[str] | None:
    """The entries a run folder's manifest lists; None when it has none (written by 0.1.x).

    A manifest that does not parse lists nothing: the folder's files are then not known to be ours.
    """
    try:
        text = (folder / MANIFEST).read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except OSError:
        return frozenset()
    try:
        data = json.loads(text)
        entries = data["entries"] if isinstance(data, dict) and data.get("kind") == "run-manifest" else []
    except (ValueError, KeyError):
        return frozenset()
    return frozenset(name for name in entries if isinstance(name, str)) if isinstance(entries, list) else frozenset()


def run_folder_entries(folder: Path) -> frozenset[str]:
    """What a run folder may hold: its marker, its manifest and the entries it lists.

    A folder without a manifest (written before manifests existed) may hold :data:`EARLIER_RUN_ENTRIES`.
    """
    listed = read_manifest(folder)
    if listed is None:
        return EARLIER_RUN_ENTRIES
    return listed | {RUN_MARKER, MANIFEST}


def is_our_run_folder(folder: Path) -> bool:
    """Whether ``folder`` is a run folder this program wrote: a run marker and only the entries it records."""
    try:
        return read_marker(folder, "run") is not None and not _foreign_entries(folder, run_folder_entries(folder))
    except OSError:
        return False


def _write_manifest(folder: Path, entries: Iterable[str]) -> None:
    write_text_atomic(folder / MANIFEST, manifest_text(entries))


def record_output(path: Path) -> None:
    """Record ``path``, just written by this program, in the manifest of the run folder it is in.

    ``uvms plot``, ``uvms replay``, ``uvms report`` and ``uvms export`` write into a finished run
    folder; recorded, their files are the run's, and ``force`` may replace the folder with them.
    Nothing happens when ``path``'s folder is not a run folder. A run folder written before
    manifests existed gets one: the entries earlier versions wrote that it holds, and ``path``.
    """
    folder = Path(path).parent
    if read_marker(folder, "run") is None:
        return
    with suppress(OSError, OutputError), _locked(folder):  # two commands writing into one run in turn
        listed = read_manifest(folder)
        if listed is None:
            listed = frozenset(name for name in os.listdir(folder) if name in EARLIER_RUN_ENTRIES) - {RUN_MARKER}
        if Path(path).name not in listed:
            _write_manifest(folder, listed | {Path(path).name})


def refuse_dangerous_place(folder: Path) -> None:
    """Refuse the current folder, any of its parents, the home folder (and its parents) and the root.

    Raises:
        OutputError: ``folder`` is one of them.
    """
    try:
        resolved = Path(folder).resolve()
        cwd = Path.cwd().resolve()
    except (OSError, RuntimeError) as error:
        raise OutputError(f"{folder}: cannot tell where this is: {error}") from None
    places = [(Path(resolved.anchor), "the root folder"), (cwd, "the current folder")]
    places += [(parent, "a parent of the current folder") for parent in cwd.parents]
    with suppress(RuntimeError, KeyError):
        home = Path.home().resolve()
        places += [(home, "the home folder"), *((parent, "a parent of the home folder") for parent in home.parents)]
    for place, what in places:
        if resolved == place:
            raise OutputError(f"{folder}: refusing to write a run or sweep into {what}; name a folder of its own")


def _refuse_link_or_file(folder: Path) -> None:
    if folder.is_symlink():
        raise OutputError(f"{folder} is a symbolic link; name the folder itself; nothing was changed")
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"{folder} exists and is not a folder; nothing was changed")


def check_replaceable(folder: Path, force: bool) -> None:
    """Refuse unless a run may be written at ``folder``: absent, empty, or (with ``force``) one of our runs.

    Raises:
        OutputExistsError: it holds something and ``force`` is false, or it holds files this program
            did not write (or no marker).
        OutputError: a dangerous place, a symbolic link, or not writable.
    """
    folder = Path(folder)
    refuse_dangerous_place(folder)
    _refuse_link_or_file(folder)
    if not folder.exists():
        return
    try:
        entries = os.listdir(folder)
    except OSError as error:
        raise OutputError(f"{folder}: cannot read it: {error.strerror}") from None
    if entries and not force:
        raise OutputExistsError(
            f"{folder} already exists; choose another folder, or replace it with --force (force=True)"
        )
    if entries:
        foreign = _foreign_entries(folder, run_folder_entries(folder))
        if foreign:
            raise OutputExistsError(
                f"{folder} holds files this program did not write ({name_listing(foreign)}); "
                "--force replaces only run folders; nothing was changed"
            )
        if read_marker(folder, "run") is None:
            raise OutputExistsError(
                f"{folder} has no {RUN_MARKER} marker, so it is not known to be a run folder (runs written before "
                "markers existed have none); remove it yourself or choose another folder; nothing was changed"
            )
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{folder} is not writable")


def default_folder(name: str, base: Path = RUNS_FOLDER) -> Path:
    """``base/name``: the default folder of a mission's runs or of a sweep, kept inside ``base``.

    Raises:
        OutputError: ``name`` is not one plain folder name (a separator, ``..``, absolute, empty).
    """
    contained = os.path.normpath(os.path.join(base, name))
    if (
        not name
        or name in (".", "..")
        or "\0" in name
        or Path(name).name != name
        or os.path.dirname(contained) != os.path.normpath(base)
    ):
        raise OutputError(
            f"the name {name!r} cannot be a folder under {base} (a plain name: letters, digits, '_', '-', '.'); "
            "name the output folder explicitly"
        )
    return Path(contained)


@dataclass
class NewRunFolder:
    """A new run folder under ``base``, named by the run's UTC start time: ``base/20261214-203015``.

    A name already taken gets ``-2``, ``-3``...; ``base/latest`` is made a relative symbolic link to
    the newest run (skipped quietly where links cannot be made, or when ``latest`` is not a link).

    Attributes:
        base: where the run folders of one mission go (``runs/<mission name>``).
        path: the run's folder, once written.
    """

    base: Path
    path: Path | None = None

    def __post_init__(self) -> None:
        self.base = Path(self.base)


def newest_timed_run(base: Path, is_run: Callable[[Path], bool]) -> Path | None:
    """The newest of the folders in ``base`` named as a :class:`NewRunFolder` names them that ``is_run``; None for none.

    Newest by name: the start time, then the ``-2``, ``-3``... of runs started in the same second.
    """
    try:
        names = [match for match in map(_TIMED_RUN.match, os.listdir(base)) if match is not None]
    except OSError:
        return None
    for match in sorted(names, key=lambda match: (match["time"], int(match["suffix"] or 1)), reverse=True):
        if is_run(base / match.string):
            return base / match.string
    return None


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    with suppress(OSError, IndexError):  # a zombie has finished: Linux says so in /proc
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    return True


@contextmanager
def _locked(folder: Path, wait: bool = True) -> Iterator[None]:
    """An exclusive lock on a folder (``flock`` on the folder itself: nothing is created)."""
    try:
        import fcntl
    except ImportError:  # no flock: the renames below still never lose a run
        yield
        return
    try:
        descriptor = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError as error:
        raise OutputError(f"cannot write in {folder}: {error.strerror or error}") from None
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        yield
    finally:
        os.close(descriptor)


@contextmanager
def _interrupts_deferred() -> Iterator[None]:
    """Hold Ctrl-C back until the block is done (a swap is never left half way by a KeyboardInterrupt)."""
    caught: list[int] = []
    try:
        with sigint_handled(lambda number, frame: caught.append(number)):
            yield
    finally:
        if caught:
            signal.raise_signal(signal.SIGINT)


@functools.cache
def _renameat2() -> Callable[..., int] | None:
    try:
        function = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError, TypeError):
        return None
    function.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    function.restype = ctypes.c_int
    return function  # type: ignore[no-any-return]


_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def _exchange(first: Path, second: Path) -> bool:
    """Swap two folders in one atomic step (Linux); False where the system or file system cannot."""
    function = _renameat2()
    if function is None:
        return False
    if function(_AT_FDCWD, os.fsencode(first), _AT_FDCWD, os.fsencode(second), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EPERM):
        return False
    raise OSError(code, os.strerror(code), str(second))


def _side_prefix(name: str, role: str) -> str:
    return f".{name}.uvms-{role}-{_HOST}-{os.getpid()}-"


def _empty(path: Path) -> bool:
    try:
        return not os.listdir(path)
    except OSError:
        return False


def _ours_to_remove(path: Path) -> bool:
    """A folder holding only the files of a run (a staging folder, killed even while writing its marker).

    A staging folder's manifest names each entry before it is written, so it covers what a killed run left.
    """
    try:
        return not _foreign_entries(path, run_folder_entries(path))
    except OSError:
        return False


def _tidy(parent: Path, name: str | None) -> None:
    """Restore or remove what killed runs left next to ``parent/name`` (next to every name when None)."""
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return
    for entry in entries:
        match = _SIDE_FOLDER.match(entry.name)
        if match is None:
            earlier = _EARLIER_STAGING.match(entry.name)
            if earlier and (name is None or earlier["name"] == name) and entry.is_dir(follow_symlinks=False):
                logger.warning(
                    f"note: {parent / entry.name} was left by an interrupted run of an earlier version and may "
                    "hold a run; move what you need, then remove it"
                )
            continue
        if (name is not None and match["name"] != name) or match["host"] != _HOST or _alive(int(match["pid"])):
            continue
        path, target = parent / entry.name, parent / match["name"]
        try:
            if entry.is_symlink():
                path.unlink()
            elif match["role"] == "old" and not os.path.lexists(target) and is_our_run_folder(path):
                os.rename(path, target)
                logger.warning(f"note: {target}: restored the run that a killed replacement had set aside")
            elif _ours_to_remove(path):
                shutil.rmtree(path)
            else:
                logger.warning(f"note: {path} is named like a staging folder but holds other files; left alone")
        except OSError as error:
            logger.warning(f"note: {path}: left by a killed run; cannot remove it: {error.strerror}")


def _make_parent(folder: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        blocking = next(path for path in (folder, *folder.parents) if path.exists())
        raise OutputError(f"cannot create {folder}: {blocking} is not a folder") from None
    except OSError as error:
        raise OutputError(f"cannot create {folder}: {error.strerror or error}") from None


class StagedRun:
    """A run folder being written aside; :meth:`commit` swaps it into place.

    Use :func:`stage_run`. As a context manager, the staging folder is removed unless committed.
    """

    def __init__(self, destination: Path | NewRunFolder, force: bool) -> None:
        self._destination = destination
        self._force = force
        self.committed = False
        if isinstance(destination, NewRunFolder):
            refuse_dangerous_place(destination.base)
            _refuse_link_or_file(destination.base)
            self.parent = destination.base
            self._name = datetime.now(UTC).strftime(_RUN_TIME)
        else:
            self.parent = destination.parent
            self._name = destination.name
            refuse_dangerous_place(destination)  # before anything is created
        _make_parent(self.parent)
        with _locked(self.parent):
            _tidy(self.parent, None if isinstance(destination, NewRunFolder) else destination.name)
            if not isinstance(destination, NewRunFolder):
                check_replaceable(destination, force)
            try:
                self.staging = Path(tempfile.mkdtemp(prefix=_side_prefix(self._name, "new"), dir=self.parent))
            except OSError as error:
                raise OutputError(f"cannot write in {self.parent}: {error.strerror or error}") from None
        self._entries: set[str] = set()
        try:
            self._write(RUN_MARKER, marker_text("run"))  # first: a staging folder is always recognisable
        except BaseException:
            self.discard()
            raise

    @property
    def path(self) -> Path:
        """Where the run goes (for a :class:`NewRunFolder`, its name is final once committed)."""
        if isinstance(self._destination, NewRunFolder):
            return self._destination.path or self.parent / self._name
        return self._destination

    def write_text(self, name: str, text: str | bytes) -> None:
        """Write one entry of the run (text as UTF-8, bytes as they are), recorded in its manifest first.

        Raises:
            OutputError: it cannot be written (disk full, an unencodable character).
        """
        self.write_files({name: text})

    def write_files(self, files: Mapping[str, str | bytes]) -> None:
        """Write entries of the run: their names are added to the manifest (once), then each is written.

        The manifest names an entry before it exists, so a staging folder left by a killed run holds
        nothing its manifest does not list (and is removed whole by the next run).

        Raises:
            OutputError: an entry or the manifest cannot be written.
        """
        if not self._entries.issuperset(files):
            self._entries.update(files)
            try:
                _write_manifest(self.staging, self._entries)
            except OSError as error:
                raise OutputError(f"cannot write {self.path / MANIFEST}: {error.strerror or error}") from None
        for name, text in files.items():
            self._write(name, text)

    def _write(self, name: str, text: str | bytes) -> None:
        try:
            if isinstance(text, bytes):
                (self.staging / name).write_bytes(text)
            else:
                (self.staging / name).write_text(text, encoding="utf-8")
        except (OSError, UnicodeError) as error:
            raise OutputError(f"cannot write {self.path / name}: {getattr(error, 'strerror', None) or error}") from None

    def commit(self) -> Path:
        """Swap the complete run into place; the replaced run (if any) is removed last.

        Returns:
            The run folder.

        Raises:
            OutputExistsError: the place was taken meanwhile by something ``force`` may not replace.
            OutputError: the swap failed (the old run, if any, is kept).
        """
        replaced: Path | None = None
        with _interrupts_deferred():
            try:
                os.chmod(self.staging, 0o755)
                with _locked(self.parent):
                    if isinstance(self._destination, NewRunFolder):
                        self._destination.path = self._commit_new(self._destination)
                    else:
                        replaced = self._commit_named(self._destination)
                    self.committed = True
            except OSError as error:
                raise OutputError(f"cannot write {self.path}: {error.strerror or error}") from None
            if replaced is not None:
                shutil.rmtree(replaced, ignore_errors=True)
        return self.path

    def _commit_named(self, target: Path) -> Path | None:
        check_replaceable(target, self._force)  # again: the place may have changed during the run
        if not target.exists() or not os.listdir(target):
            os.rename(self.staging, target)  # onto nothing, or onto an empty folder: atomic
            return None
        if _exchange(self.staging, target):
            return self.staging  # now holds the old run
        aside = Path(tempfile.mkdtemp(prefix=_side_prefix(target.name, "old"), dir=self.parent))
        os.rename(target, aside)  # replaces the empty folder just made
        os.rename(self.staging, target)
        return aside

    def _commit_new(self, destination: NewRunFolder) -> Path:
        for suffix in range(1, 10_000):
            candidate = self.parent / (self._name if suffix == 1 else f"{self._name}-{suffix}")
            if os.path.lexists(candidate):
                continue
            try:
                os.rename(self.staging, candidate)
            except OSError as error:
                if error.errno in (errno.EEXIST, errno.ENOTEMPTY):  # taken between the check and the rename
                    continue
                raise
            _point_latest(self.parent, candidate.name)
            return candidate
        raise OutputError(f"{self.parent}: no free name for a run started at {self._name}")

    def discard(self) -> None:
        """Remove the staging folder (nothing of the run is kept)."""
        if not self.committed:
            shutil.rmtree(self.staging, ignore_errors=True)

    def __enter__(self) -> StagedRun:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.discard()


def stage_run(destination: str | Path | NewRunFolder, force: bool = False) -> StagedRun:
    """Check where a run goes and open its staging folder next to it (before any work is done).

    Args:
        destination: the run folder, or a :class:`NewRunFolder`.
        force: replace an existing run folder (only one this program wrote).

    Returns:
        The staged run: write its files, then :meth:`StagedRun.commit`.

    Raises:
        OutputExistsError: the folder holds something and ``force`` is false, or it holds what
            ``force`` may not replace.
        OutputError: a refused place (the current folder, its parents, home, root), a symbolic
            link, or a place that cannot be written.
    """
    return StagedRun(destination if isinstance(destination, NewRunFolder) else Path(destination), force)


def _point_latest(base: Path, name: str) -> None:
    link = base / LATEST
    if os.path.lexists(link) and not link.is_symlink():
        return
    temporary = base / f"{_side_prefix(LATEST, 'new')}{os.urandom(4).hex()}"
    try:
        os.symlink(name, temporary)
        os.replace(temporary, link)
    except (OSError, NotImplementedError):
        with suppress(OSError):
            temporary.unlink()


def remove_run_folder(folder: Path) -> None:
    """Remove a run folder this program wrote (anything else is left alone)."""
    if folder.is_dir() and not folder.is_symlink() and is_our_run_folder(folder):
        shutil.rmtree(folder, ignore_errors=True)


class SweepFolder:
    """An open sweep folder: checked, locked against a second sweep at the same place, marked.

    Use :func:`open_sweep_folder`.
    """

    def __init__(self, folder: Path, run_names: Iterable[str], resume: bool, force: bool) -> None:
        self.folder = folder
        self.runs = folder / "runs"
        refuse_dangerous_place(folder)
        _refuse_link_or_file(folder)
        try:
            exists = folder.is_dir() and any(folder.iterdir())
        except OSError as error:
            raise OutputError(f"{folder}: cannot read it: {error.strerror}") from None
        marked = read_marker(folder, "sweep") is not None
        if exists and not marked:
            raise OutputExistsError(
                f"{folder} already exists and is not a sweep folder this program wrote (it has no {SWEEP_MARKER} "
                "marker); choose another folder; nothing was changed"
            )
        if exists and not (resume or force):
            raise OutputExistsError(
                f"{folder} already holds a sweep; continue it with --resume (resume=True) "
                "or redo it with --force (force=True)"
            )
        _make_parent(folder)
        self._lock = _locked(folder, wait=False)
        try:
            self._lock.__enter__()
        except BlockingIOError:
            raise OutputError(f"{folder}: another sweep is writing into it; wait until it has finished") from None
        try:
            if self.runs.is_dir():
                with _locked(self.runs):
                    _tidy(self.runs, None)
            self._check_runs(run_names)
            _make_parent(self.runs)
            self.mark(complete=False)
        except BaseException:
            self.close()
            raise

    def _check_runs(self, names: Iterable[str]) -> None:
        taken = []
        for name in names:
            path = self.runs / name
            ours = path.is_dir() and (is_our_run_folder(path) or _empty(path))
            if path.is_symlink() or (path.exists() and not ours):
                taken.append(name)
        if taken:
            raise OutputExistsError(
                f"{self.runs} holds {name_listing(taken)}, which are not run folders this program wrote; "
                "move them away or choose another sweep folder; nothing was changed"
            )

    def mark(self, complete: bool) -> None:
        """Write the sweep marker (``complete``: the sweep finished, every point ran or the stopping rule was met).

        Raises:
            OutputError: the folder is not writable.
        """
        try:
            write_text_atomic(self.folder / SWEEP_MARKER, marker_text("sweep", complete=complete))
        except OSError as error:
            raise OutputError(f"cannot write in {self.folder}: {error.strerror or error}") from None

    def remove_runs(self) -> None:
        """Remove the sweep's own runs (``runs/NNNN`` with a run marker); anything else stays."""
        with _locked(self.runs):
            _tidy(self.runs, None)
            for entry in os.scandir(self.runs):
                if _RUN_NUMBER.match(entry.name):
                    remove_run_folder(self.runs / entry.name)

    def close(self) -> None:
        """Release the lock."""
        self._lock.__exit__(None, None, None)

    def __enter__(self) -> SweepFolder:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


def open_sweep_folder(folder: str | Path, run_names: Iterable[str], resume: bool, force: bool) -> SweepFolder:
    """Check and lock a sweep folder before any point runs.

    Args:
        folder: the sweep folder.
        run_names: the names of its points' run folders under ``runs/``.
        resume: continue the sweep there.
        force: redo it (only its own runs are removed).

    Returns:
        The open folder (a context manager releasing its lock).

    Raises:
        OutputExistsError: it holds something that is not a sweep of ours, a sweep and neither
            ``resume`` nor ``force`` is set, or ``runs/`` holds folders of others where points go.
        OutputError: a refused place, a sweep already writing there, or not writable.
    """
    return SweepFolder(Path(folder), run_names, resume, force)
