import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import typer.main
from typer.testing import CliRunner

from uvms_mission import __version__
from uvms_mission.cli import app
from uvms_mission.cli.app import COMMAND_MODULES, COMMAND_ORDER, module_commands

ASSETS = Path(__file__).parent / "assets"
UVMS = shutil.which("uvms", path=str(Path(sys.executable).parent)) or "uvms"  # the installed script
runner = CliRunner()
COMMANDS = sorted(typer.main.get_command(app).list_commands(None))  # type: ignore[attr-defined]


def help_text(*args: str) -> str:
    result = runner.invoke(app, [*args, "--help"], env={"COLUMNS": "200"}, prog_name="uvms")
    assert result.exit_code == 0, result.output
    return result.output


@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version_prints_the_package_version(flag):
    result = runner.invoke(app, [flag])
    assert result.exit_code == 0
    assert result.stdout == f"uvms-mission {__version__}\n"


def test_python_dash_m_prints_the_version():
    done = subprocess.run(
        [sys.executable, "-m", "uvms_mission", "--version"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"uvms-mission {__version__}"


def test_shell_completion_is_offered_and_completes_commands_and_options():
    top = help_text()
    assert "--install-completion" in top and "--show-completion" in top
    # The shell is named: detecting it reads the parent processes, which depend on how pytest was started.
    script = runner.invoke(app, ["--show-completion", "bash"], prog_name="uvms")
    assert script.exit_code == 0 and "complete -o default -F _uvms_completion uvms" in script.output
    env = {**os.environ, "_UVMS_COMPLETE": "complete_bash", "COMP_WORDS": "uvms ru", "COMP_CWORD": "1"}
    done = subprocess.run([UVMS], env=env, capture_output=True, text=True, timeout=120)
    assert done.stdout.split() == ["run", "runs"]


def test_every_command_is_listed_in_order():
    assert set(COMMANDS) == set(COMMAND_ORDER)
    top = help_text()
    listed = [line.split()[1] for line in top.splitlines() if line.startswith("│ ") and not line.startswith("│ -")]
    assert listed == list(COMMAND_ORDER)


@pytest.mark.parametrize("module", sorted(set(COMMAND_MODULES.values())))
def test_each_module_declares_the_commands_mapped_to_it(module):
    declared = set(module_commands(module))
    assert declared == {name for name, owner in COMMAND_MODULES.items() if owner == module}


@pytest.mark.parametrize("command", COMMANDS)
def test_help_shows_placeholders_as_words_and_flags_without_values(command):
    text = help_text(command)
    # No type names as placeholders: <bool>, <path>, <list[str]>, <int range>; no {file}.
    assert not re.search(r"<(bool|str|int|float|path|file|dir|datetime|uuid|list\[[^>]*\]|\w+ range)>", text), text
    usage = next(line for line in text.splitlines() if "Usage:" in line)
    assert "{" not in usage and "[OPTIONS]" in usage, usage
    for line in text.splitlines():
        # A flag's row goes straight from its name to its help text: no placeholder in between.
        match = re.search(r"(--force|--quiet|--resume|--dry-run|--json|--all|--help)\s+(-\w\s+)?(\S+)", line)
        if match:
            assert not match.group(3).isupper(), line


def test_value_placeholders_read_as_words():
    run_help = help_text("run")
    assert "KEY=VALUE" in run_help and re.search(r"--output\s+-o\s+DIR", run_help)
    assert "Usage: uvms run [OPTIONS] MISSION" in run_help
    sweep_help = help_text("sweep")
    assert re.search(r"--workers\s+-w\s+N\b", sweep_help) and "ADDRESS" in sweep_help
    assert "Usage: uvms validate [OPTIONS] FILE..." in help_text("validate")
    assert "Usage: uvms schema [OPTIONS] [KIND]" in help_text("schema")
    assert "Usage: uvms compare [OPTIONS] RUN_DIR..." in help_text("compare")


def test_a_flag_given_a_value_is_a_usage_error(tmp_path):
    result = runner.invoke(app, ["run", str(ASSETS / "small.yaml"), "--force", "true", "-o", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert "unexpected extra argument" in result.output and "(true)" in result.output
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_brackets_in_help_are_shown_not_taken_for_markup(command):
    # Rich reads "[name]" as a style tag and drops it: pip install 'uvms-mission[foxglove]' lost its extra.
    click_command = typer.main.get_command(app).get_command(None, command)  # type: ignore[attr-defined]
    texts = [click_command.help or ""] + [getattr(p, "help", None) or "" for p in click_command.params]
    shown = " ".join(help_text(command).split())
    for text in texts:
        for bracketed in re.findall(r"[\w'-]*\\?\[[\w,=.-]+\][\w'-]*", text):
            assert bracketed.replace("\\", "") in shown, (command, bracketed)
