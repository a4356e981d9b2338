"""The documentation holds to the code: the layer table, the links between pages, the README's commands.

The layer table of docs/architecture.md is read against the import-linter contract in
pyproject.toml and the package's files, with no module named here: moving modules into
subpackages keeps this test passing when the table and the contract are changed together.
"""

import re
import subprocess
import sys
import tomllib
from collections import Counter
from pathlib import Path

import pytest

from tests.doc_blocks import PAGES, REPO, marked_block

PACKAGE = REPO / "uvms_mission"
ARCHITECTURE = REPO / "docs" / "architecture.md"

# ----------------------------------------------------------------------------- the layer table


def contract_layers() -> list[set[str]]:
    """The layers of the import-linter contract, highest first, as module names relative to the package."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["importlinter"]
    [contract] = [contract for contract in config["contracts"] if contract["type"] == "layers"]
    assert "containers" not in contract, "a layers contract with containers: teach this test to read it"
    root = config["root_package"] + "."
    # "a : b" siblings, "a | b" independent siblings, "(a)" an optional layer: the names either way.
    return [
        {name.strip().strip("()").removeprefix(root) for name in re.split(r"[:|]", layer)}
        for layer in contract["layers"]
    ]


def package_modules() -> dict[str, bool]:
    """Every module of the package by dotted name relative to it, and whether it is a subpackage.

    The package's own ``__init__`` and ``__main__`` stand above every layer and are left out.
    """
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        if parts and parts != ("__main__",):
            modules[".".join(parts)] = is_package
    return modules


TOKEN = re.compile(r"`([^`]+)`|(\()|(\))|([^\s,`()]+)")


def table_modules(cell: str) -> list[tuple[str, bool, bool]]:
    """The modules a cell names: (dotted name, written as a subpackage, at the cell's top level).

    ``name/`` is a subpackage; a parenthesis after it holds its modules, relative to it (and may
    nest: ``models/`` (``dynamics/`` (``plant``))).
    """
    names: list[tuple[str, bool, bool]] = []
    prefixes: list[str] = []
    last_package: str | None = None
    for match in TOKEN.finditer(cell):
        name, opening, closing, stray = match.groups()
        assert not stray, f"only module names in the modules column: {stray!r} in {cell!r}"
        if opening:
            assert last_package is not None, f"a parenthesis follows a subpackage (name/) only: {cell!r}"
            prefixes.append(last_package + ".")
        elif closing:
            assert prefixes, f"unbalanced parenthesis in {cell!r}"
            prefixes.pop()
        else:
            is_package = name.endswith("/")
            dotted = (prefixes[-1] if prefixes else "") + name.rstrip("/").replace("/", ".").removesuffix(".py")
            names.append((dotted, is_package, not prefixes))
            last_package = dotted if is_package else None
            continue
        last_package = None
    assert not prefixes, f"unbalanced parenthesis in {cell!r}"
    return names


def layer_table() -> list[tuple[str, list[tuple[str, bool, bool]]]]:
    """The rows of the table under ``## Layers``: the layer's name and the modules it names."""
    section = ARCHITECTURE.read_text(encoding="utf-8").split("\n## Layers\n", 1)[1].split("\n## ", 1)[0]
    lines = [line for line in section.splitlines() if line.startswith("|")]
    header, _rule, *rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in lines]
    assert header[:2] == ["layer", "modules"], header
    return [(row[0], table_modules(row[1])) for row in rows]


def test_the_layer_table_is_the_contract_in_order():
    layers = contract_layers()
    table = layer_table()
    assert [name for name, _ in table] and len(table) == len(layers), (
        f"docs/architecture.md has {len(table)} layer rows, the contract {len(layers)} layers"
    )
    for (name, modules), layer in zip(table, layers, strict=True):
        top = {dotted for dotted, _, at_top in modules if at_top}
        assert top == layer, f"row {name!r} names {sorted(top)}, the contract's layer holds {sorted(layer)}"


def test_the_layer_table_names_every_module_once():
    actual = package_modules()
    named = Counter(dotted for _, modules in layer_table() for dotted, _, _ in modules)
    twice = sorted(name for name, count in named.items() if count > 1)
    assert not twice, f"named in more than one place of the layer table: {twice}"
    missing = sorted(set(actual) - set(named))
    assert not missing, f"modules missing from the layer table of docs/architecture.md: {missing}"
    unknown = sorted(set(named) - set(actual))
    assert not unknown, f"the layer table names modules that do not exist: {unknown}"
    for _, modules in layer_table():
        for dotted, is_package, _ in modules:
            assert is_package == actual[dotted], f"{dotted} is {'a subpackage' if actual[dotted] else 'a module'}"


