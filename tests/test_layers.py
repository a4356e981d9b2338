"""The layers of the package point one way (docs/architecture.md), and start-up stays light.

The contract is import-linter's, in pyproject.toml; the checks of what a command imports run in
fresh interpreters, since a test process has imported everything already.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).parent.parent


def _imports_after(statement: str) -> set[str]:
    code = f"import sys\n{statement}\nprint(' '.join(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO)
    return set(result.stdout.split())


def test_the_import_graph_keeps_the_layers():
    lint_imports = Path(sys.executable).parent / "lint-imports"
    result = subprocess.run([str(lint_imports), str(REPO / "pyproject.toml")], capture_output=True, text=True, cwd=REPO)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 kept, 0 broken" in result.stdout  # the layers, and run files that know no schema


def test_the_step_loop_imports_no_file_format():
    modules = _imports_after("import uvms_mission.simulation.simulate")
    assert "uvms_mission.simulation.simulate" in modules
    assert not {"pydantic", "yaml"} & modules
    assert not any(
        name.startswith(("uvms_mission.formats.mission", "uvms_mission.formats.site_file")) for name in modules
    )


@pytest.mark.parametrize(
    "statement",
    [
        "from uvms_mission.cli import app",
        "from uvms_mission.formats.mission.compile import compile_mission",
        "from uvms_mission.formats.mission.schema import mission_json_schema; mission_json_schema()",
    ],
)
def test_commands_that_do_not_simulate_import_no_numba(statement):
    assert "numba" not in _imports_after(statement)


def test_validating_a_mission_compiles_nothing():
    modules = _imports_after("from uvms_mission.api import compile, load; compile(load('missions/ex6.yaml'))")
    assert "numba" not in modules


def _imports_of_command(*arguments: str) -> set[str]:
    """The modules a fresh ``uvms ARGUMENTS`` process has imported when the command is done."""
    statement = (
        "import contextlib, io\n"
        f"sys.argv = ['uvms', *{list(arguments)!r}]\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        "    from uvms_mission.cli import main; main()"
    )
    return _imports_after(statement)


# What start-up leaves out: the step loop, the sweep machinery, figures, the viewer, the run files.
NOT_AT_START_UP = {
    "numba",
    "matplotlib",
    "uvms_mission.simulation.simulate",
    "uvms_mission.simulation.step",
    "uvms_mission.runs.results",
    "uvms_mission.sweep.executors",
    "uvms_mission.viz",
    "uvms_mission.viewer.link",
}


def test_validating_a_mission_imports_what_validating_needs_only():
    modules = _imports_of_command("validate", "missions/ex3.yaml")
    assert {"uvms_mission.formats.mission.compile", "uvms_mission.cli.validate"} <= modules  # the command ran
    assert not (NOT_AT_START_UP | {"rich", "uvms_mission.sweep.loader", "uvms_mission.sweep.schema"}) & modules
    # Of the commands, only validate's module.
    assert {name for name in modules if name.startswith("uvms_mission.cli.")} == {
        "uvms_mission.cli.app",
        "uvms_mission.cli.help",
        "uvms_mission.cli.output",
        "uvms_mission.cli.validate",
    }


def test_help_imports_no_library_and_the_reference_commands_no_step_loop():
    help_modules = _imports_of_command("--help")
    assert "uvms_mission.cli.sweep" in help_modules  # every command listed
    assert not {"numpy", "pydantic", "yaml", "uvms_mission.formats.mission.schema"} & help_modules
    for arguments in (["tasks"], ["tasks", "alignment"], ["schema"]):
        assert not NOT_AT_START_UP & _imports_of_command(*arguments), arguments
    assert "rich" not in _imports_of_command("schema")


@pytest.mark.parametrize("statement", ["from uvms_mission.cli import app", "import uvms_mission.export"])
def test_the_foxglove_extra_is_imported_only_when_used(statement):
    modules = _imports_after(statement)
    assert not {"foxglove", "mcap", "google.protobuf"} & modules
    # The export package loads its modules on first use: the CLI's start-up does not grow.
    assert {name for name in modules if name.startswith("uvms_mission.export.")} <= {
        "uvms_mission.export.server_address"
    }


def test_the_export_package_offers_every_name_it_lists():
    import uvms_mission.export as export

    for name in export.__all__:
        assert name.isupper() or getattr(export, name).__module__.startswith("uvms_mission.export.")
    with pytest.raises(AttributeError):
        export.no_such_name  # noqa: B018


def test_the_command_line_imports_optuna_and_scipy_only_when_a_command_needs_them():
    # uvms validate's start-up does not grow with uvms tune or the success intervals.
    modules = _imports_after("from uvms_mission.cli import app")
    assert not {name for name in modules if name.split(".")[0] in ("optuna", "scipy", "sqlalchemy")}


def _module_imports() -> dict[str, set[str]]:
    """Every module of the package and the package modules it imports (at the top or in a function)."""
    package = REPO / "uvms_mission"
    modules = {}
    for path in package.rglob("*.py"):
        parts = path.relative_to(REPO).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("uvms_mission"):
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    graph[name].add(full if full in modules else node.module)
            elif isinstance(node, ast.Import):
                graph[name].update(alias.name for alias in node.names if alias.name in modules)
    return graph


def test_no_module_imports_one_that_imports_it_back():
    # The package's own __init__ names the public API lazily (it imports on first use): left out.
    graph = {name: targets - {"uvms_mission"} for name, targets in _module_imports().items() if name != "uvms_mission"}
    cycles = []
    for start in graph:
        stack, seen = [(start, (start,))], set()
        while stack:
            node, path = stack.pop()
            for target in graph.get(node, ()):
                if target == start:
                    cycles.append(" -> ".join((*path, start)))
                elif target in graph and target not in seen:
                    seen.add(target)
                    stack.append((target, (*path, target)))
    assert not cycles, "import cycles:\n" + "\n".join(sorted(set(cycles)))
