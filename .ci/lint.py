"""The repository's own lints, a CI step (``.ci/run``) rather than hundreds of test cases.

- **module size**: every module of ``shaperep/`` and ``methods/`` has at most 400 lines
  (cohesion decides where code lives; this only flags a module that has outgrown its job);
- **no hand-written method list**: three or more shipped method names together in one line of
  the package, the tests or the workflow is a list that a new metric would have to join (the
  contract tests, corpus and golden tables take the registry instead); method names belong
  in their own plug-in files, the configs and the docs;
- **the paper's title**: the README and the workflow report name the reproduced paper by its
  title, and no document names it by another paper's;
- **no machine paths in the docs**: Markdown and report captions never quote an absolute path
  of one machine (``/work/…``, ``/home/…``, ``/root/…``, ``/tmp/…``);
- **source paths in the docs exist**: a Python or Snakemake file the docs name in backticks
  (``spectral/eigen.py``, ``harness/run.py: execute``) is a file of the repository, named from
  the root or by its trailing folders (docs/architecture.md walks the code by such paths, so a
  move that forgets a doc is caught); :data:`EXAMPLES` are files the docs ask a reader to write.

``python .ci/lint.py`` prints one line per problem and exits 1 if there is any; each check is a
function of the repository root, tested on a small fake tree (tests/test_architecture.py).
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MAX_LINES = 400
TITLE = "Shape representation by metric interpolation"
WRONG_TITLE = "Spectral multidimensional scaling"
MACHINE_PATH = re.compile(r"(?<![\w.~])/(?:work|home|root|tmp)/[\w.-]")
#: a backticked source path in a document, optionally followed by ``: what`` in the same span
SOURCE_PATH = re.compile(r"`([\w.-]+(?:/[\w.-]+)*\.(?:py|smk))(?::[^`]*)?`")
#: files the docs ask a reader to write (README "Adding a metric", docs/api.md), not ours
EXAMPLES = frozenset({"methods/mean_curvature.py", "radial.py"})
SOURCE_FOLDERS = ("shaperep", "methods", "workflow", "tests", "benchmarks", ".ci")


def module_sizes(root: Path) -> list[str]:
    files = [*(root / "shaperep").rglob("*.py"), *(root / "methods").glob("*.py")]
    out = []
    for path in sorted(files):
        lines = len(path.read_text().splitlines())
        if lines > MAX_LINES:
            out.append(f"{path.relative_to(root)}: {lines} lines (at most {MAX_LINES}; split "
                       "it where its jobs part, not at a line count)")
    return out


def method_lists(root: Path, names: Iterable[str]) -> list[str]:
    pattern = re.compile("|".join(re.escape(f'"{n}"') for n in names))
    out = []
    for path in sorted([*(root / "shaperep").rglob("*.py"), *(root / "tests").glob("*.py"),
                        *(root / "workflow").rglob("*.py"), *(root / "workflow").rglob("*.smk")]):
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if len(set(pattern.findall(line))) >= 3:
                out.append(f"{path.relative_to(root)}:{number}: a hand-written list of "
                           f"methods: {line.strip()}")
    return out


def _documents(root: Path) -> list[Path]:
    return sorted([root / "README.md", *(root / "docs").glob("*.md"),
                   *(root / "workflow" / "report").glob("*.rst"), root / "workflow" / "README.md"])


def paper_title(root: Path) -> list[str]:
    out = []
    for required in (root / "README.md", root / "workflow" / "report" / "workflow.rst"):
        if not required.is_file() or TITLE not in required.read_text():
            out.append(f"{required.relative_to(root)}: does not name the paper ({TITLE!r})")
    for path in _documents(root):
        if path.is_file() and WRONG_TITLE in path.read_text():
            out.append(f"{path.relative_to(root)}: names the wrong paper ({WRONG_TITLE!r})")
    return out


def machine_paths(root: Path) -> list[str]:
    out = []
    for path in _documents(root):
        if not path.is_file():
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if MACHINE_PATH.search(line):
                out.append(f"{path.relative_to(root)}:{number}: a machine path: "
                           f"{line.strip()[:80]}")
    return out


def doc_paths(root: Path) -> list[str]:
    sources = [p.relative_to(root).as_posix() for folder in SOURCE_FOLDERS
               for pattern in ("*.py", "*.smk") for p in (root / folder).rglob(pattern)]
    known = set(sources) | {part for s in sources
                            for part in ("/".join(s.split("/")[i:])
                                         for i in range(1, s.count("/") + 1))}
    out = []
    for path in _documents(root):
        if not path.is_file():
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            for name in SOURCE_PATH.findall(line):
                if name not in known and name not in EXAMPLES:
                    out.append(f"{path.relative_to(root)}:{number}: no such file: {name}")
    return out


def problems(root: Path = REPO, names: Iterable[str] | None = None) -> list[str]:
    """Every problem the lints find under ``root`` (``names``: the shipped methods, by
    default the registry's built-in ones)."""
    if names is None:
        from shaperep import registry

        names = [n for n in registry.names() if registry.origin(n).startswith("methods/")]
    return [*module_sizes(root), *method_lists(root, names), *paper_title(root),
            *machine_paths(root), *doc_paths(root)]


if __name__ == "__main__":
    found = problems()
    for line in found:
        print(f"lint: {line}")
    print(f"lint: {len(found)} problem(s)" if found else "lint: clean")
    sys.exit(1 if found else 0)
