"""The command line's parser: every command, option and help text of ``shaperep`` (the
commands themselves are in :mod:`shaperep.cli`). Option choices that live in the numerical
layers are read when an option is parsed or its help printed (:class:`_Choices`), so building
the parser imports neither SciPy nor libigl.
"""

from __future__ import annotations

import argparse
import importlib
import math
from collections.abc import Iterator, Sequence

from shaperep.harness.conventions import CONVENTIONS, DEFAULT_CONVENTIONS

#: ``shaperep --help``'s one paragraph (the module docstring is for developers)
DESCRIPTION = ("Spectral shape representation: project a mesh's coordinates onto the first k "
               "eigenfunctions of a Laplacian and score the reconstruction (Aflalo & Kimmel "
               "2012, and beyond). `shaperep COMMAND --help` describes each command.")


class _Choices(Sequence):
    """An option's choices, the names in ``module.attribute``, imported on first use."""

    def __init__(self, module: str, attribute: str) -> None:
        self.module, self.attribute = module, attribute

    def _names(self) -> list[str]:
        return list(getattr(importlib.import_module(self.module), self.attribute))

    def __getitem__(self, index):
        return self._names()[index]

    def __len__(self) -> int:
        return len(self._names())

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __contains__(self, name: object) -> bool:
        return name in self._names()


NORMALISATIONS = _Choices("shaperep.geometry.mesh", "NORMALISATIONS")
COMPONENT_POLICIES = _Choices("shaperep.geometry.validation", "COMPONENT_POLICIES")
PROJECTIONS = _Choices("shaperep.spectral.projection", "PROJECTIONS")
MEASURES = _Choices("shaperep.spectral.projection", "MEASURES")


def _parse_param(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name, value


def _alpha(text: str) -> float | str:
    if text == "auto":
        return text
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a number in [0, 1] or 'auto', got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1] or 'auto', got {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _add_mesh_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("mesh", help="mesh file, registry name (see `shaperep meshes`) or "
                                "procedural:NAME[:LEVEL]")
    p.add_argument("--close-holes", action=argparse.BooleanOptionalAction, default=None,
                   help="fill boundary loops with fan triangles first (default: the "
                        "conventions': no under principled, yes under paper)")
    p.add_argument("--normalise", choices=NORMALISATIONS, default="none", metavar="HOW",
                   help="rescale the mesh first: %(choices)s (default: none, the file's own "
                        "units)")
    p.add_argument("--components", choices=COMPONENT_POLICIES, default="refuse",
                   metavar="POLICY", help="meshes with several components: %(choices)s "
                                          "(refuse, the default, or keep the largest)")


def _add_method_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", required=True, help="method name (see `shaperep methods`)")
    p.add_argument("--k", type=_positive_int, required=True, help="number of basis functions")
    p.add_argument("--alpha", type=_alpha, default=None,
                   help="α in [0, 1], or 'auto' to search for the α minimising the error")
    p.add_argument("--param", action="append", type=_parse_param, default=[],
                   metavar="NAME=VALUE", help="method parameter, repeatable (e.g. eps=0.01)")
    p.add_argument("--conventions", choices=list(CONVENTIONS), default=DEFAULT_CONVENTIONS,
                   help="bundle of defaults: principled (default) or paper (as printed)")
    p.add_argument("--projection", choices=PROJECTIONS, default=None, metavar="NAME",
                   help="coefficients: %(choices)s (default metric; the α search minimises "
                        "the error under it)")
    p.add_argument("--measure", choices=MEASURES, default=None, metavar="NAME",
                   help="error measure: %(choices)s (default area, ∫|S−Ŝ|² da; the α "
                        "search minimises it)")
    p.add_argument("--solver", default=None, help="eigen solver: ldlt (default), "
                                                  "arpack (the baseline) or dense")
    p.add_argument("--k-policy", choices=["keep", "extend", "shrink"], default="keep",
                   help="when k cuts an eigenvalue cluster (the first-k subspace is not "
                        "unique): keep k and warn (default), extend k to the cluster's end, "
                        "or shrink it to the cluster's start")
    p.add_argument("--threads", type=_positive_int, default=None,
                   help="CPU budget: ldlt's worker processes (default: 2) or the BLAS "
                        "threads of the others (default: 1, the faster on 2 cores)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="shaperep", description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("methods", help="list the registered methods and their parameters")
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("meshes", help="list registry meshes and procedural shapes")
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("info", help="load, validate and describe a mesh")
    _add_mesh_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("mse", help="reconstruction error of one method (one score row)")
    _add_mesh_options(p)
    _add_method_options(p)
    p.add_argument("--json", action="store_true", help="print the score row as one JSON object")

    p = sub.add_parser("basis", help="compute an eigenbasis and write it as .npz")
    _add_mesh_options(p)
    _add_method_options(p)
    p.add_argument("--out", required=True, help="output file (written exactly there, as .npz); "
                   "never the input mesh, and an existing file only if it is a basis file")
    p.add_argument("--force", action="store_true",
                   help="replace an existing --out file that is not a basis file")

    p = sub.add_parser("invariance", help="how the spectrum and the score change under "
                                          "scaling, rigid and equi-affine maps, an isometry")
    _add_mesh_options(p)
    _add_method_options(p)
    p.add_argument("--pose", default=None,
                   help="another pose of the same mesh (same connectivity): adds the isometry")
    p.add_argument("--json", action="store_true", help="print JSON rows")

    p = sub.add_parser("regression", help="check or regenerate a golden score table")
    p.add_argument("action", choices=["check", "update", "add", "check-paper", "update-paper"],
                   help="check/update: the fast golden table (recomputed here); add: rows of "
                        "shipped methods it has none for; "
                        "check-paper/update-paper: a workflow's paper_comparison.csv")
    p.add_argument("table", help="the golden table (check, update) or a fresh "
                                 "results/tables/paper_comparison.csv (check-paper, "
                                 "update-paper)")
    p.add_argument("--rtol", type=float, default=None,
                   help="one relative tolerance for every row (default: each quantity's own, "
                   "docs/engine.md)")
    p.add_argument("--golden", default=None,
                   help="check-paper/update-paper: the golden paper comparison (default: "
                        "tests/golden/paper_comparison.csv)")
    p.add_argument("--force", action="store_true",
                   help="update/update-paper: replace an existing file that is not a golden "
                        "table of that kind")
    p.add_argument("--subset", action="store_true",
                   help="check-paper: compare only the golden rows of the (mesh, method) pairs "
                        "the table has (a config that runs fewer methods, e.g. "
                        "config/paper.yaml); the skipped pairs are listed")
    return parser
