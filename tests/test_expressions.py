import math

import pytest
from pydantic import BaseModel, ValidationError

from uvms_mission.formats.expressions import EXPRESSION_PATTERN, MAX_EXPRESSION_LENGTH, Number, evaluate_number


def test_arithmetic_with_pi():
    assert evaluate_number("pi/2") == math.pi / 2
    assert evaluate_number("0.0853 - pi/2") == pytest.approx(0.0853 - math.pi / 2)
    assert evaluate_number(" -(2 ** 3) * 1.5e-1 ") == pytest.approx(-1.2)
    assert evaluate_number("1+" * 99 + "1") == 100.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("-" * 6250 + "1", "at most 200 characters"),
        ("1+" * 5000 + "1", "at most 200 characters"),
        ("-" * 30 + "1", "nested more than 20 deep"),
        ("(" * 30 + "1" + ")" * 30, "nested more than 20 deep"),
        ("10**400", "too large"),
        ("9**9**9", "too large"),
        ("1e400", "too large"),
        ("1e308 * 10", "too large"),
        ("(-8)**0.5", "not a real number"),
        ("pi/0", "division by zero"),
        ("0**-1", "division by zero"),
        ("abc", "only numbers, pi"),
        ("__import__('os')", "only numbers, pi"),
        ("1 + 2j", "only numbers, pi"),
        ("pi/2 +", "not a number or arithmetic expression"),
        ("", "not a number or arithmetic expression"),
    ],
)
def test_hostile_expressions_are_clean_value_errors(text, message):
    with pytest.raises(ValueError, match=message) as caught:
        evaluate_number(text)
    assert len(str(caught.value)) < 150  # the message quotes a long expression shortened


class _Model(BaseModel):
    value: Number


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, True, "nan", "inf", 10**400])
def test_a_number_is_finite_and_not_a_boolean(value):
    with pytest.raises(ValidationError):
        _Model(value=value)


def test_json_schema_is_a_bounded_number_or_an_expression_pattern():
    import re
    from typing import Annotated

    from pydantic import Field

    class Positive(BaseModel):
        value: Annotated[Number, Field(gt=0)]

    schema = Positive.model_json_schema()["properties"]["value"]
    number, expression = schema["anyOf"]
    assert number == {"type": "number", "exclusiveMinimum": 0}
    assert expression["maxLength"] == MAX_EXPRESSION_LENGTH
    pattern = re.compile(expression["pattern"])
    assert all(pattern.search(text) for text in ("pi/2", "-pi", "0.0853 - pi/2", "1e-3", "2 ** 0.5"))
    assert not any(pattern.search(text) for text in ("abc", "fast", "", "()", "pi/2; rm"))
    assert expression["pattern"] == EXPRESSION_PATTERN
