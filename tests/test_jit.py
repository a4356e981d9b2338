"""Kernels: plain Python until activation, compiled after; content keys; the private cache folder."""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from uvms_mission.base import jit
from uvms_mission.base.arrays import FloatArray, IntMatrix

from .processes import unprivileged

LATE_MODULE = textwrap.dedent(
    """
    from uvms_mission.base.jit import kernel

    SCALE = {scale}


    @kernel
    def inner(x):
        return SCALE * x


    @kernel
    def outer(x):
        return inner(x) + 1.0


    @kernel
    def unrelated(x):
        return x - 1.0
    """
)


def load(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, scale: float):  # type: ignore[no-untyped-def]
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / f"{name}.py").write_text(LATE_MODULE.format(scale=scale))
    monkeypatch.syspath_prepend(str(tmp_path))
    return importlib.import_module(name)


def test_kernels_of_a_module_imported_after_activation_call_each_other(tmp_path, monkeypatch):
    # A script that computes something (activating the core) and then imports the step loop, or
    # a plug-in loaded late, marks its kernels while active: compiled callers must find them.
    jit.activate()
    module = load(tmp_path, monkeypatch, "late_kernels", 2.0)
    assert module.outer(3.0) == 7.0
    # No name is rebound: the module still holds the marked functions.
    assert isinstance(module.inner, jit.Kernel) and isinstance(module.outer, jit.Kernel)


def test_a_key_follows_the_code_the_constants_and_the_callees(tmp_path, monkeypatch):
    first = load(tmp_path / "a", monkeypatch, "keyed_a", 2.0)
    twin = load(tmp_path / "b", monkeypatch, "keyed_b", 2.0)
    # The same code and constants under another module name: another kernel (the name is in the key).
    assert jit.content_key(first.outer) != jit.content_key(twin.outer)
    keys = {name: jit.content_key(getattr(first, name)) for name in ("inner", "outer", "unrelated")}
    with monkeypatch.context() as patch:
        jit._keys.clear()
        patch.setattr(first, "SCALE", 3.0)
        changed = {name: jit.content_key(getattr(first, name)) for name in keys}
    jit._keys.clear()
    # A constant the callee reads changes its key and its caller's, not an unrelated kernel's.
    assert changed["inner"] != keys["inner"] and changed["outer"] != keys["outer"]
    assert changed["unrelated"] == keys["unrelated"]


def test_a_key_follows_how_a_kernel_compiles(tmp_path, monkeypatch):
    # The same code inlined or called, with or without a C wrapper, is another compiled form: a
    # cached caller of the other form must not be loaded.
    keys = []
    for variant, decorator in enumerate(("@kernel", "@kernel(inline=True)")):
        folder = tmp_path / str(variant)
        folder.mkdir()
        source = LATE_MODULE.format(scale=2.0).replace("@kernel\ndef inner", decorator + "\ndef inner")
        (folder / "flagged_kernels.py").write_text(source)
        monkeypatch.syspath_prepend(str(folder))
        monkeypatch.delitem(sys.modules, "flagged_kernels", raising=False)
        module = importlib.import_module("flagged_kernels")
        jit._keys.clear()
        keys.append([jit.content_key(getattr(module, name)) for name in ("inner", "outer", "unrelated")])
    assert keys[0][0] != keys[1][0] and keys[0][1] != keys[1][1]
    assert keys[0][2] == keys[1][2]
    jit.as_kernel(module.unrelated, signature=lambda: None)  # a unit now: compiled with a C wrapper
    assert jit.content_key(module.unrelated) != keys[1][2]
    jit._keys.clear()


def test_a_key_follows_the_field_names_of_a_named_tuple_constant(monkeypatch):
    from collections import namedtuple

    from uvms_mission.tasks import alignment

    before = jit.content_key(alignment.measure)
    swapped = namedtuple("Swapped", ["dofs", "target", "end"])(*alignment.SLOTS)  # same values, names moved
    with monkeypatch.context() as patch:
        jit._keys.clear()
        patch.setattr(alignment, "SLOTS", swapped)
        after = jit.content_key(alignment.measure)
    jit._keys.clear()
    assert after != before


