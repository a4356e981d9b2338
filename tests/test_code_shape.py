"""The package reads in pieces: no function is longer than a screen."""

import ast
import textwrap
from pathlib import Path

PACKAGE = Path(__file__).parent.parent / "uvms_mission"
MAX_FUNCTION_LINES = 60  # from `def` to the function's last line, signature and docstring included


def function_lengths(source: str) -> list[tuple[str, int, int]]:
    """Every function and method in ``source``: its qualified name, the line of its ``def``, its length in lines."""
    found = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                name = f"{prefix}{child.name}"
                found.append((name, child.lineno, (child.end_lineno or child.lineno) - child.lineno + 1))
                visit(child, f"{name}.")
            elif isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}{child.name}.")
            else:
                visit(child, prefix)

    visit(ast.parse(source), "")
    return found


def test_function_lengths_are_counted_from_def_to_the_last_line_nested_ones_too():
    source = textwrap.dedent(
        """
        class A:
            @staticmethod
            def f(
                x,
            ):
                def g():
                    pass

                return x
        """
    )
    assert function_lengths(source) == [("A.f", 4, 7), ("A.f.g", 7, 2)]  # the decorator is not counted


def test_no_function_is_longer_than_sixty_lines():
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 50  # the package was found
    too_long = [
        f"{path.relative_to(PACKAGE)}:{line} {name} has {length} lines"
        for path in files
        for name, line, length in function_lengths(path.read_text(encoding="utf-8"))
        if length > MAX_FUNCTION_LINES
    ]
    assert not too_long, f"functions over {MAX_FUNCTION_LINES} lines (split them by meaning):\n" + "\n".join(too_long)
