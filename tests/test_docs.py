"""Every Python and shell block in docs/ runs, and shown output must match.

Conventions (docs/index.md explains them to writers):

- A ```python block runs in a namespace shared by the blocks of its file, in
  order. When the next block is a ```text block, it is the expected stdout of
  that python block.
- A ```shell (or ```bash) block holds commands prefixed by `$ `; the lines
  after a command, up to the next command, are its expected output. A line
  `...` in expected output matches any run of lines.
- Commands run in a fresh temporary directory with the repository root in
  `$REPO`. `pip install` lines are not run here: installing is what CI
  itself does before it runs these tests.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").rglob("*.md"))
FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.S | re.M)


def blocks(path: Path) -> list[tuple[str, str, int]]:
    """(language, body, line) of each fenced block in a markdown file."""
    text = path.read_text()
    return [
        (m.group(1).lower(), m.group(2), text.count("\n", 0, m.start()) + 1)
        for m in FENCE.finditer(text)
    ]


def matches(expected: str, actual: str) -> bool:
    """Line-wise equality, where an expected `...` line matches any lines."""
    want = [line.rstrip() for line in expected.strip("\n").splitlines()]
    got = [line.rstrip() for line in actual.strip("\n").splitlines()]
    pattern = "".join(
        r"(?:.*\n)*?" if line == "..." else re.escape(line) + r"\n" for line in want
    )
    return re.fullmatch(pattern, "\n".join(got) + "\n") is not None


def shell_steps(body: str) -> list[tuple[str, str]]:
    steps: list[tuple[str, list[str]]] = []
    for line in body.splitlines():
        if line.startswith("$ "):
            steps.append((line[2:], []))
        elif steps:
            steps[-1][1].append(line)
    return [(cmd, "\n".join(out)) for cmd, out in steps]


# Packages of pyproject.toml's extras: a page that needs one not installed is skipped.
EXTRAS = {"shapely", "networkx", "scipy", "sklearn", "pymunk", "matplotlib", "tqdm", "pandas",
          "polars", "pyarrow", "duckdb"}


def run_python(body: str, namespace: dict) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            exec(compile(body, "<doc>", "exec"), namespace)
        except ModuleNotFoundError as err:
            if err.name not in EXTRAS:
                raise
            pytest.skip(f"needs {err.name}, of an extra that is not installed")
    return out.getvalue()


@pytest.mark.parametrize("path", DOCS, ids=[str(p.relative_to(ROOT)) for p in DOCS])
def test_doc_blocks_run(path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    env = {**os.environ, "REPO": str(ROOT), "PYTHONHASHSEED": "0"}
    namespace: dict = {"__name__": "__doc__"}
    items = blocks(path)
    for n, (lang, body, line) in enumerate(items):
        where = f"{path.relative_to(ROOT)}:{line}"
        if lang == "python":
            output = run_python(body, namespace)
            if n + 1 < len(items) and items[n + 1][0] == "text":
                expected = items[n + 1][1]
                assert matches(expected, output), f"{where}: output was\n{output}"
        elif lang in ("shell", "bash", "sh"):
            for cmd, expected in shell_steps(body):
                if cmd.startswith("pip install"):
                    continue
                proc = subprocess.run(
                    cmd, shell=True, capture_output=True, text=True, env=env, timeout=600
                )
                assert proc.returncode == 0, f"{where}: `{cmd}` failed:\n{proc.stderr}"
                if expected.strip():
                    shown = proc.stdout + proc.stderr
                    assert matches(expected, shown), f"{where}: `{cmd}` printed\n{shown}"


def test_matches_understands_ellipsis() -> None:
    assert matches("a\n...\nd", "a\nb\nc\nd\n")
    assert matches("a\n...\nb", "a\nb")
    assert not matches("a\nb", "a\nc")

