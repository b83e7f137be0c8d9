"""Write the API reference (docs/api/*.md) from the packages' docstrings.

    python docs/gen_api.py

One page per package; one section per name in the package's `__all__`, in
the order of `PAGES` below: its signature and its docstring, and for a class
its public methods and properties with the first paragraph of each
docstring. Doctest examples become `pycon` blocks (shown, not run by
tests/test_docs.py, since the packages' own doctests run them).
tests/test_api_docs.py checks that every exported name has its section.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "api"

# page -> (title, introduction, [(module, [(group heading, [names])])]). A name of
# a module's __all__ that no group lists goes under "Other".
PAGES: dict[str, tuple[str, str, list[tuple[str, list[tuple[str, list[str]]]]]]] = {
    "foilkit": (
        "foilkit",
        "The ILP engine: the Horn-clause language, fact bases, Datalog, the FOIL "
        "learner, tasks and theories. Needs numpy, scipy and lark only.",
        [
            (
                "foilkit",
                [
                    ("Learning", ["FOIL", "Task", "Theory"]),
                    ("Datalog and facts", ["evaluate", "FactBase", "SymbolTable", "read_facts"]),
                    (
                        "Reading text",
                        ["parse_program", "parse_clause", "parse_atom", "parse_term"],
                    ),
                    (
                        "The language",
                        [
                            "Var", "Const", "Compound", "ListTerm", "Atom", "Literal",
                            "Clause", "Directive", "Program",
                        ],
                    ),
                    ("Errors", ["FoilkitError", "ParseError", "DatalogError", "TaskError"]),
                ],
            )
        ],
    ),
    "spatial": (
        "spatial",
        "Scenes of 2-D objects, the spatial facts they emit, and (`spatial.physics`) "
        "the paper's ball, box and ramp room. Needs shapely and networkx; "
        "simulating needs pymunk (`pip install foilkit[physics]`).",
        [
            (
                "spatial",
                [
                    ("Scenes", ["Scene", "SceneObject", "Shape", "ObjectSpec", "Layout", "POSE"]),
                    ("Facts", ["facts", "block_facts", "block_factbase", "neighbours", "FactSet"]),
                    ("Predicates", ["PREDICATES", "Predicate", "Pairs", "MARGIN", "describe"]),
                    ("Errors", ["SceneError"]),
                ],
            ),
            (
                "spatial.physics",
                [
                    ("Generating data", ["generate", "run_block", "Block", "protocol", "Protocol",
                                         "TRAIN_SEEDS", "TEST_SEEDS"]),
                    ("The frozen protocol", ["PROTOCOL_VERSION", "fingerprint", "HELDOUT",
                                             "SeedSet", "DEVELOPMENT_SEEDS", "seed_status"]),
                    ("Datasets", ["Dataset"]),
                    ("The room", ["Room", "RoomConstants", "CONSTANTS", "LAYOUT", "ramp_normal"]),
                    ("Configurations", ["CONFIGS", "CONFIG_NAMES", "Config", "config_index",
                                        "select_configs"]),
                    ("The paper's modes (Table 1)", ["MODES", "Mode", "table1", "predict",
                                                     "classify", "ModeLabels", "mode_counts",
                                                     "summary"]),
                    ("Errors", ["PhysicsError"]),
                ],
            ),
        ],
    ),
    "modal": (
        "modal",
        "Modal action models: linear modes found by EM, selected by FOIL clauses and "
        "LDA; baselines and the paper's experiments. Needs scikit-learn "
        "(`pip install foilkit[ml]`).",
        [
            (
                "modal",
                [
                    ("The model", ["ModalModel", "load_model"]),
                    ("Segmentation into modes", ["Segmenter", "Mode", "stepwise_regression",
                                                 "StepwiseFit"]),
                    ("Classifying the mode", ["ModeClassifier", "PairRule", "FisherLDA"]),
                    ("Baselines", ["NoChange", "LocallyWeightedRegression", "center_on",
                                   "SVMModeClassifier", "NearestNeighbourModeClassifier",
                                   "true_modes"]),
                    ("Metrics", ["error_ratio", "mean_absolute_error", "accuracy", "band"]),
                    ("Printing", ["format_equation"]),
                    ("Errors", ["ModalError", "NotFittedError"]),
                ],
            )
        ],
    ),
}

# Descriptions of exported constants that have no docstring in the source.
NOTES = {
    "spatial.physics.TRAIN_SEEDS": "The paper protocol's training seeds: one block per seed "
    "and configuration.",
    "spatial.physics.TEST_SEEDS": "The paper protocol's test seeds, disjoint from the "
    "training seeds.",
    "spatial.physics.PROTOCOL_VERSION": "The version of the room's generator and protocol "
    "(2 since 2026-12-18); `fingerprint()` hashes it with the generator's source.",
    "spatial.physics.DEVELOPMENT_SEEDS": "(train, test) seeds the learners and the room were "
    "developed with, by name; every seed below 1000 counts as seen.",
    "spatial.physics.HELDOUT": "The three held-out `SeedSet`s, A, B and C, never used while "
    "developing; a claim's headline is the worst of the three.",
    "spatial.physics.CONSTANTS": "The paper's room settings, `RoomConstants()`: the default "
    "of every function that simulates or classifies.",
    "spatial.physics.CONFIG_NAMES": "The names of `CONFIGS`, in the same order (a "
    "configuration id indexes both).",
}

DOCTEST = re.compile(r"^(\s*)>>> ")


def exported(module_name: str) -> list[str]:
    """The public names of a module: its `__all__`, else its non-underscore, non-module names."""
    module = importlib.import_module(module_name)
    names = getattr(module, "__all__", None)
    if names is None:
        names = [
            n for n, v in vars(module).items()
            if not n.startswith("_") and not inspect.ismodule(v) and n != "annotations"
        ]
    return list(names)


def _annotation(value: object) -> str:
    if value is inspect.Parameter.empty:
        return ""
    return value if isinstance(value, str) else inspect.formatannotation(value)


def _default(value: object, scope: dict) -> str:
    """A default value as source text: the name of a module constant it is, else its repr."""
    text = repr(value)
    if len(text) <= 40 and " at 0x" not in text:
        return text
    for name, candidate in scope.items():
        if candidate is value and not name.startswith("_"):
            return name
    return "..."


def _scope(obj: object) -> dict:
    func = obj.__init__ if inspect.isclass(obj) else obj
    func = getattr(func, "__func__", func)
    return getattr(func, "__globals__", {})


def signature(obj: object, name: str) -> str:
    """`name(params) -> result` with annotations as written in the source."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return name
    scope = _scope(obj)
    parts, star_done = [], False
    params = [p for p in sig.parameters.values() if not p.name.startswith("_")]
    for p in params:
        if p.kind is p.KEYWORD_ONLY and not star_done:
            parts.append("*")
            star_done = True
        if p.kind is p.VAR_POSITIONAL:
            star_done = True
            text = f"*{p.name}"
        elif p.kind is p.VAR_KEYWORD:
            text = f"**{p.name}"
        else:
            text = p.name
        ann = _annotation(p.annotation)
        if ann:
            text += f": {ann}"
        if p.default is not inspect.Parameter.empty:
            default = _default(p.default, scope)
            text += f" = {default}" if ann else f"={default}"
        parts.append(text)
        if p.kind is p.POSITIONAL_ONLY and (
            p is params[-1] or params[params.index(p) + 1].kind is not p.POSITIONAL_ONLY
        ):
            parts.append("/")
    result = _annotation(sig.return_annotation)
    tail = f" -> {result}" if result else ""
    one_line = f"{name}({', '.join(parts)}){tail}"
    if len(one_line) <= 88:
        return one_line
    inner = "".join(f"    {part},\n" for part in parts)
    return f"{name}(\n{inner}){tail}"


