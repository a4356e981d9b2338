import os
import time

import pytest

from tests.fuzz import ALIAS_BOMB
from uvms_mission.errors import InputError, UnknownNameError
from uvms_mission.formats.yamlfile import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    NotAFileError,
    load_yaml,
    read_yaml,
    resolve_named_file,
)


def _problems(text, file="f.yaml"):
    with pytest.raises(InputError) as caught:
        load_yaml(text, file)
    return [str(problem) for problem in caught.value.problems]


def test_positions_point_at_keys_and_items():
    data, positions = load_yaml("a:\n  b: [1, 2]\n  c: x\n", "f.yaml")
    assert data == {"a": {"b": [1, 2], "c": "x"}}
    assert positions[("a", "b")] == (2, 3)
    assert positions[("a", "b", 1)] == (2, 10)


def test_a_billion_laughs_is_refused_quickly_at_its_place():
    started = time.perf_counter()
    problems = _problems(f"name: x\nvalue: {ALIAS_BOMB}\n")
    assert time.perf_counter() - started < 30  # expanded it would be 387 million values
    assert len(problems) == 1
    assert problems[0].startswith("f.yaml:2:") and "more than 100000 values; aliases (*name)" in problems[0]


def test_a_recursive_alias_is_refused():
    assert _problems("a: &a [*a]\n") == ["f.yaml:1:4: an alias (*name) refers to a node that contains it"]


@pytest.mark.parametrize(
    "text",
    [
        "a: " + "[" * 400 + "]" * 400,
        "a: " + "[" * 5000 + "]" * 5000,  # beyond libyaml's own limit of 1000
        "a: " + "{b: " * 400 + "1" + "}" * 400,
        "".join(" " * i + "a:\n" for i in range(300)),
    ],
)
def test_nesting_is_limited(text):
    problems = _problems(text)
    assert len(problems) == 1 and f"nested more than {MAX_DEPTH} levels deep" in problems[0]
    assert problems[0].startswith("f.yaml:")
    load_yaml("a: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1), "f.yaml")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("a: !!python/object {x: 1}\n", "f.yaml:1:4: a: unsupported YAML tag !!python/object"),
        ("a: !foo 1\n", "f.yaml:1:4: a: unsupported YAML tag !foo"),
        ("a: !!python/object/apply:os.system [ls]\n", "unsupported YAML tag !!python/object/apply:os.system"),
        ("a: !!set {x, y}\n", "unsupported YAML tag !!set"),
        ("a: !!binary aGVsbG8=\n", "unsupported YAML tag !!binary"),
        ("b: &b {x: 1}\nc:\n  <<: *b\n", "f.yaml:3:3: c: merge keys (<<) are not supported"),
        ("? [1]\n: 3\n", "mapping keys must be plain scalars"),
        ("a: 1\na: 2\n", "f.yaml:2:1: a: duplicate key (first given on line 1)"),
        ('a: "\\ud800"\n', "f.yaml:1:4: a: '\\ud800' is not valid Unicode text (a lone surrogate)"),
        ('"\\udc00": 1\n', "is not valid Unicode text"),
        ("a: x\x00\n", "f.yaml:1:5: character '\\x00' is not allowed in YAML"),
        ("a: \ud800\n", "f.yaml:1:4: character '\\ud800' is not allowed in YAML"),
        ("a: " + "1" * 5000 + "\n", "f.yaml:1:4: a: number too long"),
        ("a: 1\n---\nb: 2\n", "expected a single document in the stream, but found another document"),
        ("a: *nowhere\n", "found undefined alias 'nowhere'"),
    ],
)
def test_hostile_documents_give_one_located_line(text, expected):
    problems = _problems(text)
    assert any(expected in problem for problem in problems), problems
    assert all(problem.startswith("f.yaml") and "\n" not in problem for problem in problems)


def test_plain_tags_keys_as_written_and_text_scalars():
    data, _ = load_yaml("no: 1\n1.50: 2\na: !!str 5\nday: 2024-01-01\neq: =\nnull_value: ~\n", "f.yaml")
    assert data == {"no": 1, "1.50": 2, "a": "5", "day": "2024-01-01", "eq": "=", "null_value": None}


def test_files_must_be_regular_utf8_and_bounded(tmp_path):
    bom = tmp_path / "bom.yaml"
    bom.write_bytes(b"\xef\xbb\xbfa: 1\n")
    assert read_yaml(bom)[0] == {"a": 1}
    latin = tmp_path / "latin.yaml"
    latin.write_bytes("name: x\ndescription: \u00e9t\u00e9\n".encode("latin-1"))
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    expectations = {
        latin: f"{latin}:2:14: not UTF-8 text: byte 0xe9 at offset 21; save the file as UTF-8",
        fifo: f"{fifo}: cannot read file: it is a named pipe, not a regular file",
        tmp_path: f"{tmp_path}: cannot read file: it is a directory, not a regular file",
        big: f"{big}: the file has {MAX_FILE_BYTES + 1} bytes; the limit is {MAX_FILE_BYTES} (1 MiB)",
        tmp_path / "missing.yaml": f"{tmp_path / 'missing.yaml'}: cannot read file: No such file or directory",
    }
    for path, expected in expectations.items():
        with pytest.raises(InputError) as caught:
            read_yaml(path)
        assert [str(problem) for problem in caught.value.problems] == [expected]


def test_named_files_resolve_names_and_paths_and_refuse_the_rest(tmp_path):
    builtin = tmp_path / "builtin"
    builtin.mkdir()
    (builtin / "robust.yaml").write_text("name: robust\n")
    assert resolve_named_file("robust", builtin, "robot") == builtin / "robust.yaml"
    mine = tmp_path / "mine.yaml"
    mine.write_text("name: mine\n")
    assert resolve_named_file(str(mine), builtin, "robot") == mine
    for name in ("a" * 300, "a" * 300 + ".yaml", "a\x00b", "", "../robust"):
        with pytest.raises(UnknownNameError, match=r"valid choices: <path to a robot \.yaml file>, robust"):
            resolve_named_file(name, builtin, "robot")
    for path in ("/dev/zero", str(tmp_path)):
        with pytest.raises(NotAFileError, match="not a robot file"):
            resolve_named_file(path, builtin, "robot")
