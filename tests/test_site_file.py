import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from uvms_mission.errors import InputError
from uvms_mission.formats.site_file import BUILTIN_SITES_DIR, MAX_HEIGHTMAP_CELLS, load_site


def _site(tmp_path: Path, seafloor=None, **fields) -> Path:
    data = yaml.safe_load((BUILTIN_SITES_DIR / "dexrov_site.yaml").read_text())
    if seafloor is not None:
        data["seafloor"] = seafloor
    data.update(fields)
    path = tmp_path / "site.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _heightmap(tmp_path: Path, content: bytes | None, file="grid.csv", spacing=(1, 2)) -> Path:
    if content is not None:
        (tmp_path / file).write_bytes(content)
    return _site(tmp_path, {"type": "heightmap", "file": file, "origin": [0, 0], "spacing": list(spacing)})


def _problems(path: Path) -> list[str]:
    with pytest.raises(InputError) as caught, warnings.catch_warnings():
        warnings.simplefilter("error")  # an empty grid must not warn on its way to the message
        load_site(path)
    return [str(problem) for problem in caught.value.problems]


def test_a_heightmap_grid_is_read_with_comments_and_blank_lines(tmp_path):
    site = load_site(_heightmap(tmp_path, b"# heights [m]\n-31,-31.5,-32\n\n-31.2,-31,-30\n"))
    np.testing.assert_array_equal(site.seafloor.heights, [[-31, -31.5, -32], [-31.2, -31, -30]])
    assert site.seafloor.height(1.0, 2.0) == -31.0


@pytest.mark.parametrize(
    ("content", "file", "spacing", "expected"),
    [
        (b"", "grid.csv", (1, 2), "the grid is empty"),
        (b"# nothing\n\n", "grid.csv", (1, 2), "the grid is empty"),
        (b"1,2\nnan,2\n", "grid.csv", (1, 2), "line 2, value 1 is not a finite number"),
        (b"1,2,3\n1,2\n", "grid.csv", (1, 2), "line 2 has 2 values; the first row has 3"),
        (b"1,2\n3,password\n", "grid.csv", (1, 2), "line 2, value 2 is not a number"),
        ("1,2\n3,\u00e9\n".encode("latin-1"), "grid.csv", (1, 2), "not UTF-8 text: byte 0xe9 at offset 6"),
        (None, "/dev/zero", (1, 2), "it is a device, not a regular file"),
        (None, "missing.csv", (1, 2), "cannot read file: No such file or directory"),
        (None, "x" * 300 + ".csv", (1, 2), "cannot read file: File name too long"),
        (b"1,2\n", "grid.csv", (math.nan, 1), "finite number"),
        (b"1,2\n", "grid.csv", (0, 1), "spacing must be positive"),
    ],
)
def test_heightmap_problems_name_the_file_not_its_content(tmp_path, content, file, spacing, expected):
    path = _heightmap(tmp_path, content, file, spacing)
    problems = _problems(path)
    assert len(problems) == 1 and expected in problems[0], problems
    assert problems[0].startswith(f"{path}:")
    assert "password" not in problems[0]


def test_heightmap_size_is_limited(tmp_path):
    columns = 1001
    rows = MAX_HEIGHTMAP_CELLS // columns + 1
    grid = (b",".join([b"1"] * columns) + b"\n") * rows
    problems = _problems(_heightmap(tmp_path, grid))
    assert len(problems) == 1 and f"more than {MAX_HEIGHTMAP_CELLS} values" in problems[0]


@pytest.mark.parametrize(
    ("fields", "expected"),
    [
        ({"points": {"deep": [0, 0, float("-inf")]}}, r"points\.deep\[2\]: expected a finite number, got -inf"),
        ({"points": {"p": [0, 0, "10**400"]}}, r"points\.p\[2\]: '10\*\*400' is too large"),
        (
            {"objects": [{"name": "o", "shape": "cylinder", "centre": [0, 0, 0], "radius": 1, "axis": [0, 0, 0]}]},
            r"objects\[0\]\.axis: .*finite, non-zero length",
        ),
        (
            {"objects": [{"name": "o", "shape": "sphere", "centre": [0, 0, 0], "radius": float("nan")}]},
            r"objects\[0\]\.radius: .*finite number",
        ),
    ],
)
def test_site_numbers_are_finite(tmp_path, fields, expected):
    problems = _problems(_site(tmp_path, **fields))
    assert any(re.search(expected, p) for p in problems), problems
