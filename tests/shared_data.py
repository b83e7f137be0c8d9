"""Where the tests find the project's shared data: one place for every test.

The shared folder sits beside the checkout (`../shared`, as CI lays it out);
`FOILKIT_SHARED_DATA` overrides it. Tests that need it fail, never skip, when
it is missing, so a CI without the data cannot pass by accident.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

DATA = Path(
    os.environ.get(
        "FOILKIT_SHARED_DATA", Path(__file__).resolve().parents[1].parent / "shared" / "data"
    )
)


def require(path: Path) -> Path:
    """`path` inside the shared data, or a test failure that says where it looked."""
    if not path.exists():
        pytest.fail(f"shared data not found: {path} (set FOILKIT_SHARED_DATA)")
    return path