def render_doc(doc: str | None) -> str:
    """A docstring as Markdown: doctest runs fenced as `pycon`, `::` cut to `:`."""
    if not doc:
        return ""
    lines = inspect.cleandoc(doc).splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        m = DOCTEST.match(line)
        if m:
            indent = len(m.group(1))
            block = []
            while i < len(lines) and lines[i].strip() and (
                len(lines[i]) - len(lines[i].lstrip()) >= indent
            ):
                block.append(lines[i][indent:])
                i += 1
            if out and out[-1].strip():
                out.append("")
            out += ["```pycon", *block, "```", ""]
            continue
        out.append(line[:-1] if line.endswith("::") else line)
        i += 1
    return "\n".join(out).strip()


def first_paragraph(doc: str | None) -> str:
    if not doc:
        return ""
    text = inspect.cleandoc(doc).split("\n\n")[0]
    if DOCTEST.match(text):
        return ""
    return " ".join(text.split())


def constant_docs(module_name: str) -> dict[str, str]:
    """Docstrings of module-level constants (a string right after `NAME = ...`),
    from every module of the package, keyed by name."""
    package = importlib.import_module(module_name)
    paths = [Path(package.__file__).parent]
    found: dict[str, str] = {}
    for path in sorted(p for d in paths for p in d.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        body = tree.body
        for node, nxt in zip(body, body[1:], strict=False):
            targets = (
                [node.target] if isinstance(node, ast.AnnAssign)
                else node.targets if isinstance(node, ast.Assign) else []
            )
            if (
                len(targets) == 1 and isinstance(targets[0], ast.Name)
                and isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant)
                and isinstance(nxt.value.value, str)
            ):
                found.setdefault(targets[0].id, nxt.value.value)
    return found


