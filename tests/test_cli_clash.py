"""The CLI survives unrelated packages under foilkit's import names `modal` and
`spatial` (Modal Labs' `modal`, PyPI's `spatial`): one line, no traceback."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _foilkit(tmp_path: Path, shadow: str, *argv: str) -> subprocess.CompletedProcess:
    fake = tmp_path / "fake" / shadow
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text('"""Another project\'s package of the same name."""\n')
    (fake / "cli.py").write_text("def serve():\n    pass\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "fake"), str(ROOT)])}
    code = "import sys; from foilkit.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run(
        [sys.executable, "-c", code, *argv], capture_output=True, text=True, env=env,
        cwd=tmp_path, timeout=120,
    )


@pytest.mark.parametrize("shadow, command", [("modal", "reproduce"), ("spatial", "world")])
def test_help_names_the_clash_in_one_line(tmp_path, shadow, command):
    proc = _foilkit(tmp_path, shadow, "--help")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert f"the '{shadow}' package Python imports" in lines[0]
    assert f"`foilkit {command}`" in lines[0] and "virtual environment" in lines[0]
    assert "learn" in proc.stdout


@pytest.mark.parametrize("shadow, command", [("modal", "reproduce"), ("spatial", "world")])
def test_the_shadowed_command_fails_in_one_line(tmp_path, shadow, command):
    proc = _foilkit(tmp_path, shadow, command)
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert f"is another project's of the same name, not foilkit's, so `foilkit {command}`" in (
        proc.stderr
    )


def test_other_commands_still_run(tmp_path):
    proc = _foilkit(tmp_path, "modal", "learn", "--example", "grandparent", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "grandparent(A,B) :- parent(A,C), parent(C,B)."
