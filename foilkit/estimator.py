"""The estimator convention of the three packages, as scikit-learn's BaseEstimator.

Hyper-parameters are the keyword parameters of `__init__`, stored under their
own names and not changed by `fit`; learned state lives in attributes ending
in `_`. `Estimator` derives `get_params`, `set_params` and a `__repr__`
listing the parameters that differ from their defaults from `__init__`'s
signature, so `sklearn.base.clone` and grid search work on every estimator
without foilkit depending on scikit-learn.

    >>> class Scale(Estimator):
    ...     def __init__(self, *, factor: float = 1.0, name: str = "x") -> None:
    ...         self.factor = factor
    ...         self.name = name
    >>> Scale(factor=2.0)
    Scale(factor=2.0)
    >>> Scale().set_params(name="y").get_params()
    {'factor': 1.0, 'name': 'y'}
"""

from __future__ import annotations

import inspect
from typing import Any

from .errors import FoilkitError

__all__ = ["Estimator"]


class Estimator:
    """`get_params` / `set_params` / `__repr__` from `__init__`'s parameters."""

    # The error `set_params` raises for a name that is not a parameter.
    param_error: type[FoilkitError] = FoilkitError

    @classmethod
    def _param_defaults(cls) -> dict[str, Any]:
        params = inspect.signature(cls.__init__).parameters.values()
        return {
            p.name: p.default
            for p in params
            if p.name != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        }

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The hyper-parameters by name; with `deep`, also those of parameters that
        are estimators themselves, as `name__param`."""
        params: dict[str, Any] = {}
        for name in self._param_defaults():
            value = getattr(self, name)
            if deep and hasattr(value, "get_params") and not isinstance(value, type):
                params.update((f"{name}__{k}", v) for k, v in value.get_params().items())
            params[name] = value
        return params

    def set_params(self, **params: Any) -> Estimator:
        """Change hyper-parameters (`name__param` reaches into a nested estimator);
        they take effect at the next `fit`. Returns self."""
        names = self._param_defaults()
        nested: dict[str, dict[str, Any]] = {}
        for key, value in params.items():
            name, _, inner = key.partition("__")
            if name not in names:
                raise self.param_error(
                    f"{type(self).__name__} has no parameter {name!r}; its parameters are "
                    f"{', '.join(names)}"
                )
            if inner:
                nested.setdefault(name, {})[inner] = value
            else:
                setattr(self, name, value)
        for name, inner_params in nested.items():
            getattr(self, name).set_params(**inner_params)
        return self

    def __repr__(self) -> str:
        changed = [
            f"{name}={value!r}"
            for (name, default), value in zip(
                self._param_defaults().items(), self.get_params(deep=False).values(), strict=True
            )
            if not _same(value, default)
        ]
        return f"{type(self).__name__}({', '.join(changed)})"


def _same(value: Any, default: Any) -> bool:
    if value is default:
        return True
    if type(value) is not type(default):
        return False
    try:
        return bool(value == default)
    except (TypeError, ValueError):  # arrays and other values without one truth value
        return False
