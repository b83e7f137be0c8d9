"""Bad input, part 1: files and saves. Each test feeds one bad case and checks the outcome.

Handled here:
- `learn --save` over an input file of the task (or a name its layout reads, not there
  yet), over an existing file (without --force),
  onto a directory, into a missing directory or below a file: refused naming the user's
  path; the theory is printed before a save that fails.
- every save goes through foilkit.fileio.atomic_write: mode from the umask, no file left
  half-written, errors naming the path (theories, model files, datasets, reports, figures).
- every reader goes through foilkit.fileio.read_text: binary, NUL and Latin-1 files fail
  early with "not a text file"; a UTF-8 byte-order mark is accepted.
- `world --out .`, a missing folder, and a text file given to `world --summary`.
- `learn .` names the task after the current directory; `learn --bogus` shows learn's usage;
  `<Theory ...: 1 clause>`; theory files round-trip every legal name (hypothesis);
  `reproduce --help` says what `--quick` measures and its CPU and wall time on 2 cores.

Covered elsewhere: a printed theory runs as a Datalog program (tutorial 1's claim, with a
head variable only a negated literal mentions): tests/test_foil.py::
test_printed_theories_run_as_datalog_programs, and the tutorial's code blocks
(tests/test_docs.py); the errors and exit codes: docs/errors.md, whose code block runs too.
"""

import os
import stat
import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from foilkit import Atom, Clause, Const, FileError, FoilkitError, Literal, Var, parse_clause
from foilkit.cli import main
from foilkit.fileio import atomic_write, read_text
from foilkit.language.terms import COMPARISONS
from foilkit.learning.theory import Theory

BK = "".join(f"parent({a},{b}).\n" for a, b in [("ann", "bob"), ("bob", "cid"), ("cid", "dan"),
                                                  ("ann", "eve"), ("eve", "fay")])
EXS = "pos(grandparent(ann,cid)).\npos(grandparent(bob,dan)).\npos(grandparent(ann,fay)).\n"


@pytest.fixture
def task(tmp_path):
    root = tmp_path / "family"
    root.mkdir()
    (root / "bk.pl").write_text(BK)
    (root / "exs.pl").write_text(EXS)
    return root


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# -- learn --save ---------------------------------------------------------------------


def test_save_over_the_tasks_own_examples_is_refused(task, capsys):
    code, out, err = run(capsys, "learn", task, "--save", task / "exs.pl", "--force")
    assert code == 1 and "input file of the task" in err and str(task / "exs.pl") in err
    assert (task / "exs.pl").read_text() == EXS


@pytest.mark.parametrize("layout", ["flat", "train-test"])
def test_save_onto_a_name_the_task_reads_is_refused(task, capsys, layout):
    """bias.pl is not there yet, nor exs.pl at the top of a train/test task: a theory saved
    there would be read back as part of the task, or break it, the next time."""
    if layout == "train-test":
        (task / "train").mkdir()
        for name in ("bk.pl", "exs.pl"):
            (task / name).rename(task / "train" / name)
    before = sorted(p.relative_to(task) for p in task.rglob("*"))
    for name in ("bias.pl", "exs.pl") if layout == "train-test" else ("bias.pl",):
        code, out, err = run(capsys, "learn", task, "--save", task / name, "--force")
        assert code == 1 and "the task reads a file of that name" in err and out == ""
    assert sorted(p.relative_to(task) for p in task.rglob("*")) == before


def test_save_over_an_existing_file_needs_force(task, tmp_path, capsys):
    out_file = tmp_path / "theory.pl"
    out_file.write_text("keep me\n")
    code, _, err = run(capsys, "learn", task, "--save", out_file)
    assert code == 1 and "--force" in err and out_file.read_text() == "keep me\n"
    code, _, _ = run(capsys, "learn", task, "--save", out_file, "--force")
    assert code == 0 and Theory.load(out_file).target == "grandparent"


