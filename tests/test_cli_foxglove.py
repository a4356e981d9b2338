"""The Foxglove options of ``uvms run`` and ``uvms replay``: a bare ``--foxglove``, and the option checks."""

from __future__ import annotations

from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.cli.foxglove import with_default_port


def test_a_bare_foxglove_gets_the_default_port():
    assert with_default_port(["m.yaml", "--foxglove"]) == ["m.yaml", "--foxglove", "8765"]
    assert with_default_port(["--foxglove", "m.yaml"]) == ["--foxglove", "8765", "m.yaml"]
    assert with_default_port(["--foxglove", "-q", "m.yaml"]) == ["--foxglove", "8765", "-q", "m.yaml"]
    assert with_default_port(["m.yaml", "--foxglove", "9000"]) == ["m.yaml", "--foxglove", "9000"]
    assert with_default_port(["m.yaml", "--", "--foxglove"]) == ["m.yaml", "--", "--foxglove"]


def test_option_problems_are_input_errors(tmp_path):
    runner = CliRunner()
    cases = [
        (["run", "ex3", "--foxglove-host", "0.0.0.0"], "--foxglove-host: needs --foxglove"),
        (["run", "ex3", "--foxglove-wait", "3"], "--foxglove-wait: needs --foxglove"),
        (["run", "ex3", "--foxglove", "70000"], "--foxglove: the port must be in 0..65535"),
        (["run", "ex3", "--foxglove", "--viewer"], "--foxglove: not with --viewer"),
        (["run", "ex3", "--foxglove", "0", "--foxglove-wait", "-1"], "--foxglove-wait: must be >= 0 seconds"),
        (["replay", str(tmp_path), "--foxglove", "-o", str(tmp_path / "r.html")], "--output: not with --foxglove"),
    ]
    for args, message in cases:
        result = runner.invoke(app, [*args, "-o", str(tmp_path / "run")] if args[0] == "run" else args)
        assert result.exit_code == 2, (args, result.output)
        assert message in result.output, (args, result.output)
        assert "Traceback" not in result.output
    assert not (tmp_path / "run").exists()


def test_uvms_replay_foxglove_serves_a_client(tmp_path):
    """The command end to end: a process serving on a free port, a client on loopback receiving every row."""
    import re
    import subprocess
    import sys

    from tests.test_export_foxglove_live import DEADLINE, Client
    from uvms_mission import api

    run_dir = tmp_path / "run"
    result = api.run("missions/ex3.yaml", ["simulation.duration=3"], output=run_dir)
    command = [sys.executable, "-m", "uvms_mission", "replay", str(run_dir), "--foxglove", "0"]
    command += ["--foxglove-wait", "60", "--realtime", "10"]
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as process:
        try:
            assert process.stderr is not None
            line = process.stderr.readline()
            match = re.search(r"serving on (ws://127\.0\.0\.1:\d+)", line)
            assert match, line
            client = Client(match.group(1), ["/tasks/activation"])
            client.start()
            out, err = process.communicate(timeout=120)
            client.publisher_done.set()
            client.join(DEADLINE)
        finally:
            process.kill()
    assert process.returncode == 0, err
    assert f"served {len(result.data)} rows" in out
    assert client.error is None
    activations = client.decoded("/tasks/activation")
    assert [m["alignment"] for m in activations] == result.column("A.alignment").tolist()


def test_a_refused_output_is_refused_before_the_server_waits_for_a_client(tmp_path):
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "notes.txt").write_text("mine")
    # --foxglove-wait 600: without the early check the command would wait ten minutes for a client.
    args = ["run", "ex3", "--foxglove", "0", "--foxglove-wait", "600", "-o", str(tmp_path / "taken")]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 1 and "serving on" not in result.output, result.output
    assert (tmp_path / "taken" / "notes.txt").read_text() == "mine"
