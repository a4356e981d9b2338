"""The fuzz campaign of tests/fuzz.py on a CI budget, and a sample of its cases through the real CLI."""

import os
import subprocess
import sys
from collections import Counter

from tests.fuzz import KINDS, REPO, make_case, run_fuzz, write_case

# A few hundred cases: every kind at least a dozen times. UVMS_FUZZ_CASES / UVMS_FUZZ_SEED change it.
CASES = int(os.environ.get("UVMS_FUZZ_CASES", "300"))
SEED = int(os.environ.get("UVMS_FUZZ_SEED", "2024"))


def test_every_fuzzed_input_is_valid_or_a_located_input_error(tmp_path):
    report = run_fuzz(CASES, SEED, workers=2, folder=tmp_path)
    assert len(report.results) == CASES
    assert not report.failures, f"{report.table()}\n{report.describe_failures()}"
    kinds = Counter(result.case.kind for result in report.results)
    assert set(kinds) == set(KINDS)
    outcomes = Counter(result.outcome for result in report.results)
    # Mutations are not all fatal (a BOM, a tiny number) and most are: both must occur.
    assert outcomes["valid"] > CASES // 20 and outcomes["located"] > CASES // 2


def test_the_fuzzer_catches_a_crash_and_a_hang(tmp_path, monkeypatch):
    # The harness itself: a worker that dies or stops answering is a failure of that case, and
    # the campaign goes on with a fresh worker.
    import tests.fuzz as fuzz

    monkeypatch.setattr(fuzz, "DEFAULT_TIMEOUT", 3.0)
    original = fuzz.make_case

    def sabotaged(seed, index):
        case = original(seed, index)
        if index == 0:
            case.what = "crash"
        if index == 1:
            case.what = "hang"
        return case

    monkeypatch.setattr(fuzz, "make_case", sabotaged)
    report = fuzz.run_fuzz(3, SEED, workers=1, timeout=3.0, folder=tmp_path)
    assert [result.outcome for result in report.results[:2]] == ["crash", "hang"]
    assert not report.results[2].failed
    assert "python -m tests.fuzz --seed" in report.describe_failures()


def test_sampled_fuzz_cases_through_uvms_validate_print_no_traceback(tmp_path):
    entries = []
    for index in range(0, CASES, 7):
        case = make_case(SEED, index)
        if case.overrides:
            continue
        entries.append(write_case(case, tmp_path / f"case-{index}"))
    assert len(entries) >= 30
    for chunk in (entries[: len(entries) // 2], entries[len(entries) // 2 :]):
        result = subprocess.run(
            [sys.executable, "-m", "uvms_mission", "validate", *map(str, chunk)],
            cwd=REPO,
            capture_output=True,
            timeout=300,
        )
        output = (result.stdout + result.stderr).decode("utf-8", "replace")
        assert result.returncode in (0, 2), output[-3000:]
        assert "Traceback" not in output, output[-3000:]
        assert "Warning" not in output, output[-3000:]
        # One line per problem or ok: every line names one of the files or an option.
        for line in output.splitlines():
            assert line.startswith(("ok ", "--set", str(tmp_path), "/")), line
