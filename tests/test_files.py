"""Files written whole: a reader sees the old file or the new one, never half of one, and no leftovers."""

import pytest

from uvms_mission.base.files import write_text_atomic, written_whole


def test_a_file_appears_whole_once_the_block_ends(tmp_path):
    path = tmp_path / "deep" / "report.html"
    with written_whole(path) as staging:
        staging.write_text("half")
        assert not path.exists() and staging.parent == path.parent and staging.name.startswith(".report.html.")
        staging.write_text("whole")
    assert path.read_text() == "whole" and [p.name for p in path.parent.iterdir()] == ["report.html"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary_one(tmp_path):
    path = write_text_atomic(tmp_path / "summary.json", "old")
    with pytest.raises(RuntimeError), written_whole(path) as staging:
        staging.write_text("half of the new")
        raise RuntimeError("disk full")
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_two_writers_of_one_file_never_share_a_temporary_name(tmp_path):
    path = tmp_path / "report.html"
    with written_whole(path) as first, written_whole(path) as second:
        assert first != second
        first.write_text("first")
        second.write_text("second")
    assert path.read_text() == "first"  # the last rename wins, whole
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]