@pytest.mark.parametrize("where", [".", "missing/t.pl", "exs.pl/t.pl"])
def test_a_bad_save_path_names_the_users_path(task, capsys, monkeypatch, where):
    monkeypatch.chdir(task)
    code, out, err = run(capsys, "learn", ".", "--save", where)
    assert code == 1 and where in err and ".tmp" not in err
    if where != ".":
        # Learning ran and its theory was printed before the save failed.
        assert "grandparent(A,B) :- " in out
    else:
        assert "directory" in err


def test_save_into_a_read_only_place_names_the_path(task, capsys):
    code, out, err = run(capsys, "learn", task, "--save", "/proc/foilkit-theory.pl")
    assert code == 1 and "/proc/foilkit-theory.pl" in err and ".tmp" not in err
    assert "grandparent(A,B)" in out


def test_learn_dot_prints_the_directory_name(task, capsys, monkeypatch):
    monkeypatch.chdir(task)
    code, _, err = run(capsys, "learn", ".")
    assert code == 0 and err.startswith("family: grandparent/2")


def test_an_unknown_option_shows_the_subcommands_usage(capsys):
    with pytest.raises(SystemExit) as info:
        main(["learn", "--bogus"])
    err = capsys.readouterr().err
    assert info.value.code == 2 and "usage: foilkit learn" in err and "--bogus" in err


# -- the one atomic writer ----------------------------------------------------------


def test_atomic_write_uses_the_umask_and_leaves_no_temporary(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write(tmp_path / "a.txt", "x")
        Theory([], "p", 1).save(tmp_path / "t.pl")
    finally:
        os.umask(old)
    for name in ("a.txt", "t.pl"):
        assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o640
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "t.pl"]


def test_a_failing_writer_keeps_the_old_file(tmp_path):
    path = tmp_path / "a.txt"
    path.write_text("old")

    def half(out):
        out.write(b"new, half")
        raise OSError(28, "No space left on device")

    with pytest.raises(FileError, match=r"a.txt: No space left"):
        atomic_write(path, half)
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["a.txt"]


def _no_space(fd):
    raise OSError(28, "No space left on device")


def test_a_failed_theory_or_foil6_save_keeps_the_old_file(tmp_path, monkeypatch):
    from foilkit import Task, TaskError
    from foilkit.learning.foil6_writer import write_foil6

    theory, d_file = tmp_path / "t.pl", tmp_path / "t.d"
    theory.write_text("old theory")
    d_file.write_text("old foil6")
    tasks = Task.from_foil6(_member_file(tmp_path))
    monkeypatch.setattr(os, "fsync", _no_space)
    with pytest.raises(FileError, match=r"t.pl: No space left"):
        Theory([parse_clause("p(X) :- q(X).")], "p", 1).save(theory)
    with pytest.raises(TaskError, match=r"cannot write FOIL 6 file .*t.d: No space left"):
        write_foil6(tasks[0], d_file)
    assert theory.read_text() == "old theory" and d_file.read_text() == "old foil6"
    assert sorted(os.listdir(tmp_path)) == ["member.d", "t.d", "t.pl"]


def _member_file(folder):
    path = folder / "member.d"
    path.write_text("E: a, b.\nL: *nil, [a], [b].\n\nmember(E, L)\na, [a]\n.\n")
    return path


def test_theory_save_onto_a_directory_is_a_named_error(tmp_path):
    with pytest.raises(FileError, match="it is a directory"):
        Theory([], "p", 1).save(tmp_path)


# -- the one text reader ------------------------------------------------------------


def test_a_file_of_nuls_fails_on_the_first_block(tmp_path, capsys):
    path = tmp_path / "zeros.pl"
    with open(path, "wb") as f:
        f.truncate(1 << 30)  # a sparse 1 GiB of NULs: nothing is written to disk
    with pytest.raises(FileError, match="not a text file .a NUL byte at byte 1."):
        read_text(path)
    task = tmp_path / "t"
    task.mkdir()
    (task / "exs.pl").write_text(EXS)
    os.link(path, task / "bk.pl")
    for command, source in (("datalog", path), ("learn", task)):
        start = time.perf_counter()
        code, out, err = run(capsys, command, source)
        assert code == 1 and out == "" and time.perf_counter() - start < 10
        assert err.endswith(": not a text file (a NUL byte at byte 1)\n")


