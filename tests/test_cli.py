"""The `foilkit` dispatcher: subcommands, errors as one line, no tracebacks."""

import importlib.util
import subprocess
import sys

import pytest

from foilkit.cli import main


def test_no_command_prints_help(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_bad_file_is_one_line_and_nonzero(tmp_path, capsys):
    bad = tmp_path / "bad.pl"
    bad.write_text("p(a) :- q(a\n")
    assert main(["datalog", str(bad)]) != 0
    err = capsys.readouterr().err
    assert "bad.pl:1:" in err
    assert "Traceback" not in err


def test_missing_file_names_it(tmp_path, capsys):
    assert main(["datalog", str(tmp_path / "nope.pl")]) != 0
    assert "nope.pl" in capsys.readouterr().err


def test_closed_pipe_is_quiet(tmp_path):
    big = tmp_path / "big.pl"
    big.write_text("".join(f"e({i},{i + 1}).\n" for i in range(30000)) + "p(X,Y) :- e(X,Y).\n")
    proc = subprocess.run(
        f"{sys.executable} -m foilkit.cli datalog {big} | head -c1",
        shell=True,
        capture_output=True,
        text=True,
    )
    assert proc.stderr == ""


def test_own_commands_are_the_entry_points_foilkit_declares():
    import tomllib
    from pathlib import Path

    from foilkit.cli import OWN_COMMANDS

    pyproject = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    declared = pyproject["project"]["entry-points"]["foilkit.commands"]
    assert OWN_COMMANDS == {k: v for k, v in declared.items() if v.startswith("foilkit.")}


def test_learn_starts_without_reading_entry_points():
    code = (
        "import sys\nfrom foilkit.cli import build_parser\nbuild_parser('learn')\n"
        "print('importlib.metadata' in sys.modules, 'numpy' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split()[0] == "False"


def test_import_foilkit_loads_numpy_only_when_asked():
    code = (
        "import sys, foilkit\nprint('numpy' in sys.modules)\n"
        "fb = foilkit.FactBase()\nfb.add_tuples('p', [('a',)])\n"
        "print('numpy' in sys.modules, len(fb), foilkit.SymbolTable.__name__)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "True", "1", "SymbolTable"]


@pytest.mark.skipif(any(importlib.util.find_spec(m) is None for m in ("shapely", "scipy")),
                    reason="hides one installed extra at a time")
@pytest.mark.parametrize("missing, extra", [("shapely", "spatial"), ("scipy", "modal")])
def test_a_command_without_its_extra_is_one_line(tmp_path, missing, extra):
    # As in a venv with foilkit's core alone: the import of the extra's package fails.
    out = str(tmp_path / "run")
    code = (f"import sys; sys.modules[{missing!r}] = None; from foilkit.cli import main; "
            f"sys.exit(main(['reproduce', '--quick', '--quiet', '--out', {out!r}]))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 1
    assert proc.stderr.startswith(f"foilkit reproduce: needs {missing}, which the [{extra}] extra "
                                  f"installs: pip install 'foilkit[{extra}]'")
    assert "Traceback" not in proc.stderr
