"""Where numba keeps the compiled kernels: next to the package's sources, or elsewhere when that is read-only.

numba caches a ``cache=True`` kernel in the ``__pycache__`` folder next to its source, else in a
user-wide folder, and refuses to load the module when neither can be written (an install
read-only for a user without a writable home). :func:`use_writable_numba_cache` picks a folder
before numba is imported: the package's own when writable, else a per-user cache, else a
temporary folder, and says so in one line (stderr) when it first picks a per-user folder, or
every time it has to use a temporary one (kernels are then compiled again by every process).
"""

from __future__ import annotations

import atexit
import logging
import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path

logger = logging.getLogger(__name__)

PACKAGE_CACHE = Path(__file__).parent / "__pycache__"


def _writable(folder: Path) -> bool:
    """Whether files can be created in ``folder`` (made if missing), tested as numba tests it."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _user_cache_folder() -> Path | None:
    base = os.environ.get("XDG_CACHE_HOME")
    if not base:
        try:
            base = str(Path.home() / ".cache")
        except (RuntimeError, KeyError):
            return None
    return Path(base) / "uvms-mission" / "numba"


def _private_temporary_folder() -> Path:
    """``$TMPDIR/uvms-mission-numba-UID``, reused if it is this user's own private folder; else a fresh one."""
    shared = Path(tempfile.gettempdir()) / f"uvms-mission-numba-{os.getuid() if hasattr(os, 'getuid') else 0}"
    try:
        shared.mkdir(mode=0o700, exist_ok=True)
        info = os.lstat(shared)
        # Cached kernels are loaded as code: only a folder nobody else can write is reused.
        private = stat.S_ISDIR(info.st_mode) and info.st_mode & 0o077 == 0
        if private and (not hasattr(os, "getuid") or info.st_uid == os.getuid()) and _writable(shared):
            return shared
    except OSError:
        pass
    fresh = Path(tempfile.mkdtemp(prefix="uvms-mission-numba-"))
    atexit.register(shutil.rmtree, fresh, ignore_errors=True)
    return fresh


def use_writable_numba_cache() -> Path | None:
    """Point numba's cache (``NUMBA_CACHE_DIR``) at a writable folder when the package's is not.

    Must run before numba is imported (if it already was, its configuration is updated too). A
    ``NUMBA_CACHE_DIR`` set by the user is left as it is; so are spawned workers, which inherit the
    parent's choice through the environment.

    Returns:
        The cache folder chosen, or None when numba's default (next to the sources) is used.
    """
    if os.environ.get("NUMBA_CACHE_DIR") or _writable(PACKAGE_CACHE):
        return None
    folder = _user_cache_folder()
    if folder is not None:
        existed = folder.is_dir()
        if _writable(folder):
            if not existed:
                logger.warning(
                    f"note: {PACKAGE_CACHE.parent} is read-only; numba's compiled kernels are cached in {folder}"
                )
            return _use(folder)
    try:
        folder = _private_temporary_folder()
    except OSError:
        logger.warning("note: no writable folder for numba's cache; set NUMBA_CACHE_DIR to one")
        return None
    logger.warning(
        f"note: neither {PACKAGE_CACHE.parent} nor a per-user cache folder is writable; numba's compiled kernels "
        f"are cached in {folder} (set NUMBA_CACHE_DIR to keep them elsewhere)"
    )
    return _use(folder)


def _use(folder: Path) -> Path:
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    config = sys.modules.get("numba.core.config")
    if config is not None:
        config.CACHE_DIR = str(folder)  # type: ignore[attr-defined]
    return folder
