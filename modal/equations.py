"""Linear functions printed the way a person writes them, and the `Mode`
value object (one learned linear mode) that prints that way.

>>> format_equation([0.638, -0.724], 3.92e-4, ["vx", "vy"], "vx'")
"vx' = 0.638*vx - 0.724*vy + 0.000392"
>>> format_equation([-0.8100000000000002, 0.0], 0.0, ["vx", "vy"], "vx'")
"vx' = -0.81*vx"
>>> format_equation([0.0, 0.0], 0.0, ["vx", "vy"], "vy'")
"vy' = 0"
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


def format_number(value: float, digits: int = 3) -> str:
    """`value` to `digits` significant digits, without trailing zeros.

    Large values keep their integer part (12345.6 -> "12346"); very small ones
    use a short exponent (3.5e-18 -> "3.5e-18").

    >>> format_number(0.00098), format_number(-0.81), format_number(1.0), format_number(3.5e-18)
    ('0.00098', '-0.81', '1', '3.5e-18')
    """
    value = float(value)
    if value == 0.0:
        return "0"
    if abs(value) >= 10**digits:
        return str(round(value))
    text = f"{value:.{digits}g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def short_label(label: str, focus: str) -> str:
    """`ball.vx` -> `vx` for the modeled object; other objects keep their prefix."""
    return label[len(focus) + 1:] if label.startswith(focus + ".") else label


def format_equation(
    coef: Sequence[float] | np.ndarray,
    intercept: float,
    feature_names: Sequence[str],
    target_name: str = "y",
    *,
    digits: int = 3,
    tol: float = 0.0,
) -> str:
    """`target = c1*x1 + c2*x2 + b` over the non-zero terms, in column order.

    A coefficient that prints as 1 is written as the bare name. Terms whose
    magnitude is at most `tol` are left out; with the default 0 only exact
    zeros are, so a tiny fitted intercept such as 1e-18 stays visible.
    """
    coef = np.asarray(coef, dtype=float).reshape(-1)
    if len(feature_names) != coef.size:
        raise ValueError(f"{coef.size} coefficients but {len(feature_names)} feature names")
    terms: list[tuple[bool, str]] = []
    for value, name in zip(coef, feature_names, strict=True):
        if abs(value) <= tol:
            continue
        magnitude = format_number(abs(value), digits)
        terms.append((value < 0, name if magnitude == "1" else f"{magnitude}*{name}"))
    if abs(intercept) > tol:
        terms.append((intercept < 0, format_number(abs(intercept), digits)))
    if not terms:
        return f"{target_name} = 0"
    first_negative, first = terms[0]
    text = ("-" if first_negative else "") + first
    for negative, term in terms[1:]:
        text += (" - " if negative else " + ") + term
    return f"{target_name} = {text}"


@dataclass(frozen=True, eq=False, repr=False)
class Mode:
    """One linear mode: `y = coef_ @ x + intercept_` on the rows in `members_`.

    `coef_` has an entry for every input column, exactly 0.0 where the
    column is not in `columns_`. `str(mode)` is the rounded equation,
    `repr(mode)` keeps full precision.
    """

    coef_: np.ndarray
    intercept_: float
    columns_: tuple[int, ...]
    members_: np.ndarray
    feature_names: tuple[str, ...]
    target_name: str

    @property
    def n_coefs(self) -> int:
        """Number of input columns the function uses (ties go to fewer)."""
        return len(self.columns_)

    def predict(self, X: np.ndarray) -> np.ndarray:
        """The mode's function at each row of `X`."""
        return np.asarray(X, dtype=float) @ self.coef_ + self.intercept_

    def equation(self, digits: int = 3, tol: float = 0.0) -> str:
        """The function as `target = ...`; see `modal.equations.format_equation`."""
        names, target = self.feature_names, self.target_name
        return format_equation(self.coef_, self.intercept_, names, target, digits=digits, tol=tol)

    def __str__(self) -> str:
        return self.equation()

    def __repr__(self) -> str:
        terms = ", ".join(f"{self.feature_names[j]}={self.coef_[j]!r}" for j in self.columns_)
        return (
            f"Mode({self.target_name!r}: {{{terms}}}, intercept={self.intercept_!r}, "
            f"members={self.members_.size})"
        )