_PACKAGES = ("foilkit", "spatial", "modal")


def _own_and_inherited(cls: type) -> dict[str, object]:
    """The class's attributes, then those it inherits from the packages' own bases
    (foilkit.estimator.Estimator's get_params, ...), not from Python or other libraries."""
    found: dict[str, object] = {}
    for klass in cls.__mro__:
        if klass.__module__.split(".")[0] in _PACKAGES:
            for name, value in vars(klass).items():
                found.setdefault(name, value)
    return found


def members(cls: type) -> list[str]:
    """Lines for the public methods and properties of a class, its own first."""
    lines = []
    for name, value in _own_and_inherited(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, property):
            lines.append(_item(f"`{name}` (property)", value.__doc__))
        elif isinstance(value, classmethod | staticmethod):
            kind = "classmethod" if isinstance(value, classmethod) else "staticmethod"
            sig = _one_line(signature(value.__get__(None, cls), name))
            lines.append(_item(f"`{sig}` ({kind})", value.__func__.__doc__))
        elif inspect.isfunction(value):
            sig = inspect.signature(value)
            params = list(sig.parameters.values())[1:]
            stub = _with_signature(sig.replace(parameters=params))
            lines.append(_item(f"`{_one_line(signature(stub, name))}`", value.__doc__))
    return lines


def _item(label: str, doc: str | None) -> str:
    summary = first_paragraph(doc)
    return f"- {label} — {summary}" if summary else f"- {label}"


def _one_line(sig: str) -> str:
    sig = re.sub(r",\s*\)", ")", sig)
    sig = re.sub(r"\(\s+", "(", sig)
    return re.sub(r"\s+", " ", sig)


def _with_signature(sig: inspect.Signature):
    def stub() -> None:
        """Stands for a method without its `self`."""

    stub.__signature__ = sig
    return stub


def section(module_name: str, name: str, constants: dict[str, str]) -> str:
    module = importlib.import_module(module_name)
    obj = getattr(module, name)
    qual = f"{module_name}.{name}"
    out = [f"#### `{qual}`", ""]
    if inspect.isclass(obj):
        is_error = issubclass(obj, BaseException)
        bases = ", ".join(b.__name__ for b in obj.__bases__ if b is not object)
        kind = "exception" if is_error else "class"
        sig = signature(obj, name).removesuffix(" -> None") if not is_error else name
        out += ["```text", f"{kind} {sig}" + (f"  ({bases})" if bases else ""), "```", ""]
        out.append(render_doc(obj.__doc__))
        listed = [] if is_error else members(obj)
        if listed:
            out += ["", "Methods and properties:", "", *listed]
    elif callable(obj):
        out += ["```text", signature(obj, name), "```", "", render_doc(obj.__doc__)]
    else:
        value = repr(obj)
        if len(value) > 200:
            value = f"<{type(obj).__name__}: {_size(obj)}>"
        out += ["```text", f"{name} = {value}", "```", ""]
        out.append(render_doc(constants.get(name) or NOTES.get(qual)))
    return "\n".join(out).rstrip() + "\n"


def _size(obj: object) -> str:
    try:
        return f"{len(obj)} items"
    except TypeError:
        return type(obj).__name__


def page(key: str) -> str:
    title, intro, modules = PAGES[key]
    parts = [
        f"# API reference: `{title}`",
        "",
        intro,
        "",
        "Generated from the docstrings by `python docs/gen_api.py`; edit the docstrings, "
        "then run it again.",
        "",
    ]
    for module_name, groups in modules:
        names = exported(module_name)
        constants = constant_docs(module_name)
        module = importlib.import_module(module_name)
        parts += [f"## `{module_name}`", "", render_doc(module.__doc__), ""]
        listed = [n for _, group in groups for n in group]
        rest = [n for n in names if n not in listed]
        for heading, group in [*groups, ("Other", rest)]:
            shown = [n for n in group if n in names]
            if not shown:
                continue
            if groups:
                parts += [f"### {heading}", ""]
            for name in shown:
                parts.append(section(module_name, name, constants))
    text = "\n".join(parts)
    return re.sub(r"\n{3,}", "\n\n", text).rstrip() + "\n"


def main() -> int:
    OUT.mkdir(exist_ok=True)
    for key in PAGES:
        (OUT / f"{key}.md").write_text(page(key), encoding="utf-8")
        print(f"wrote {OUT / key}.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
