"""A plug-in task type with a compiled measurement against the built-in type it copies: warm ex3 steps/s.

The plug-in is written to a module of its own in a temporary folder, as an installed package's
would be: ``minimum_altitude``'s declaration under the name ``plugin_minimum_altitude``, with its
measurement a kernel of its own (the built-in's source, copied), and it is registered as the
entry point of a plug-in is. ex3 runs with its ``min_altitude`` task as the built-in type and with
that task's type replaced by the plug-in (the same row, the same numbers); repetitions alternate
in one process, after a first run of each that loads the kernels. Steps per second over the
simulation's own wall time: median (min-max). The plug-in compiles once, into the user's cache.

    python benchmarks/bench_plugin.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import inspect
import statistics
import sys
import tempfile
import textwrap
from pathlib import Path

REPO = Path(__file__).parent.parent

PLUGIN_HEAD = textwrap.dedent(
    """
    \"\"\"The built-in minimum_altitude, as a plug-in with a compiled measurement of its own.\"\"\"

    from __future__ import annotations

    import math

    from uvms_mission.tasks import kernel, value_of
    from uvms_mission.tasks.minimum_altitude import SLOTS, MinimumAltitude, vertical_rows
    """
)
PLUGIN_CLASS = textwrap.dedent(
    """
    class PluginMinimumAltitude(MinimumAltitude):
        name = "plugin_minimum_altitude"
        summary = "minimum_altitude, as a plug-in"
        compiled = measure
    """
)


def plugin_source() -> str:
    """The plug-in module: the built-in's measurement, its source copied (a kernel of its own)."""
    from uvms_mission.tasks import minimum_altitude

    measure = inspect.getsource(minimum_altitude.measure.py_func)
    return PLUGIN_HEAD + "\n\n" + measure + "\n" + PLUGIN_CLASS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-plugin-") as folder:
        (Path(folder) / "bench_plugin_task.py").write_text(plugin_source())
        sys.path.insert(0, folder)
        import bench_plugin_task

        from uvms_mission import api
        from uvms_mission.simulation.simulate import simulate
        from uvms_mission.tasks.registry import register

        register(bench_plugin_task.PluginMinimumAltitude, "bench_plugin_task")
        mission = REPO / "missions" / "ex3.yaml"
        plans = {
            "built-in `minimum_altitude`": api.compile(api.load(mission)),
            "plug-in `plugin_minimum_altitude`": api.compile(
                api.load(mission, ["tasks.min_altitude.type=plugin_minimum_altitude"])
            ),
        }
        rates: dict[str, list[float]] = {label: [] for label in plans}
        for plan in plans.values():
            assert simulate(plan).summary["engine"] == "compiled"  # loads (or compiles) the kernels
        for _ in range(arguments.repeat):
            for label, plan in plans.items():
                summary = simulate(plan).summary
                rates[label].append(summary["steps"] / summary["wall_time_s"])
    built_in = statistics.median(next(iter(rates.values())))
    print(f"ex3 warm steps/s, median (min-max) of {arguments.repeat} runs; the two alternate")
    print("| ex3 with | steps/s | ratio |")
    print("|---|---:|---:|")
    for label, values in rates.items():
        cell = f"{statistics.median(values):,.0f} ({min(values):,.0f}-{max(values):,.0f})"
        print(f"| {label} | {cell} | {statistics.median(values) / built_in:.2f}x |")


if __name__ == "__main__":
    main()
