"""The API reference (docs/api/*.md) documents every exported name, and no other;
links between the docs' pages resolve.

Each public name of `foilkit`, `spatial`, `spatial.physics` and `modal` (its
`__all__`, or for a package without one, the classes and functions defined
in it) needs a section headed `#### `package.name`` on its package's page.
When this fails, run `python docs/gen_api.py` and commit docs/api/.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import re
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
API = ROOT / "docs" / "api"
MODULES = ["foilkit", "spatial", "spatial.physics", "modal"]
HEADING = re.compile(r"^#### `([\w.]+)`$", re.M)


def exported(module_name: str) -> list[str]:
    # spatial and modal need their extras; a core-only install skips their pages.
    module = pytest.importorskip(module_name)
    names = getattr(module, "__all__", None)
    if names is not None:
        return list(names)
    return [
        name
        for name, value in vars(module).items()
        if not name.startswith("_")
        and (inspect.isclass(value) or inspect.isfunction(value))
        and value.__module__.startswith(module_name)
    ]


def documented(page: str) -> set[str]:
    path = API / f"{page}.md"
    return set(HEADING.findall(path.read_text(encoding="utf-8"))) if path.exists() else set()


@pytest.mark.parametrize("module_name", MODULES)
def test_every_exported_name_is_documented(module_name: str) -> None:
    page = module_name.split(".")[0]
    sections = documented(page)
    missing = [n for n in exported(module_name) if f"{module_name}.{n}" not in sections]
    assert not missing, (
        f"docs/api/{page}.md has no section for {', '.join(missing)} of {module_name}: "
        "run `python docs/gen_api.py`"
    )


@pytest.mark.parametrize("page", sorted({m.split(".")[0] for m in MODULES}))
def test_no_section_for_a_name_that_is_gone(page: str) -> None:
    public = {f"{m}.{n}" for m in MODULES if m.split(".")[0] == page for n in exported(m)}
    stale = sorted(documented(page) - public)
    assert not stale, (
        f"docs/api/{page}.md documents {', '.join(stale)}, no longer exported: "
        "run `python docs/gen_api.py`"
    )


def test_reference_pages_hold_no_runnable_blocks() -> None:
    # tests/test_docs.py runs python and shell blocks; docstring examples are
    # shown as pycon and run by the packages' own doctests instead.
    for path in API.glob("*.md"):
        langs = re.findall(r"^```(\w*)", path.read_text(encoding="utf-8"), re.M)
        assert not {"python", "shell", "bash", "sh"} & set(langs), path.name


LINK = re.compile(r"\]\(([^)\s]+)\)")
FENCED = re.compile(r"^```.*?^```", re.S | re.M)


def slug(heading: str) -> str:
    """The anchor Python-Markdown's toc extension (mkdocs) gives a heading."""
    text = unicodedata.normalize("NFKD", heading).encode("ascii", "ignore").decode()
    text = re.sub(r"[^\w\s-]", "", text).strip().lower()
    return re.sub(r"[-\s]+", "-", text)


def test_links_between_pages_resolve() -> None:
    # What `mkdocs build --strict` checks, without needing mkdocs installed.
    docs = ROOT / "docs"
    anchors = {
        path: {slug(h) for h in re.findall(r"^#+ (.*)$", FENCED.sub("", path.read_text()), re.M)}
        for path in docs.rglob("*.md")
    }
    broken = []
    for path in anchors:
        for target in LINK.findall(FENCED.sub("", path.read_text())):
            if "://" in target or target.startswith("mailto:"):
                continue
            file, _, anchor = target.partition("#")
            dest = (path.parent / file).resolve() if file else path
            if dest.suffix != ".md":
                if not dest.is_file():
                    broken.append(f"{path.relative_to(ROOT)}: {target}")
            elif dest not in anchors or (anchor and anchor not in anchors[dest]):
                broken.append(f"{path.relative_to(ROOT)}: {target}")
    assert not broken, "broken links:\n" + "\n".join(broken)


@pytest.mark.parametrize("key", ["foilkit", "spatial", "modal"])
def test_reference_is_what_the_docstrings_generate(key):
    """An edited docstring must reach docs/api: run `python docs/gen_api.py`."""
    spec = importlib.util.spec_from_file_location("gen_api", ROOT / "docs" / "gen_api.py")
    gen_api = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen_api)
    try:
        page = gen_api.page(key)
    except ModuleNotFoundError as err:
        if key == "foilkit":
            raise
        pytest.skip(f"{key} needs {err.name}, of an extra that is not installed")
    assert (API / f"{key}.md").read_text(encoding="utf-8") == page


def test_every_page_is_in_the_site_navigation() -> None:
    # mkdocs only warns of a page left out of `nav`; the reader of the site never finds it.
    nav = set(re.findall(r":\s*(\S+\.md)\s*$", (ROOT / "mkdocs.yml").read_text(), re.M))
    pages = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md")}
    assert pages - nav == set(), "pages missing from mkdocs.yml's nav"
    assert nav - pages == set(), "nav names pages that do not exist"
