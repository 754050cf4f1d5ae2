"""The structure stays what docs/architecture.md says: layers in folders, imports that only go
down, no import cycle, every package folder installed. Short modules, no hand-written list of
methods and no doc naming a source file that is not there are lints, a CI step (.ci/lint.py),
tested here on a fake tree."""

from __future__ import annotations

import ast
import importlib.util
import tomllib
from pathlib import Path

import pytest
from conftest import REPO

PACKAGE = REPO / "shaperep"
#: What each part of the package may import (besides the standard library and third parties).
LAYERS = {
    "base": {"base"},
    "geometry": {"base", "geometry"},
    "spectral": {"base", "geometry", "spectral"},
    #: the fitted methods' cores, built on spectral (which must not import them)
    "fitting": {"base", "geometry", "spectral", "fitting"},
    #: shaperep.plugin: the plug-in API, the base declarations plus geometry's building blocks
    "plugin": {"base", "geometry", "plugin"},
    "methods": {"base", "geometry", "spectral", "fitting", "methods", "plugin", "face"},
    "registry": {"base", "methods", "registry"},
    "harness": {"base", "geometry", "spectral", "fitting", "methods", "registry", "harness"},
    "face": {"base", "face", "geometry", "spectral", "fitting", "harness", "registry"},
}


def module_name(path: Path) -> str:
    if path.is_relative_to(REPO / "methods"):
        rel = path.relative_to(REPO / "methods").with_suffix("")
        parts = ["shaperep", "methods", *rel.parts]
    else:
        parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules() -> dict[str, Path]:
    files = [*PACKAGE.rglob("*.py"), *(REPO / "methods").glob("*.py")]
    return {module_name(p): p for p in files}


def layer(name: str) -> str:
    parts = name.split(".")
    if len(parts) == 1 or parts[1] in ("__init__", "api", "cli", "cli_parser", "__main__"):
        return "face"
    if parts[1] in ("errors", "io", "lazy", "method"):
        return "base"
    return parts[1]


def imports(path: Path, known: set[str], top_level_only: bool) -> set[str]:
    """shaperep modules imported by ``path`` (``from shaperep import x`` resolves to the
    submodule ``shaperep.x`` when there is one)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else ast.walk(tree)
    found = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "shaperep"}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0 \
                and node.module.split(".")[0] == "shaperep":
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in known else node.module)
    return found & known


def test_layers_are_folders():
    for folder in ("geometry", "spectral", "fitting", "harness"):
        assert (PACKAGE / folder / "__init__.py").is_file()
    assert (REPO / "methods" / "__init__.py").is_file()


def test_every_package_folder_is_installed():
    """A folder of ``shaperep/`` with an ``__init__.py`` is in pyproject's package list (the
    list is explicit, so a new layer missing from it would be left out of a wheel)."""
    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"][
        "packages"])
    folders = {".".join(p.parent.relative_to(REPO).parts) for p in PACKAGE.rglob("__init__.py")}
    assert folders <= listed, sorted(folders - listed)


def test_imports_only_go_down_the_layers():
    known = set(modules())
    wrong = []
    for name, path in modules().items():
        for target in imports(path, known, top_level_only=False):
            if layer(target) not in LAYERS[layer(name)]:
                wrong.append(f"{name} ({layer(name)}) imports {target} ({layer(target)})")
    assert not wrong, "\n".join(wrong)


def test_no_import_cycle():
    known = set(modules())
    graph = {name: imports(path, known, top_level_only=True)
             for name, path in modules().items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for target in sorted(graph[node]):
            if state.get(target) == 1:
                cycle = [*stack[stack.index(target):], target]
                pytest.fail("import cycle: " + " → ".join(cycle))
            if target not in state:
                visit(target)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)


def test_the_cycle_check_finds_a_cycle(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("from shaperep import b\n")
    b.write_text("import shaperep.a\n")
    known = {"shaperep.a", "shaperep.b"}
    assert imports(a, known, True) == {"shaperep.b"} and imports(b, known, True) == {"shaperep.a"}


def _lint():
    spec = importlib.util.spec_from_file_location("ci_lint", REPO / ".ci" / "lint.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_lints_find_each_kind_of_problem(tmp_path):
    """.ci/lint.py (a CI step, not test cases) on a fake tree with one problem of each kind,
    then on the same tree mended."""
    lint = _lint()
    (tmp_path / "shaperep").mkdir()
    (tmp_path / "methods").mkdir()
    (tmp_path / "docs").mkdir()
    (tmp_path / "workflow" / "report").mkdir(parents=True)
    long = tmp_path / "shaperep" / "long.py"
    long.write_text("x = 1\n" * (lint.MAX_LINES + 1))
    listing = tmp_path / "shaperep" / "listing.py"
    listing.write_text('ALL = ("a", "b", "c")\n')
    (tmp_path / "README.md").write_text(f"{lint.WRONG_TITLE}\nsee /work/shared/meshes\n")
    (tmp_path / "workflow" / "report" / "workflow.rst").write_text(lint.TITLE)
    (tmp_path / "docs" / "map.md").write_text("`shaperep/long.py`, `spectral/gone.py: f`\n")
    found = lint.problems(tmp_path, names=["a", "b", "c"])
    assert len(found) == 6, found
    assert [f.split(":")[0] for f in found] == [
        "shaperep/long.py", "shaperep/listing.py", "README.md", "README.md", "README.md",
        "docs/map.md"]
    assert "401 lines" in found[0] and "hand-written" in found[1]
    assert found[5].endswith("no such file: spectral/gone.py")
    (tmp_path / "shaperep" / "spectral").mkdir()
    (tmp_path / "shaperep" / "spectral" / "gone.py").write_text("")
    long.write_text("x = 1\n" * lint.MAX_LINES)
    listing.write_text('ALL = ("a", "b")\n')
    (tmp_path / "README.md").write_text(f"{lint.TITLE}, meshes in ../shared/meshes\n")
    assert lint.problems(tmp_path, names=["a", "b", "c"]) == []
