"""Every example in the packages' docstrings runs and shows what it says."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import foilkit
import modal
import spatial

MODULES = sorted(
    info.name
    for package in (foilkit, spatial, modal)
    for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".")
) + ["foilkit", "spatial", "modal"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