@pytest.mark.parametrize("command", ["datalog", "learn"])
def test_binary_and_latin1_files_are_not_text(tmp_path, capsys, command):
    root = tmp_path / "t"
    root.mkdir()
    (root / "exs.pl").write_text(EXS)
    for content in (b"p(\xe9t\xe9).\n", b"p(a).\n\x00\x01\x02"):
        (root / "bk.pl").write_bytes(content)
        target = root / "bk.pl" if command == "datalog" else root
        code, _, err = run(capsys, command, target)
        assert code == 1 and "bk.pl: not a text file" in err and "Traceback" not in err


def test_a_byte_order_mark_is_accepted(tmp_path, capsys):
    path = tmp_path / "p.pl"
    path.write_bytes("\ufeffe(a,b).\np(X) :- e(X,_).\n".encode())
    code, out, _ = run(capsys, "datalog", path)
    assert code == 0 and out == "p(a).\n"


# -- spatial files ------------------------------------------------------------------


def test_world_out_is_checked_before_simulating(tmp_path, capsys):
    pytest.importorskip("shapely")  # `foilkit world` needs the [spatial] extra
    code, _, err = run(capsys, "world", "--seeds", "0", "--out", tmp_path, "--quiet")
    assert code == 1 and f"{tmp_path}: it is a directory" in err
    code, _, err = run(capsys, "world", "--seeds", "0", "--out", tmp_path / "no" / "x.npz")
    assert code == 1 and "no such directory" in err and str(tmp_path / "no") in err


def test_a_text_file_to_world_summary(tmp_path, capsys):
    path = tmp_path / "notes.txt"
    path.write_text("hello\n")
    pytest.importorskip("shapely")
    code, _, err = run(capsys, "world", "--summary", path)
    assert code == 1 and "not a .npz file" in err and "pickle" not in err


# -- theory text --------------------------------------------------------------------


def test_reproduce_help_says_what_quick_measures_and_how_long_it_takes(capsys):
    with pytest.raises(SystemExit) as info:
        main(["reproduce", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert info.value.code == 0 and "two minutes" not in text
    assert "to check the pipeline, not the paper's numbers" in text
    assert "s of CPU" in text and "wall on 2 cores" in text


def test_repr_counts_clauses_in_the_singular():
    theory = Theory([parse_clause("p(X) :- q(X).")], "p", 1)
    assert repr(theory) == "<Theory p/1: 1 clause>"
    assert repr(Theory([], "p", 1)) == "<Theory p/1: 0 clauses>"


names = st.text(min_size=1, max_size=8)
# A comparison's name (`<`) makes an atom a comparison, not a predicate of a clause.
predicates = names.filter(lambda n: n not in COMPARISONS)


@settings(max_examples=200, deadline=None)
@given(predicates, predicates, names)
def test_theory_files_round_trip_every_name(target, pred, constant):
    clause = Clause(
        Atom(target, (Var("A"),)),
        (
            Literal(Atom(pred, (Var("A"), Var("B")))),
            Literal(Atom("=", (Var("B"), Const(constant)))),
        ),
    )
    for theory in (Theory([clause], target, 1), Theory([], target, 2)):
        back = Theory.from_text(theory.to_text())
        assert (back.target, back.arity, back.clauses) == (
            theory.target, theory.arity, theory.clauses)


def test_a_theory_with_a_bad_target_line_is_an_error():
    for line in ("% target: /1\n", "% target: 'a\\q'/1\n", "% target: p/x\n"):
        with pytest.raises(FoilkitError, match="bad target line"):
            Theory.from_text(line)
