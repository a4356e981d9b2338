"""Numbers written as arithmetic in input files: ``pi/2``, ``-pi``, ``0.0853 - pi/2``.

Angles in the course material are fractions of pi; YAML has no pi. Strings in numeric fields are
evaluated here with a whitelist (numbers, ``pi``, ``+ - * /``, ``**``, parentheses), never ``eval``.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable
from typing import Annotated, Any

from pydantic import BeforeValidator, WithJsonSchema

_BINARY: dict[type, Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type, Callable[[float], float]] = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi}


def _evaluate(node: ast.AST) -> float:
    if isinstance(node, ast.Expression):
        return _evaluate(node.body)
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float) and not isinstance(node.value, bool):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in _NAMES:
        return _NAMES[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return float(_BINARY[type(node.op)](_evaluate(node.left), _evaluate(node.right)))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return float(_UNARY[type(node.op)](_evaluate(node.operand)))
    raise ValueError("only numbers, pi, + - * / ** and parentheses are allowed")


def evaluate_number(text: str) -> float:
    """Value of an arithmetic expression such as ``"pi/2"``.

    Raises:
        ValueError: the text is not such an expression, or divides by zero.
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
        value = _evaluate(tree)
    except SyntaxError:
        raise ValueError(f"not a number or arithmetic expression: {text!r}") from None
    except ZeroDivisionError:
        raise ValueError(f"division by zero in {text!r}") from None
    except ValueError as error:
        raise ValueError(f"{text!r}: {error}") from None
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not finite")
    return value


def _number(value: Any) -> Any:
    if isinstance(value, str):
        return evaluate_number(value)
    return value


Number = Annotated[
    float,
    BeforeValidator(_number),
    WithJsonSchema({"anyOf": [{"type": "number"}, {"type": "string", "description": "arithmetic with pi, e.g. pi/2"}]}),
]
"""A float that also accepts expressions like ``pi/2`` (JSON Schema: number or string)."""
