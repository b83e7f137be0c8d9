"""The shape of the code: no module uses a private name another module defines, and
the import contracts of pyproject.toml hold (`lint-imports`: modal -> spatial -> foilkit,
no cycles)."""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("foilkit", "spatial", "modal")


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _defined(tree: ast.AST) -> set[str]:
    """The private names a module defines: its functions, classes and variables, and
    the attributes its classes set on self or cls."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
        elif (isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store)
              and isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")):
            names.add(node.attr)
    return {n for n in names if _private(n)}


def private_uses(root: Path = ROOT) -> list[str]:
    """`file:line: what` for each private name of one of our modules that another
    module imports (`from m import _x`) or reaches (`obj._x`, `module._x`). A
    private name of the standard library or another package is not ours to police."""
    trees = {p: ast.parse(p.read_text(encoding="utf-8"), str(p))
             for pkg in PACKAGES for p in sorted((root / pkg).rglob("*.py"))}
    own = {p: _defined(t) for p, t in trees.items()}
    ours = set().union(*own.values())
    found = []
    for path, tree in trees.items():
        where = path.relative_to(root)
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module != "__future__":
                found += [f"{where}:{node.lineno}: imports {a.name} from {node.module or '.'}"
                          for a in node.names if _private(a.name)]
            elif isinstance(node, ast.Attribute) and _private(node.attr):
                base = node.value
                if isinstance(base, ast.Name) and base.id in ("self", "cls"):
                    continue
                if node.attr in own[path] or node.attr not in ours:
                    continue
                found.append(f"{where}:{node.lineno}: uses {ast.unparse(base)}.{node.attr}")
    return found


def test_no_module_uses_another_modules_private_names():
    assert private_uses() == []


def test_the_check_finds_a_private_import_and_a_private_attribute(tmp_path):
    pkg = tmp_path / "foilkit"
    pkg.mkdir()
    (pkg / "a.py").write_text("_LIMIT = 3\n\nclass T:\n    def _hidden(self):\n        return 1\n")
    (pkg / "b.py").write_text("from .a import _LIMIT, T\n\nprint(T()._hidden(), _LIMIT)\n")
    for name in ("spatial", "modal"):
        (tmp_path / name).mkdir()
    assert private_uses(tmp_path) == [
        "foilkit/b.py:1: imports _LIMIT from a", "foilkit/b.py:3: uses T()._hidden"]


@pytest.mark.skipif(shutil.which("lint-imports") is None, reason="import-linter (dev extra)")
def test_the_import_contracts_hold():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    run = subprocess.run([shutil.which("lint-imports"), "--no-cache"], cwd=ROOT, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
