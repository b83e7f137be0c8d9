"""SWI-Prolog for the tests: .ci/run installs it, so a test that needs it fails, never
skips, when it is missing (a CI without it cannot pass by accident)."""

from __future__ import annotations

import pytest

from foilkit.datalog.prolog import find_swipl


def require_prolog() -> str:
    """The swipl executable, or a test failure that says how to install it."""
    path = find_swipl()
    if path is None:
        pytest.fail("SWI-Prolog not found: apt-get install swi-prolog-nox (or set FOILKIT_SWIPL)")
    return path
