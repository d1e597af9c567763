"""Field types of the config models.

* :data:`Angle`: radians, written as numbers or as expressions of pi (``5*pi/6``, ``pi/16``),
  parsed with :mod:`ast` (numbers, ``pi``, + - * / and parentheses only; never ``eval``).
* :data:`Real` and :data:`Whole`: floats and ints that refuse ``true``/``false``: YAML reads
  ``seed: yes`` as a boolean, and Pydantic would otherwise take it as 1.
"""

from __future__ import annotations

import ast
import math
import operator
from typing import Annotated, Any

from pydantic import BeforeValidator

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_MAX_EXPRESSION_CHARS = 64


def parse_angle_expression(text: str) -> float:
    """Value of an angle expression such as ``5*pi/6``.

    Args:
        text: the expression.

    Returns:
        The angle in radians.

    Raises:
        ValueError: anything but numbers, ``pi``, + - * / and parentheses, or division by zero.
    """
    if len(text) > _MAX_EXPRESSION_CHARS:
        raise ValueError(f"angle expression longer than {_MAX_EXPRESSION_CHARS} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        raise ValueError(f"not a number or an expression of pi: {text!r}") from None

    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return value(node.body)
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            left, right = value(node.left), value(node.right)
            if isinstance(node.op, ast.Div) and right == 0.0:
                raise ValueError(f"division by zero in {text!r}")
            return _BINARY[type(node.op)](left, right)
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](value(node.operand))
        raise ValueError(
            f"not a number or an expression of pi: {text!r} (allowed: numbers, pi, + - * / ( ))"
        )

    result = value(tree)
    if not math.isfinite(result):
        raise ValueError(f"angle is not finite: {text!r}")
    return result


def _refuse_bool(v: Any) -> Any:
    if isinstance(v, bool):
        raise ValueError(f"must be a number, got {str(v).lower()}")
    return v


def _coerce_angle(v: Any) -> Any:
    if isinstance(v, str):
        return parse_angle_expression(v)
    return _refuse_bool(v)


#: A float field in radians that also accepts ``"5*pi/6"``-style strings.
Angle = Annotated[float, BeforeValidator(_coerce_angle)]
#: A float field that refuses booleans.
Real = Annotated[float, BeforeValidator(_refuse_bool)]
#: An int field that refuses booleans.
Whole = Annotated[int, BeforeValidator(_refuse_bool)]
