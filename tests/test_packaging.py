"""What a user installs: the core needs numpy and lark only, the extras are
what docs/index.md lists, and pymunk stays below 8."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]

# Importing foilkit, learning and the CLI must do without these (spatial and modal are
# still found, as in a core install from a checkout, but cannot import).
EXTRAS = ["scipy", "shapely", "networkx", "tqdm", "sklearn", "pymunk", "matplotlib", "pandas",
          "polars", "pyarrow", "duckdb"]

BLOCK = f"""
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {EXTRAS!r}:
            raise ImportError(f"blocked: {{name}}")
        return None
sys.meta_path.insert(0, Block())
"""


def test_core_imports_and_learns_without_the_extras(tmp_path):
    code = BLOCK + """
import importlib
import foilkit
from foilkit.cli import build_parser
task = foilkit.Task.from_directory(
    importlib.import_module("foilkit.commands.examples").find_example("grandparent").resource
    / "train")
print(foilkit.FOIL(progress=True).fit(task).theory_)
build_parser()
import foilkit.progress
sys.stderr.isatty = lambda: True  # where a bar would show: without tqdm there is none
bar = foilkit.progress.progress_bar(True, 3, "test")
bar.update(1)
bar.close()
"""
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "grandparent(A,B) :- parent(A,C), parent(C,B)."


def test_core_dependencies_are_numpy_and_lark():
    assert [re.split(r"[<>=]", d)[0] for d in PYPROJECT["dependencies"]] == ["numpy", "lark"]


def test_pymunk_is_bounded_below_8():
    assert any(d.startswith("pymunk") and "<8" in d
               for d in PYPROJECT["optional-dependencies"]["physics"])


def test_docs_index_lists_the_dependencies_of_pyproject():
    text = (ROOT / "docs" / "index.md").read_text(encoding="utf-8")
    section = text.split("## Dependencies and extras", 1)[1].split("\n## ", 1)[0]
    rows = dict(re.findall(r"^\| `?([\w-]+)`? \| (.+?) \|$", section, re.M))
    rows.pop("extra", None)
    # "—" stands for an extra that adds no Python package.
    listed = {name: [] if value.startswith("—") else
              [p.strip() for p in re.split(r",\s(?=[a-z])", value)]
              for name, value in rows.items()}
    wanted = {"core": PYPROJECT["dependencies"], **PYPROJECT["optional-dependencies"]}
    assert listed == wanted
