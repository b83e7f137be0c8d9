"""The `foilkit` command: subcommands come from the `foilkit.commands` entry points.

Each entry point names a `register(subparsers)` function that adds one
subparser and sets `func=run`, where `run(args) -> int`. This keeps the CLI
open to `spatial` and `modal` without foilkit importing them.

foilkit's own commands are found without reading the installed entry points
(importlib.metadata costs about 60 ms, a sixth of a small `foilkit learn`);
`--help` and every other command still list and load them all.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from .errors import FoilkitError

#: The `foilkit.commands` entry points foilkit itself declares (pyproject.toml).
OWN_COMMANDS = {
    "datalog": "foilkit.commands.datalog:register",
    "examples": "foilkit.commands.examples:register",
    "learn": "foilkit.commands.learn:register",
    "test": "foilkit.commands.test:register",
}


def _load(target: str):
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser with every subcommand, or only `command` when it names one.

    Loading just the command being run keeps start-up fast: `foilkit datalog`
    never imports pymunk or scikit-learn.
    """
    parser = argparse.ArgumentParser(
        prog="foilkit", description="Learn readable Horn-clause rules from relational data."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    if command in OWN_COMMANDS:
        _load(OWN_COMMANDS[command])(sub)
        return parser
    from importlib.metadata import entry_points

    commands = {ep.name: ep for ep in entry_points(group="foilkit.commands")}
    names = [command] if command in commands else sorted(commands)
    clashes: dict[str, list[str]] = {}
    for name in names:
        try:
            register = commands[name].load()
        except (ImportError, AttributeError) as err:
            package, problem = unavailable(commands[name], err)
            if name == command:
                raise FoilkitError(problem) from None
            if problem.startswith("the"):
                clashes.setdefault(package, []).append(name)
            continue
        register(sub)
    for package, names in clashes.items():
        # Another project's package under foilkit's import name: one line for all its commands.
        listing = ", ".join(f"`foilkit {n}`" for n in names)
        print(f"foilkit: {_clash(package)}, so {listing} cannot run{_ADVICE}", file=sys.stderr)
    return parser


def _subparser(parser: argparse.ArgumentParser, name: str | None):
    for action in parser._subparsers._group_actions if parser._subparsers else ():
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(name)
    return None


_ADVICE = ": install foilkit in a virtual environment of its own"
# The extra that a subcommand's package needs.
_EXTRAS = {"spatial": "spatial", "modal": "modal"}
# The extra that installs each package a command may import (pyproject.toml's extras).
_MODULE_EXTRAS = {
    "shapely": "spatial", "networkx": "spatial", "tqdm": "spatial", "scipy": "modal",
    "pymunk": "physics", "sklearn": "ml", "matplotlib": "plot", "pyarrow": "tables",
    "pandas": "tables", "polars": "tables", "duckdb": "tables", "joblib": "parallel",
    "dask": "dask", "distributed": "dask", "ray": "ray",
}


def unavailable(ep, err: Exception) -> tuple[str, str]:
    """`(package, why)`: the package of entry point `ep` and why its subcommand cannot
    load, in one line.

    foilkit's `modal` and `spatial` share their import names with unrelated
    PyPI packages (Modal Labs' `modal`, `spatial`); when one of those is what
    Python imports, the command is named unavailable instead of a traceback.
    """
    package = ep.value.split(":")[0].split(".")[0]
    if _clash(package):
        return package, f"{_clash(package)}, so `foilkit {ep.name}` cannot run{_ADVICE}"
    if isinstance(err, AttributeError):
        return package, f"`foilkit {ep.name}`: {err}; its entry point is stale: reinstall foilkit"
    extra = _EXTRAS.get(package, package)
    return package, (
        f"`foilkit {ep.name}` needs the [{extra}] extra ({err}): "
        f"pip install 'foilkit[{extra}]'"
    )


def _clash(package: str) -> str:
    """What is wrong when `package` is another project's, or "" when it is foilkit's."""
    import importlib.util
    from importlib.metadata import packages_distributions
    from pathlib import Path

    module = sys.modules.get(package)
    spec = importlib.util.find_spec(package) if module is None else None
    origin = getattr(module, "__file__", None) or (spec.origin if spec else None)
    ours = Path(__file__).resolve().parent.parent
    foreign = origin is not None and Path(origin).resolve().parent.parent != ours
    others = [d for d in packages_distributions().get(package, []) if d != "foilkit"]
    if not (foreign or others):
        return ""
    owner = f", installed by {', '.join(others)}" if others else ""
    return (
        f"the '{package}' package Python imports ({origin}{owner}) is another project's "
        "of the same name, not foilkit's"
    )


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in OWN_COMMANDS:
        # None of foilkit's commands uses BLAS; OpenBLAS's thread pool costs about
        # 20 ms CPU at numpy's import (2 cores), so it starts with one thread.
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        parser = build_parser(argv[0] if argv else None)
    except FoilkitError as err:
        print(f"foilkit: {err}", file=sys.stderr)
        return 1
    args, extra = parser.parse_known_args(argv)
    if extra:
        # Reported by the subcommand's parser, so the usage shown is that command's.
        sub = _subparser(parser, getattr(args, "command", None))
        (sub or parser).error(f"unrecognized arguments: {' '.join(extra)}")
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except FoilkitError as err:
        print(f"foilkit {args.command}: {err}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        # The reader went away (`foilkit ... | head`): not an error of ours.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as err:
        where = f"{err.filename}: " if getattr(err, "filename", None) else ""
        print(f"foilkit {args.command}: {where}{err.strerror or err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except ModuleNotFoundError as err:
        # A command whose extra is not installed gets as far as its first heavy import.
        package = (err.name or "").split(".")[0]
        extra = _MODULE_EXTRAS.get(package)
        if extra is None:
            raise
        print(f"foilkit {args.command}: needs {package}, which the [{extra}] extra installs: "
              f"pip install 'foilkit[{extra}]'", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
