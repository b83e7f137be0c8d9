"""Modal action models: linear modes found by EM, selected by FOIL and LDA.

    >>> import modal
    >>> model = modal.ModalModel("ball.vy")
    >>> model
    ModalModel(target='ball.vy')

`ModalModel` is what users hold (fit on a `spatial.physics.Dataset`,
predict, print, explain, save, load); its parts are public too: the
`Segmenter` and its `Mode`s, `stepwise_regression`, the `ModeClassifier`
with its `FisherLDA`, the paper's baselines and metrics. Submodules load on
first use, so `import modal` stays light.
"""

from __future__ import annotations

import importlib

from .errors import ModalError, NotFittedError

_LAZY = {
    "ModalModel": "model",
    "Dynamics": "dynamics",
    "ModeClassifier": "classifier",
    "PairRule": "classifier",
    "Segmenter": "segment",
    "Mode": "segment",
    "stepwise_regression": "regression",
    "StepwiseFit": "regression",
    "FisherLDA": "lda",
    "NoChange": "baselines",
    "LocallyWeightedRegression": "baselines",
    "center_on": "baselines",
    "SVMModeClassifier": "baseline_classifiers",
    "NearestNeighbourModeClassifier": "baseline_classifiers",
    "true_modes": "baseline_classifiers",
    "accuracy": "metrics",
    "band": "metrics",
    "error_ratio": "metrics",
    "mean_absolute_error": "metrics",
    "format_equation": "equations",
    "load_model": "model",
}

__all__ = ["ModalError", "NotFittedError", *_LAZY]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'modal' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
