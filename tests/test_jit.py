"""Kernels: plain Python until activation, compiled dispatchers after, whenever they were marked."""

import importlib
import textwrap

from uvms_mission import jit

LATE_MODULE = textwrap.dedent(
    """
    from uvms_mission.jit import kernel


    @kernel
    def inner(x):
        return 2.0 * x


    @kernel
    def outer(x):
        return inner(x) + 1.0
    """
)


def test_kernels_of_a_module_imported_after_activation_call_each_other(tmp_path, monkeypatch):
    # A script that computes something (activating the core) and then imports the step loop, or
    # a plug-in loaded late, marks its kernels while active: compiled callers must find them.
    jit.activate()
    (tmp_path / "late_kernels.py").write_text(LATE_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("late_kernels")
    assert module.outer(3.0) == 7.0
    assert jit.compiled_form(module.inner) is module.inner  # already the dispatcher
