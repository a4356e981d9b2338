"""Conditions on a run's metrics: a sweep's ``success``, a study's ``constraint``.

``completed and final.alignment < 0.05 and min_altitude > 0.1``: metric names (as in a sweep's
``metrics``), numbers (``pi`` too), ``true`` / ``false``, the comparisons ``< <= > >= == !=``,
``and``, ``or``, ``not`` and parentheses. A bare metric is true when its value is true or a
non-zero number. A metric without a value (a phase never entered) makes its comparison false,
so a run that never got there does not succeed. The condition is parsed once (its metric names
resolved against the base mission) and evaluated on each run's metrics.
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

_TOKEN = re.compile(
    r"\s*(?:(?P<number>\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_.]*(?:@[A-Za-z0-9_.-]+(?:\+\d+(?:\.\d*)?)?)?)"
    r"|(?P<operator><=|>=|==|!=|<|>)|(?P<symbol>[()\-]))"
)
COMPARISONS: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
}
_CONSTANTS = {"true": True, "false": False, "pi": math.pi}
_KEYWORDS = {"and", "or", "not"}

Node = tuple[Any, ...]
"""A parsed expression: ``("const", v)``, ``("metric", name)``, ``("neg", x)``, ``("not", x)``,
``("and", x, y)``, ``("or", x, y)``, ``("cmp", op, x, y)``."""


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens: list[tuple[str, str, int]] = []
        position = 0
        while position < len(text):
            if text[position:].strip() == "":
                break
            match = _TOKEN.match(text, position)
            if match is None or match.end() == position:
                rest = text[position:].lstrip()
                raise ValueError(f"unexpected {rest[:10]!r} at character {len(text) - len(rest) + 1}")
            kind = match.lastgroup or ""
            self.tokens.append((kind, match.group(kind), match.start(kind) + 1))
            position = match.end()
        self.index = 0

    def _peek(self) -> tuple[str, str, int] | None:
        return self.tokens[self.index] if self.index < len(self.tokens) else None

    def _take(self, text: str) -> bool:
        token = self._peek()
        if token is not None and token[1] == text and token[0] in ("name", "symbol", "operator"):
            self.index += 1
            return True
        return False

    def parse(self) -> Node:
        if not self.tokens:
            raise ValueError("the condition is empty")
        node = self._or()
        token = self._peek()
        if token is not None:
            raise ValueError(f"unexpected {token[1]!r} at character {token[2]}")
        return node

    def _or(self) -> Node:
        node = self._and()
        while self._take("or"):
            node = ("or", node, self._and())
        return node

    def _and(self) -> Node:
        node = self._not()
        while self._take("and"):
            node = ("and", node, self._not())
        return node

    def _not(self) -> Node:
        if self._take("not"):
            return ("not", self._not())
        return self._comparison()

    def _comparison(self) -> Node:
        left = self._operand()
        token = self._peek()
        if token is not None and token[0] == "operator":
            self.index += 1
            right = self._operand()
            after = self._peek()
            if after is not None and after[0] == "operator":
                raise ValueError(f"chained comparison at character {after[2]}: join them with 'and'")
            return ("cmp", token[1], left, right)
        return left

    def _operand(self) -> Node:
        token = self._peek()
        if token is None:
            raise ValueError("the condition ends where a value is expected")
        kind, text, column = token
        self.index += 1
        if kind == "number":
            return ("const", float(text))
        if kind == "symbol" and text == "-":
            return ("neg", self._operand())
        if kind == "symbol" and text == "(":
            node = self._or()
            if not self._take(")"):
                raise ValueError(f"the parenthesis at character {column} is not closed")
            return node
        if kind == "name" and text in _CONSTANTS:
            return ("const", _CONSTANTS[text])
        if kind == "name" and text not in _KEYWORDS:
            return ("metric", text)
        raise ValueError(f"unexpected {text!r} at character {column}; a metric, a number, true or false goes here")


def _metrics_of(node: Node) -> list[str]:
    if node[0] == "metric":
        return [node[1]]
    return [name for child in node[1:] if isinstance(child, tuple) for name in _metrics_of(child)]


def _value(node: Node, metrics: Mapping[str, Any]) -> Any:
    kind = node[0]
    if kind == "const":
        return node[1]
    if kind == "metric":
        value = metrics.get(node[1])
        return None if isinstance(value, float) and math.isnan(value) else value
    if kind == "neg":
        value = _value(node[1], metrics)
        return None if not isinstance(value, int | float) or isinstance(value, bool) else -value
    return _truth(node, metrics)


def _truth(node: Node, metrics: Mapping[str, Any]) -> bool:
    kind = node[0]
    if kind == "and":
        return _truth(node[1], metrics) and _truth(node[2], metrics)
    if kind == "or":
        return _truth(node[1], metrics) or _truth(node[2], metrics)
    if kind == "not":
        return not _truth(node[1], metrics)
    if kind == "cmp":
        left, right = _value(node[2], metrics), _value(node[3], metrics)
        if left is None or right is None:
            return False
        try:
            return bool(COMPARISONS[node[1]](left, right))
        except TypeError:  # a name compared with a number: not the condition's sense, never true
            return False
    value = _value(node, metrics)
    return bool(value) if isinstance(value, bool | int | float) else False


@dataclass(frozen=True)
class Condition:
    """A parsed condition on a run's metrics.

    Attributes:
        text: the condition as written.
        metric_names: the metrics it reads, in order of appearance, each once.
    """

    text: str
    metric_names: tuple[str, ...]
    _tree: Node

    def holds(self, metrics: Mapping[str, Any]) -> bool:
        """Whether the condition is true for a run with these metric values."""
        return _truth(self._tree, metrics)


def parse_condition(text: str) -> Condition:
    """Parse a condition (see the module docstring).

    Raises:
        ValueError: the condition is not well formed; the message says where.
    """
    tree = _Parser(text).parse()
    return Condition(text, tuple(dict.fromkeys(_metrics_of(tree))), tree)