def test_a_key_follows_the_defaults_of_a_kernel_and_of_its_callees(monkeypatch):
    from uvms_mission.tasks import altitude, forms

    before = jit.content_key(forms.value_of), jit.content_key(altitude.measure)
    with monkeypatch.context() as patch:
        jit._keys.clear()
        # An omitted argument's default is compiled in: another default is another kernel.
        patch.setattr(forms.value_of.py_func, "__defaults__", (0, 0))
        after = jit.content_key(forms.value_of), jit.content_key(altitude.measure)
    jit._keys.clear()
    assert after[0] != before[0] and after[1] != before[1]


def test_a_key_follows_the_optimization_level(monkeypatch):
    from uvms_mission.tasks import altitude

    def key_with(level: str | None) -> str:
        with monkeypatch.context() as patch:
            jit._keys.clear()
            if level is None:
                patch.delenv("NUMBA_OPT", raising=False)
            else:
                patch.setenv("NUMBA_OPT", level)
            return jit.content_key(altitude.measure)

    default = key_with(None)
    jit._keys.clear()
    # Code compiled at another level is another entry; the default level is ours, named or not.
    assert key_with("3") != default
    assert key_with(str(jit.OPTIMIZATION_LEVEL)) == default
    assert key_with("fast") == default  # not a level numba takes: ours
    jit._keys.clear()


COMPILE_AND_REPORT_LEVELS = """
import json
import numpy as np
from numba.core import config, event
from uvms_mission.base import jit
from uvms_mission.math.geometry import cross3
levels = []
class Listener(event.Listener):
    def on_start(self, happened):
        levels.append(int(config.OPT))
    def on_end(self, happened):
        pass
jit.activate()
before = config.OPT
with event.install_listener("numba:compile", Listener()):
    cross3(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
print(json.dumps({"levels": sorted(set(levels)), "restored": config.OPT is before}))
"""


@pytest.mark.parametrize(("given", "expected"), [(None, jit.OPTIMIZATION_LEVEL), ("2", 2)])
def test_kernels_compile_at_our_level_and_leave_numbas_setting_alone(tmp_path, given, expected):
    environment = {**os.environ, "XDG_CACHE_HOME": str(tmp_path), "UVMS_MISSION_KERNEL_CACHE": ""}
    environment.pop("NUMBA_CACHE_DIR", None)
    environment.pop("NUMBA_OPT", None)
    if given is not None:
        environment["NUMBA_OPT"] = given
    done = subprocess.run(
        [sys.executable, "-c", COMPILE_AND_REPORT_LEVELS], env=environment, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    # Every compile (the kernel's, of what it calls) at the level; numba's setting back as it was.
    assert json.loads(done.stdout) == {"levels": [expected], "restored": True}


def test_keys_are_the_same_in_every_process():
    code = (
        "from uvms_mission.base import jit; from uvms_mission.simulation import step; "
        "print(jit.content_key(step.run_steps))"
    )
    keys = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout for _ in range(2)}
    assert len(keys) == 1 and len(keys.pop().strip()) == 20


