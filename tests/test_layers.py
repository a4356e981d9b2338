"""The layers of the package point one way (docs/architecture.md), and start-up stays light.

The contract is import-linter's, in pyproject.toml; the checks of what a command imports run in
fresh interpreters, since a test process has imported everything already.
"""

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
    result = subprocess.run(
        [str(lint_imports), "--config", str(REPO / "pyproject.toml")], capture_output=True, text=True, cwd=REPO
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 kept, 0 broken" in result.stdout


def test_the_step_loop_imports_no_file_format():
    modules = _imports_after("import uvms_mission.simulate")
    assert "uvms_mission.simulate" in modules
    assert not {"pydantic", "yaml"} & modules
    assert not any(name.startswith(("uvms_mission.mission", "uvms_mission.site_file")) for name in modules)


@pytest.mark.parametrize(
    "statement",
    [
        "from uvms_mission.cli import app",
        "from uvms_mission.mission.compile import compile_mission",
        "from uvms_mission.mission.schema import mission_json_schema; mission_json_schema()",
    ],
)
def test_commands_that_do_not_simulate_import_no_numba(statement):
    assert "numba" not in _imports_after(statement)


def test_validating_a_mission_compiles_nothing():
    modules = _imports_after("from uvms_mission.api import compile, load; compile(load('missions/ex6.yaml'))")
    assert "numba" not in modules


def test_the_command_line_imports_optuna_and_scipy_only_when_a_command_needs_them():
    # uvms validate's start-up does not grow with uvms tune or the success intervals.
    modules = _imports_after("from uvms_mission.cli import app")
    assert not {name for name in modules if name.split(".")[0] in ("optuna", "scipy", "sqlalchemy")}
