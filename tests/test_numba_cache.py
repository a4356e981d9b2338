"""A read-only install: a copy of the package nobody may write, used by a process whose home is read-only too."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import uvms_mission
from uvms_mission import numba_cache

from .processes import unprivileged

USE_A_KERNEL = """
import os, numpy as np, uvms_mission
from uvms_mission.geometry import cross3
assert uvms_mission.__file__.startswith(os.environ["PYTHONPATH"]), uvms_mission.__file__
print(cross3(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))[2], os.environ.get("NUMBA_CACHE_DIR"))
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


def python(code: str, site: Path, home: Path, scratch: Path) -> subprocess.CompletedProcess:
    environment = {"PATH": os.environ["PATH"], "PYTHONPATH": str(site), "HOME": str(home), "TMPDIR": str(scratch)}
    return subprocess.run(
        [sys.executable, "-c", code],
        env=environment,
        cwd=scratch,
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=unprivileged(),
    )


def cached_kernels(folder: Path) -> list[Path]:
    return list(folder.rglob("*.nbi"))


def test_without_any_writable_folder_but_a_temporary_one_the_kernels_run(read_only_install):
    site, home, scratch = read_only_install
    make_read_only(home)
    # The setting is real: numba alone cannot cache a kernel of this install.
    control = python("import probe", site, home, scratch)
    assert control.returncode != 0 and "cannot cache function 'increment'" in control.stderr
    done = python(USE_A_KERNEL, site, home, scratch)
    assert done.returncode == 0, done.stderr
    value, folder = done.stdout.split()
    assert float(value) == 1.0 and Path(folder).parent == scratch
    assert done.stderr.count("\n") == 1
    assert "nor a per-user cache folder is writable" in done.stderr and folder in done.stderr
    assert cached_kernels(Path(folder))


def test_a_read_only_install_caches_in_the_users_cache_folder_and_says_so_once(read_only_install):
    site, home, scratch = read_only_install
    first = python(USE_A_KERNEL, site, home, scratch)
    assert first.returncode == 0, first.stderr
    folder = home / ".cache" / "uvms-mission" / "numba"
    assert first.stdout.split() == ["1.0", str(folder)]
    said = f"note: {site / 'uvms_mission'} is read-only; numba's compiled kernels are cached in {folder}\n"
    assert first.stderr == said
    assert cached_kernels(folder)
    again = python(USE_A_KERNEL, site, home, scratch)
    assert again.returncode == 0 and again.stdout.split() == ["1.0", str(folder)] and again.stderr == ""


def test_a_cache_folder_set_by_the_user_is_kept(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(numba_cache, "PACKAGE_CACHE", Path("/proc/no-such-folder"))
    assert numba_cache.use_writable_numba_cache() is None
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path)
