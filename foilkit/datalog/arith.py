"""Arithmetic and comparisons on columns of interned constant ids.

Arithmetic follows Prolog: `+ - * // mod rem min max abs **` on integers stay
exact integers; `/` gives an integer when the division is exact and a float
otherwise; any float operand makes the result a float. Each distinct operand
combination is computed once, in Python, so results are exact however large.

Order comparisons (`< =< > >=`) compare numbers by value and everything else
by the standard order of terms: numbers before atoms, atoms by their
characters (`SymbolTable.ranks`). `=` and `\\=` compare constants as terms, so
`1 = 1.0` is false while `1 =< 1.0` is true.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence

import numpy as np

from ..facts.symbols import SymbolTable


class EvalError(Exception):
    """An arithmetic expression that has no value (type error, division by zero)."""

    def __init__(self, message: str, code: str) -> None:
        self.code = code
        super().__init__(message)


def _divide(a, b):
    if isinstance(a, int) and isinstance(b, int) and b != 0 and a % b == 0:
        return a // b
    return a / b


def _int_only(name: str, fn: Callable) -> Callable:
    def checked(a, b):
        if not (isinstance(a, int) and isinstance(b, int)):
            raise EvalError(f"{name} needs integers, got {a!r} and {b!r}", "type_error")
        return fn(a, b)

    return checked


def _trunc_div(a: int, b: int) -> int:
    """Integer division rounding toward zero, as Prolog's `//`."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


BINARY: dict[str, Callable] = {
    "+": operator.add,
    "-": operator.sub,
    "*": operator.mul,
    "/": _divide,
    "//": _int_only("//", _trunc_div),
    "mod": _int_only("mod", operator.mod),
    "%": _int_only("mod", operator.mod),
    "rem": _int_only("rem", lambda a, b: a - b * _trunc_div(a, b)),
    "min": min,
    "max": max,
    "**": operator.pow,
    "^": _int_only("^", operator.pow),
}
UNARY: dict[str, Callable] = {"-": operator.neg, "+": operator.pos, "abs": abs}
FUNCTORS = frozenset(BINARY) | frozenset(UNARY)


def is_arithmetic(functor: str, arity: int) -> bool:
    return (arity == 2 and functor in BINARY) or (arity == 1 and functor in UNARY)


def apply(functor: str, operands: Sequence[np.ndarray], symbols: SymbolTable) -> np.ndarray:
    """Ids of `functor(*operands)` row by row; raises EvalError on bad operands."""
    fn = BINARY[functor] if len(operands) == 2 else UNARY[functor]
    if len(operands[0]) == 0:
        return np.empty(0, dtype=np.int64)
    stacked = np.stack(operands, axis=1)
    combos, inverse = np.unique(stacked, axis=0, return_inverse=True)
    values = symbols.values_by_id
    results = []
    for combo in combos.tolist():
        args = [values[i] for i in combo]
        for a in args:
            if isinstance(a, str):
                raise EvalError(
                    f"{functor} needs numbers, got the atom {a!r}", "type_error"
                )
        try:
            value = fn(*args)
        except ZeroDivisionError:
            raise EvalError(
                f"division by zero in {functor}{tuple(args)}", "evaluation_error"
            ) from None
        except OverflowError:
            raise EvalError(
                f"overflow in {functor}{tuple(args)}", "evaluation_error"
            ) from None
        if isinstance(value, float) and not math.isfinite(value):
            raise EvalError(f"{functor}{tuple(args)} is not finite", "evaluation_error")
        if isinstance(value, complex):
            raise EvalError(f"{functor}{tuple(args)} is not real", "evaluation_error")
        results.append(value)
    return symbols.intern_many(results)[inverse.reshape(-1)]


_EXACT = float(2**53)
_ORDER = {"<": np.less, "=<": np.less_equal, ">": np.greater, ">=": np.greater_equal}


def compare(op: str, left: np.ndarray, right: np.ndarray, symbols: SymbolTable) -> np.ndarray:
    """Boolean mask of `left op right` for columns of ids."""
    if op == "=":
        return left == right
    if op == "\\=":
        return left != right
    numeric = symbols.numeric
    a, b = numeric[left], numeric[right]
    # Floats are exact up to 2**53; atoms (NaN here) and larger integers go by rank,
    # which Python computes exactly.
    inexact = np.isnan(a).any() or np.isnan(b).any()
    if not inexact and len(a):
        inexact = max(np.abs(a).max(), np.abs(b).max()) > _EXACT
    if inexact:
        ranks = symbols.ranks()
        a, b = ranks[left], ranks[right]
    return _ORDER[op](a, b)
