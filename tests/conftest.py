"""Without the extras (foilkit's core alone: numpy, lark), test modules that import
`spatial`, `modal` or an extra's package that is not installed are not collected,
so that `python -m pytest` runs the foilkit tests (CI does so in a fresh venv)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

# What importing each name needs beyond the core (pyproject.toml's extras).
_NEEDS = {
    "spatial": ("shapely", "networkx", "tqdm"),
    "modal": ("shapely", "networkx", "tqdm", "scipy"),
}
_IMPORT = re.compile(
    r"^\s*(?:import|from) (spatial|modal|shapely|networkx|scipy|sklearn|pymunk|matplotlib)\b",
    re.M,
)


def _missing(name: str) -> bool:
    return importlib.util.find_spec(name) is None


def pytest_ignore_collect(collection_path: Path, config) -> bool | None:
    if collection_path.suffix != ".py" or not collection_path.name.startswith("test_"):
        return None
    names = set(_IMPORT.findall(collection_path.read_text(encoding="utf-8")))
    needed = {dep for name in names for dep in _NEEDS.get(name, (name,))}
    return True if any(_missing(dep) for dep in needed) else None