def test_an_edit_to_a_module_without_kernels_changes_no_key():
    # The step loop's key reads the kernels and constants it uses, not the modules that merely sit
    # beside it: the command-line layer is not in it.
    code = textwrap.dedent(
        """
        import sys
        from uvms_mission.simulation import step
        from uvms_mission.base import jit
        before = jit.content_key(step.run_steps)
        import uvms_mission.cli.app as app
        app.HELP_TEXT_EDITED = "a help text"
        jit._keys.clear()
        print(before == jit.content_key(step.run_steps))
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "True", done.stderr


def test_private_folder_refuses_links_files_and_foreign_folders(tmp_path):
    target = tmp_path / "real"
    target.mkdir(mode=0o700)
    link = tmp_path / "link"
    link.symlink_to(target)
    assert "symbolic link" in jit.private_folder(link)
    (tmp_path / "file").write_text("x")
    assert "not a directory" in jit.private_folder(tmp_path / "file")
    loose = tmp_path / "loose"
    loose.mkdir()
    os.chmod(loose, 0o777)
    assert jit.private_folder(loose) is None  # ours: tightened
    assert os.stat(loose).st_mode & 0o777 == 0o700
    fresh = tmp_path / "fresh" / "deeper"
    assert jit.private_folder(fresh) is None and os.stat(fresh).st_mode & 0o777 == 0o700
    if os.geteuid() == 0:
        foreign = tmp_path / "foreign"
        foreign.mkdir(mode=0o700)
        os.chown(foreign, 65534, 65534)
        assert "another user" in jit.private_folder(foreign)


USE_A_KERNEL = """
import numpy as np
from uvms_mission.base import jit
from uvms_mission.math.geometry import cross3
jit.activate()
print(cross3(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))[2], jit.cache_dir())
"""


@pytest.mark.skipif(os.geteuid() != 0, reason="creating another user's folder needs root")
def test_a_fallback_folder_planted_by_another_user_is_neither_read_nor_written(tmp_path):
    home, scratch = tmp_path / "home", tmp_path / "tmp"
    home.mkdir()
    scratch.mkdir()
    os.chmod(home, 0o555)  # no user cache folder: the fallback would be used
    planted = scratch / f"uvms-mission-{os.getuid()}"
    (planted / "kernels").mkdir(parents=True)
    bait = planted / "kernels" / "bait.nbi"
    bait.write_text("not a cache index")
    for path in (planted, planted / "kernels", bait):
        os.chown(path, 65534, 65534)
    before = sorted((path.name, path.stat().st_mtime_ns) for path in planted.rglob("*"))
    environment = {"PATH": os.environ["PATH"], "HOME": str(home), "TMPDIR": str(scratch)}
    done = subprocess.run(
        [sys.executable, "-c", USE_A_KERNEL],
        env=environment,
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=unprivileged(),
    )
    assert done.returncode == 0, done.stderr
    value, folder = done.stdout.split()
    assert float(value) == 1.0 and folder == "None"
    assert "belongs to another user" in done.stderr and "kernels compile in memory" in done.stderr
    assert done.stderr.count("\n") == 1
    assert sorted((path.name, path.stat().st_mtime_ns) for path in planted.rglob("*")) == before
    os.chmod(home, 0o755)


def test_a_corrupt_cache_entry_is_compiled_again(tmp_path):
    environment = {**os.environ, "XDG_CACHE_HOME": str(tmp_path), "UVMS_MISSION_KERNEL_CACHE": ""}
    first = subprocess.run([sys.executable, "-c", USE_A_KERNEL], env=environment, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    entries = list(Path(first.stdout.split()[1]).rglob("*cross3*"))
    assert entries
    for entry in entries:
        entry.write_bytes(b"\x80\x04garbage")  # a truncated pickle
    again = subprocess.run([sys.executable, "-c", USE_A_KERNEL], env=environment, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert again.stdout.split()[0] == "1.0"


class _Record(NamedTuple):
    values: FloatArray
    grid: IntMatrix
    count: int


class _Wrong(NamedTuple):
    values: list[float]


def test_a_record_type_follows_the_hints_of_its_fields():
    from numba import typeof, types

    example = _Record(np.zeros(3), np.zeros((2, 2), dtype=np.int64), 4)
    assert jit.record_type(_Record) == typeof(example)
    assert jit.record_type(_Record).types == (types.float64[::1], types.int64[:, ::1], types.int64)
    with pytest.raises(TypeError, match=r"_Wrong.values: no numba type for the hint 'list\[float\]'"):
        jit.record_type(_Wrong)


def test_code_size_counts_a_kernel_and_each_kernel_it_calls_once(tmp_path, monkeypatch):
    module = load(tmp_path, monkeypatch, "sized_kernels", 2.0)
    inner, outer = (len(function.py_func.__code__.co_code) for function in (module.inner, module.outer))
    assert jit.code_size(module.inner) == inner
    assert jit.code_size(module.outer) == outer + inner
