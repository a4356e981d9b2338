"""Numbers written as arithmetic in input files: ``pi/2``, ``-pi``, ``0.0853 - pi/2``.

Angles in the course material are fractions of pi; YAML has no pi. Strings in numeric fields are
evaluated here with a whitelist (numbers, ``pi``, ``+ - * /``, ``**``, parentheses), never ``eval``.
The text is bounded in length and nesting before Python's parser sees it, and every intermediate
result must stay a finite real number, so no input can exhaust memory, recurse without end or
produce a complex or infinite value.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable
from typing import Annotated, Any

from pydantic import BeforeValidator, GetJsonSchemaHandler
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import CoreSchema

from uvms_mission.errors import shorten

MAX_EXPRESSION_LENGTH = 200  # characters; the longest shipped expression has 13
MAX_EXPRESSION_DEPTH = 20  # nested parentheses or consecutive signs

# What an expression string may look like (the JSON Schema's pattern): the allowed characters
# and ``pi``, with at least one digit or ``pi``. The evaluator is stricter (syntax, finiteness).
EXPRESSION_PATTERN = r"^(?=.*(?:[0-9]|pi))(?:[-+*/().0-9eE\s]|pi)+$"

_BINARY: dict[type, Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type, Callable[[float], float]] = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi}
_NOT_ALLOWED = "only numbers, pi, + - * / ** and parentheses are allowed"


def _real(value: Any) -> float:
    """``value`` as a finite float; a complex result (``(-8)**0.5``) or an overflow is refused."""
    if not isinstance(value, int | float):
        raise ValueError("the result is not a real number")
    result = float(value)  # OverflowError for an int too large for a float
    if not math.isfinite(result):
        raise OverflowError
    return result


def _evaluate(node: ast.AST) -> float:
    # The length limit bounds the depth of the tree (about half the length), so this recursion
    # stays far from Python's limit.
    if isinstance(node, ast.Expression):
        return _evaluate(node.body)
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float) and not isinstance(node.value, bool):
        return _real(node.value)
    if isinstance(node, ast.Name) and node.id in _NAMES:
        return _NAMES[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _real(_BINARY[type(node.op)](_evaluate(node.left), _evaluate(node.right)))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _real(_UNARY[type(node.op)](_evaluate(node.operand)))
    raise ValueError(_NOT_ALLOWED)


def _nesting(text: str) -> int:
    """Deepest run of nested parentheses or signs, counted on the text before parsing it."""
    deepest = depth = signs = 0
    for char in text:
        if char == "(":
            depth += 1
        elif char == ")":
            depth -= 1
        signs = signs + 1 if char in "+-" else (signs if char.isspace() else 0)
        deepest = max(deepest, depth, signs)
    return deepest


def evaluate_number(text: str) -> float:
    """Value of an arithmetic expression such as ``"pi/2"``.

    Raises:
        ValueError: the text is not such an expression, is too long or too deeply nested, divides
            by zero, or its value (or an intermediate one) is not a finite real number.
    """
    shown = shorten(text)
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise ValueError(f"{shown!r}: an expression has at most {MAX_EXPRESSION_LENGTH} characters")
    if _nesting(text) > MAX_EXPRESSION_DEPTH:
        raise ValueError(f"{shown!r}: nested more than {MAX_EXPRESSION_DEPTH} deep")
    try:
        tree = ast.parse(text.strip(), mode="eval")
        value = _evaluate(tree)
    except (SyntaxError, MemoryError, RecursionError):
        raise ValueError(f"not a number or arithmetic expression: {shown!r}") from None
    except ZeroDivisionError:
        raise ValueError(f"division by zero in {shown!r}") from None
    except OverflowError:
        raise ValueError(f"{shown!r} is too large (not a finite number)") from None
    except ValueError as error:
        raise ValueError(f"{shown!r}: {error}") from None
    return value


def _number(value: Any) -> Any:
    if isinstance(value, bool):
        # YAML reads yes/no/on/off as booleans; they are never meant as numbers.
        raise ValueError(f"expected a number, got the boolean {str(value).lower()}")
    if isinstance(value, str):
        return evaluate_number(value)
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"expected a finite number, got {value}")  # YAML's .inf and .nan
    return value


_BOUND_KEYWORDS = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}


class _NumberOrExpression:
    """JSON Schema of a :data:`Number`: the number (with its bounds) or an expression string."""

    def __get_pydantic_json_schema__(self, schema: CoreSchema, handler: GetJsonSchemaHandler) -> JsonSchemaValue:
        number = {_BOUND_KEYWORDS.get(key, key): value for key, value in handler(schema).items()}
        expression = {
            "type": "string",
            "pattern": EXPRESSION_PATTERN,
            "maxLength": MAX_EXPRESSION_LENGTH,
            "description": "arithmetic with pi, e.g. pi/2",
        }
        return {"anyOf": [number, expression]}


Number = Annotated[float, BeforeValidator(_number), _NumberOrExpression()]
"""A finite float that also accepts expressions like ``pi/2`` (JSON Schema: number or expression)."""
