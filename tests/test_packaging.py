"""The wheel as users get it, built for real by pip.

That it installs in a fresh environment and runs a shipped example outside the checkout is checked
by ``.ci/run`` (a fresh install compiles the numeric kernels anew: too slow for the test suite).
"""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from uvms_mission import __version__

REPO = Path(__file__).parent.parent
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "uvms_mission", "missions", "schemas")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel built by pip from a copy of the sources (the build writes into the tree it builds)."""
    source = tmp_path_factory.mktemp("source")
    for name in SOURCES:
        if (REPO / name).is_dir():
            ignore = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "*.egg-info")
            shutil.copytree(REPO / name, source / name, symlinks=True, ignore=ignore)
        else:
            shutil.copy2(REPO / name, source / name)
    dist = tmp_path_factory.mktemp("dist")
    command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(dist)]
    done = subprocess.run([*command, str(source)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    (built,) = dist.glob("*.whl")
    return built


def test_wheel_holds_the_examples_the_schemas_and_the_license(wheel):
    assert wheel.name.startswith(f"uvms_mission-{__version__}-")
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        license_files = [name for name in names if name.endswith(".dist-info/licenses/LICENSE")]
        assert license_files and archive.read(license_files[0]) == (REPO / "LICENSE").read_bytes()
        for path in (REPO / "missions").rglob("*.yaml"):
            shipped = f"uvms_mission/data/missions/{path.relative_to(REPO / 'missions').as_posix()}"
            assert archive.read(shipped) == path.read_bytes(), shipped
        for path in (REPO / "schemas").glob("*.json"):
            assert archive.read(f"uvms_mission/data/schemas/{path.name}") == path.read_bytes()
        for folder in ("robots", "vehicles", "sites"):
            for path in (REPO / "uvms_mission" / "data" / folder).glob("*.yaml"):
                assert archive.read(f"uvms_mission/data/{folder}/{path.name}") == path.read_bytes(), path
        metadata = archive.read(f"uvms_mission-{__version__}.dist-info/METADATA").decode()
    assert "License-Expression: MIT" in metadata and "Provides-Extra: pandas" in metadata