def test_the_table_reader_follows_nesting_and_refuses_prose():
    assert table_modules("`models/` (`dynamics/` (`plant`), `robot`), `icat`") == [
        ("models", True, True),
        ("models.dynamics", True, False),
        ("models.dynamics.plant", False, False),
        ("models.robot", False, False),
        ("icat", False, True),
    ]
    with pytest.raises(AssertionError, match="only module names"):
        table_modules("`icat` and more")
    with pytest.raises(AssertionError, match="follows a subpackage"):
        table_modules("`icat` (`chain`)")


# ----------------------------------------------------------------------------- links

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^```.*?^```", re.S | re.M)
CODE_SPAN = re.compile(r"`[^`\n]*`")


def anchors(page: Path) -> set[str]:
    """The anchors GitHub gives a page's headings (lower case, punctuation dropped, spaces as hyphens)."""
    seen: Counter[str] = Counter()
    found = set()
    for line in FENCE.sub("", page.read_text(encoding="utf-8")).splitlines():
        heading = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if heading:
            text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.group(1))
            slug = re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")
            found.add(f"{slug}-{seen[slug]}" if seen[slug] else slug)
            seen[slug] += 1
    return found


def relative_links(page: Path) -> list[str]:
    text = CODE_SPAN.sub("", FENCE.sub("", page.read_text(encoding="utf-8")))
    return [target for target in LINK.findall(text) if not re.match(r"[a-z][a-z0-9+.-]*:", target)]


@pytest.mark.parametrize("page", PAGES, ids=lambda page: str(page.relative_to(REPO)))
def test_every_relative_link_points_at_a_file_and_heading_that_exist(page):
    broken = []
    for target in relative_links(page):
        path, _, anchor = target.partition("#")
        destination = (page.parent / path).resolve() if path else page
        if not destination.exists():
            broken.append(f"{target}: no such file")
        elif anchor and destination.suffix == ".md" and anchor not in anchors(destination):
            broken.append(f"{target}: no heading with the anchor #{anchor}")
    assert not broken, f"{page.relative_to(REPO)}: " + "; ".join(broken)


def test_the_link_checker_sees_links_and_anchors(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# A `code` title: here\n## Twice\n## Twice\n[x](#a-code-title-here) `[no](nowhere.md)`\n")
    assert anchors(page) == {"a-code-title-here", "twice", "twice-1"}
    assert relative_links(page) == ["#a-code-title-here"]


# ----------------------------------------------------------------------------- the quick start


def test_the_quick_start_is_two_commands_and_ci_runs_the_second():
    first, second = [line for line in marked_block("quick-start").splitlines() if line.strip()]
    assert "pip install -e '.[test]'" in first and first.endswith("uvms run missions/ex3.yaml")
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    after = ci.split("# The README's test command:\n", 1)[1]
    assert after.strip().splitlines()[0] == second


def test_the_readme_python_example_runs_as_written(tmp_path):
    (tmp_path / "missions").symlink_to(REPO / "missions")
    script = tmp_path / "example.py"
    script.write_text(marked_block("python-api"), encoding="utf-8")
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "runs" / "ex3_small_gain" / "results.csv").is_file()
    # What its comment says: with gain 0.05 the vehicle touches down 0.39 rad off the rock.
    assert float(done.stdout.splitlines()[0]) == pytest.approx(0.39, abs=0.005)
    assert "land" in done.stdout  # the last value of x.alignment in each phase


def shipped_copies() -> list[tuple[str, str]]:
    """The code blocks marked ``<!-- shipped: PATH -->``: a shipped file shown on a page."""
    pattern = re.compile(r"<!-- shipped: (\S+) -->\s*```[\w-]*\n(.*?)```", re.S)
    return [match.groups() for page in PAGES for match in pattern.finditer(page.read_text(encoding="utf-8"))]


def test_shipped_files_shown_on_the_pages_are_the_files():
    copies = shipped_copies()
    assert {path for path, _ in copies} >= {"missions/ex2_1.yaml", "missions/sweeps/ex3_alignment_gain.yaml"}
    for path, block in copies:
        lines = (REPO / path).read_text(encoding="utf-8").splitlines()
        shown = block.splitlines()
        # The page may leave out comment lines, nothing else, and adds none.
        assert [line for line in shown if not line.startswith("#")] == [
            line for line in lines if not line.startswith("#")
        ], path
        assert all(line in lines for line in shown if line.startswith("#")), path
