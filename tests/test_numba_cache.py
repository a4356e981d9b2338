"""A read-only install: a copy of the package nobody may write, used by a process whose home is read-only too.

The compiled kernels are cached in the user's cache folder (never next to the sources), else in a
temporary folder, said once on stderr, so that such an install runs.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import uvms_mission

from .processes import unprivileged

USE_A_KERNEL = """
import os, numpy as np, uvms_mission
from uvms_mission.base import jit
from uvms_mission.math.geometry import cross3
assert uvms_mission.__file__.startswith(os.environ["PYTHONPATH"]), uvms_mission.__file__
jit.activate()
print(cross3(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))[2], jit.cache_dir())
"""
PROBE = "from numba import njit\n\n\n@njit(cache=True)\ndef increment(x):\n    return x + 1\n"


def make_read_only(path: Path) -> None:
    for folder, _, files in os.walk(path):
        for name in files:
            os.chmod(os.path.join(folder, name), 0o444)
        os.chmod(folder, 0o555)


def make_writable(path: Path) -> None:
    for folder, _, _ in os.walk(path):
        os.chmod(folder, 0o755)


@pytest.fixture
def read_only_install(tmp_path):
    site, home, scratch = tmp_path / "site", tmp_path / "home", tmp_path / "tmp"
    package = Path(uvms_mission.__file__).parent
    shutil.copytree(package, site / "uvms_mission", ignore=shutil.ignore_patterns("__pycache__"))
    (site / "probe.py").write_text(PROBE)
    home.mkdir()
    scratch.mkdir()
    make_read_only(site)
    yield site, home, scratch
    make_writable(site)
    make_writable(home)


def python(code: str, site: Path, home: Path, scratch: Path, **extra: str) -> subprocess.CompletedProcess:
    environment = {"PATH": os.environ["PATH"], "PYTHONPATH": str(site), "HOME": str(home), "TMPDIR": str(scratch)}
    return subprocess.run(
        [sys.executable, "-c", code],
        env={**environment, **extra},
        cwd=scratch,
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=unprivileged(),
    )


def test_without_any_writable_folder_but_a_temporary_one_the_kernels_run(read_only_install):
    site, home, scratch = read_only_install
    make_read_only(home)
    # The setting is real: numba alone cannot cache a kernel of this install.
    control = python("import probe", site, home, scratch)
    assert control.returncode != 0 and "cannot cache function 'increment'" in control.stderr
    done = python(USE_A_KERNEL, site, home, scratch)
    assert done.returncode == 0, done.stderr
    value, folder = done.stdout.split()
    assert float(value) == 1.0 and Path(folder).is_relative_to(scratch)
    assert done.stderr.count("\n") == 1
    assert "; compiled kernels are cached in" in done.stderr and folder in done.stderr
    assert list(Path(folder).rglob("*.nbi"))


def test_a_read_only_install_caches_in_the_users_cache_folder_quietly(read_only_install):
    site, home, scratch = read_only_install
    first = python(USE_A_KERNEL, site, home, scratch)
    assert first.returncode == 0, first.stderr
    value, folder = first.stdout.split()
    assert Path(folder).is_relative_to(home / ".cache" / "uvms-mission")
    assert first.stderr == ""
    assert list(Path(folder).rglob("*.nbi"))
    again = python(USE_A_KERNEL, site, home, scratch)
    assert again.returncode == 0 and again.stdout.split() == [value, folder] and again.stderr == ""


def test_a_cache_folder_set_by_the_user_is_kept(read_only_install, tmp_path):
    site, home, scratch = read_only_install
    chosen = tmp_path / "chosen"
    chosen.mkdir()
    os.chmod(chosen, 0o777)
    done = python(USE_A_KERNEL, site, home, scratch, NUMBA_CACHE_DIR=str(chosen))
    assert done.returncode == 0, done.stderr
    assert Path(done.stdout.split()[1]).is_relative_to(chosen)
