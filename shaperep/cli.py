"""Command line: ``shaperep methods | meshes | info | mse | basis``.

User errors (bad mesh, unknown method, bad parameter, solver failure) print one line,
``shaperep: error: …``, and exit with status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from collections.abc import Sequence
from typing import Any

import methods
from shaperep import data, procedural
from shaperep.conventions import CONVENTIONS, DEFAULT_CONVENTIONS, get_conventions
from shaperep.errors import NumericalError, ShapeRepError
from shaperep.mesh import COMPONENT_POLICIES, NORMALISATIONS, load_mesh
from shaperep.pipeline import build_basis, resolve_params, run_mse
from shaperep.projection import MEASURES, PROJECTIONS

EXIT_USER_ERROR = 2
EXIT_INTERNAL_ERROR = 3


def _parse_param(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name, value


def _alpha(text: str) -> float | str:
    if text == "auto":
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a number in [0, 1] or 'auto', got {text!r}") from None


def _add_mesh_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("mesh", help="mesh file, registry name (see `shaperep meshes`) or "
                                "procedural:NAME[:LEVEL]")
    p.add_argument("--close-holes", action="store_true", default=None,
                   help="fill boundary loops with fan triangles before anything else")
    p.add_argument("--normalise", choices=NORMALISATIONS, default="none",
                   help="rescale the mesh first (default: none, the file's own units)")
    p.add_argument("--components", choices=COMPONENT_POLICIES, default="refuse",
                   help="meshes with several components: refuse (default) or keep the largest")


def _add_method_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", required=True, help="method name (see `shaperep methods`)")
    p.add_argument("--k", type=int, required=True, help="number of basis functions")
    p.add_argument("--param", action="append", type=_parse_param, default=[],
                   metavar="NAME=VALUE", help="method parameter, repeatable (e.g. eps=0.01)")
    p.add_argument("--conventions", choices=list(CONVENTIONS), default=DEFAULT_CONVENTIONS,
                   help="bundle of defaults: principled (default) or paper (as printed)")
    p.add_argument("--solver", default=None, help="eigen solver (default: the fastest "
                                                  "available)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="shaperep", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("methods", help="list the registered methods and their parameters")
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("meshes", help="list registry meshes and procedural shapes")
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("info", help="load, validate and describe a mesh")
    _add_mesh_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("mse", help="reconstruction error of one method")
    _add_mesh_options(p)
    _add_method_options(p)
    p.add_argument("--alpha", type=_alpha, default=None,
                   help="α in [0, 1], or 'auto' to search for the minimum")
    p.add_argument("--projection", choices=PROJECTIONS, default=None,
                   help="coefficients: metric (default), area-optimal or unit-columns")
    p.add_argument("--measure", choices=list(MEASURES), default=None,
                   help="error measure: area (default, ∫|S−Ŝ|² da), frobenius, ...")
    p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("basis", help="compute an eigenbasis and write it as .npz")
    _add_mesh_options(p)
    _add_method_options(p)
    p.add_argument("--alpha", type=float, default=None, help="α in [0, 1]")
    p.add_argument("--out", required=True, help="output .npz file")
    return parser


def _load(args: argparse.Namespace):
    conventions = get_conventions(getattr(args, "conventions", DEFAULT_CONVENTIONS))
    close = conventions.close_holes if args.close_holes is None else args.close_holes
    return load_mesh(args.mesh, close_holes=close, normalisation=args.normalise,
                     components=args.components)


def _params(args: argparse.Namespace) -> dict[str, Any]:
    params = dict(args.param)
    if getattr(args, "alpha", None) not in (None, "auto"):
        params["alpha"] = args.alpha
    return resolve_params(args.method, params, args.conventions)


def cmd_methods(args: argparse.Namespace) -> None:
    registry = methods.registry()
    if args.json:
        print(json.dumps([m.as_dict() for m in registry.values()], indent=2))
        return
    for m in registry.values():
        print(f"{m.name:18s} {m.description}")
        for p in m.parameters:
            spec = "|".join(p.choices) if p.choices else f"[{p.low}, {p.high}]"
            print(f"{'':20s}{p.name} = {p.default}  ({spec}) {p.description}")


def cmd_meshes(args: argparse.Namespace) -> None:
    entries = [{"name": e.name, "file": e.file, "vertices": e.vertices, "faces": e.faces,
                "scale": e.scale} for e in data.registry().values()]
    shapes = [{"name": f"procedural:{name}", "default_level": level}
              for name, level in procedural.PROCEDURAL_SHAPES.items()]
    if args.json:
        print(json.dumps({"registry": entries, "procedural": shapes}, indent=2))
        return
    for s in shapes:
        print(f"{s['name']:34s} built in code (default level {s['default_level']})")
    for e in entries:
        print(f"{e['name']:34s} {e['vertices']:6d} V {e['faces']:6d} F  {e['file']}")


def cmd_info(args: argparse.Namespace) -> None:
    from shaperep.mesh import boundary_loops

    mesh = load_mesh(args.mesh, close_holes=bool(args.close_holes),
                     normalisation=args.normalise, components=args.components)
    info = {"mesh": mesh.name, "source": mesh.source, "n_vertices": mesh.n_vertices,
            "n_faces": mesh.n_faces, "boundary_loops": len(boundary_loops(mesh.faces)),
            "total_area": mesh.total_area(), "bbox_diagonal": mesh.bbox_diagonal(),
            "notes": list(mesh.notes)}
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        for key, value in info.items():
            print(f"{key:15s} {value}")


def cmd_mse(args: argparse.Namespace) -> None:
    conventions = get_conventions(args.conventions)
    mesh = _load(args)
    params = _params(args)
    projection = args.projection or conventions.projection_for(args.method)
    measure = args.measure or conventions.measure

    def progress(sample) -> None:
        print(f"  α = {sample.alpha:.4f}  {measure} = {sample.mse:.6g}  ({sample.stage})",
              file=sys.stderr, flush=True)

    result = run_mse(mesh, args.method, args.k, alpha="auto" if args.alpha == "auto" else None,
                     params=params, projection=projection, measure=measure,
                     solver=args.solver, progress=progress)
    if not math.isfinite(result.mse):
        raise NumericalError(f"{result.measure} error is not finite ({result.mse}) for "
                             f"{result.method} k={result.k}")
    out = {**result.as_dict(), "conventions": conventions.name}
    if args.json:
        print(json.dumps(out))
        return
    alpha = "" if result.alpha is None else f"  alpha={result.alpha:.4f}"
    print(f"{result.mesh}  n={result.n_vertices}  {result.method}  k={result.k}{alpha}  "
          f"{result.projection}  {result.measure}={result.mse:.6g}  ({result.seconds:.1f} s)")


def cmd_basis(args: argparse.Namespace) -> None:
    mesh = _load(args)
    basis = build_basis(mesh, args.method, args.k, _params(args), args.solver)
    basis.save(args.out)
    print(f"wrote {args.out}: k={basis.k} n={basis.n} λ_max={basis.eigenvalues[-1]:.6g} "
          f"residual={basis.residual:.1e} ({basis.seconds:.1f} s, {basis.solver})")


COMMANDS = {"methods": cmd_methods, "meshes": cmd_meshes, "info": cmd_info, "mse": cmd_mse,
            "basis": cmd_basis}


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def show_warning(message, category, filename, lineno, file=None, line=None):
        print(f"shaperep: warning: {message}", file=sys.stderr)

    warnings.showwarning = show_warning
    try:
        COMMANDS[args.command](args)
    except ShapeRepError as exc:
        print(f"shaperep: error: {_with_context(args, str(exc))}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # output piped into `head` & co.: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (OSError, MemoryError) as exc:
        text = f"{type(exc).__name__}: {exc}"
        print(f"shaperep: error: {_with_context(args, text)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except Exception as exc:  # a bug: still one line, but a distinct exit status
        text = f"internal error ({type(exc).__name__}: {exc}); please report it"
        print(f"shaperep: error: {_with_context(args, text)}", file=sys.stderr)
        return EXIT_INTERNAL_ERROR
    return 0


def _with_context(args: argparse.Namespace, message: str) -> str:
    """One line naming the file (if the message does not already) and the job that failed."""
    message = " ".join(message.split())
    mesh = getattr(args, "mesh", None)
    if mesh is None or str(mesh) in message:
        return message
    job = args.command
    if getattr(args, "method", None):
        job += f" --method {args.method} --k {args.k}"
    return f"{mesh}: {message} [job: {job}]"


if __name__ == "__main__":
    sys.exit(main())
