"""Command line: ``shaperep methods | meshes | info | mse | basis | invariance | regression``.

``mse`` and ``basis`` turn their arguments into one
:class:`~shaperep.harness.request.RunRequest` (validated once, conflicts named) and carry it
out with :func:`shaperep.harness.run.execute`. User errors (bad mesh, unknown method, bad
parameter, conflicting options, solver failure) print one line, ``shaperep: error: …``, and
exit with status 2; no traceback. An :class:`~shaperep.errors.OptionError` names its options
as this command line spells them (:data:`SPELLING`: ``--k``, ``--param``, ...). Heavy
modules (pandas, matplotlib, Snakemake) are never imported here, and the numerical layers
only by the command that needs them: the options' choices are read when an option is parsed
or its help printed (:mod:`shaperep.cli_parser`; hence their metavars), so
``shaperep --help`` and ``shaperep methods`` import neither SciPy nor libigl.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import sys
import warnings
from collections.abc import Sequence
from typing import Any

from shaperep.cli_parser import MEASURES, build_parser  # noqa: F401  (MEASURES: re-exported)
from shaperep.errors import NumericalError, OptionError, ShapeRepError

EXIT_USER_ERROR = 2
EXIT_INTERNAL_ERROR = 3
#: How the command line calls a run request's options (an OptionError's fields).
SPELLING = {"alpha": "--alpha", "params": "--param", "k": "--k", "threads": "--threads",
            "k_policy": "--k-policy", "projection": "--projection", "measure": "--measure",
            "normalise": "--normalise", "components": "--components", "solver": "--solver",
            "close_holes": "--close-holes"}


def _request(args: argparse.Namespace):
    from shaperep.harness.request import RunRequest

    params: dict[str, Any] = {}
    for name, value in args.param:
        if name in params:
            raise ShapeRepError(f"--param {name} given twice ({params[name]!r} and {value!r})")
        params[name] = value
    return RunRequest.create(args.mesh, args.method, args.k, params=params, alpha=args.alpha,
                             projection=args.projection, measure=args.measure,
                             conventions=args.conventions, solver=args.solver,
                             threads=args.threads, close_holes=args.close_holes,
                             normalise=args.normalise, components=args.components,
                             k_policy=getattr(args, "k_policy", "keep"))


def _progress(args: argparse.Namespace, measure: str):
    if args.quiet or not sys.stderr.isatty():
        return None

    def show(sample) -> None:
        if isinstance(sample, str):  # a fitted method's step
            print(f"  {sample}", file=sys.stderr, flush=True)
            return
        print(f"  α = {sample.alpha:.4f}  {measure} = {sample.mse:.6g}  ({sample.stage})",
              file=sys.stderr, flush=True)

    return show


def cmd_methods(args: argparse.Namespace) -> None:
    from shaperep import registry

    methods = registry.registry()
    if args.json:
        print(json.dumps([{**m.as_dict(), "origin": registry.origin(m.name)}
                          for m in methods.values()], indent=2))
        return
    for m in methods.values():
        print(f"{m.name:18s} {m.description}")
        for p in m.parameters:
            spec = "|".join(p.choices) if p.choices else f"[{p.low}, {p.high}]"
            print(f"{'':20s}{p.name} = {p.default}  ({spec}) {p.description}")
        if not registry.origin(m.name).startswith("methods/"):
            print(f"{'':20s}(from {registry.origin(m.name)})")


def cmd_meshes(args: argparse.Namespace) -> None:
    from shaperep.geometry import catalog, procedural

    entries = [{"name": e.name, "file": e.file, "vertices": e.vertices, "faces": e.faces,
                "scale": e.scale} for e in catalog.registry().values()]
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
    from shaperep.geometry.repairs import boundary_loops
    from shaperep.geometry.sources import load_mesh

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
    from shaperep.harness.run import execute

    request = _request(args)
    result = execute(request, progress=_progress(args, request.evaluation.measure))
    row = result.rows()[0]
    if result.reason is not None:  # the method declines this mesh: a row, not an error
        if args.json:
            print(json.dumps({**row, "mse": None, "eigenvalue_k": None}))
        else:
            print(f"{row['mesh']}  {row['method']}  k={row['k']}  skipped: {result.reason}")
        return
    if not math.isfinite(row["mse"]):
        raise NumericalError(f"{row['measure']} error is not finite ({row['mse']}) for "
                             f"{row['method']} k={row['k']}")
    if args.json:
        samples = [] if result.search is None else [
            {"alpha": s.alpha, "mse": s.mse, "stage": s.stage} for s in result.search.samples]
        fit = result.basis.info.get("fit")
        print(json.dumps({**row, "alpha_samples": samples, **({"fit": fit} if fit else {})}))
        return
    from shaperep.geometry.readers import show

    alpha = "" if row["alpha"] is None else f"  alpha={row['alpha']:.4f}"
    print(f"{show(row['mesh'])}  n={row['n_vertices']}  {row['method']}  k={row['k']}{alpha}  "
          f"{row['projection']}  {row['measure']}={row['mse']:.6g}"
          f"{'  exact (round-off, not a result)' if row['exact'] else ''}  "
          f"({row['seconds']:.1f} s)")
    for part in result.basis.info.get("fit", {}).get("parts", []):
        print(f"  part {part['part']:2d}: {part['vertices']:6d} V  k={part['k']:4d}  "
              f"alpha={part['alpha']:.2f}  error share {100 * part['error_share']:5.1f} %")


def input_paths(spec: str) -> list[str]:
    """The files a mesh spec reads: the spec itself, and a registry mesh's mirror file."""
    from shaperep.geometry import catalog

    paths = [spec]
    entry = catalog.registry().get(spec)
    mirror = os.environ.get(catalog.MIRROR_ENV)
    if entry is not None and mirror:
        paths.append(os.path.join(mirror, entry.file))
    return paths


def cmd_basis(args: argparse.Namespace) -> None:
    from shaperep import registry
    from shaperep.harness.run import execute
    from shaperep.io import check_output, npz_members

    request = _request(args)
    method = request.method
    given = [o for o, v in (("--projection", args.projection), ("--measure", args.measure))
             if v is not None]
    if given and not (method.searches_alpha or registry.get(method.name).fitted):
        raise ShapeRepError(f"{' and '.join(given)} would change nothing here: a basis "
                            "depends on the score only through an α search (--alpha auto) "
                            f"or a fitted method's fit, and {method.name} at a fixed α "
                            "has neither; score it with `shaperep mse`")
    check_output(args.out, input_paths(args.mesh), force=args.force,
                 kind="shaperep basis file (.npz with eigenvalues and metadata)",
                 ours=lambda path: {"eigenvalues", "metadata"} <= npz_members(path))
    result = execute(request, progress=_progress(args, request.evaluation.measure))
    if result.reason is not None:
        raise ShapeRepError(f"method {method.name!r} declines this mesh ({result.reason}); "
                            "no basis written")
    basis = result.basis
    basis.save(args.out)
    print(f"wrote {args.out}: k={basis.k} n={basis.n} λ_max={basis.eigenvalues[-1]:.6g} "
          f"residual={basis.residual:.1e} ({basis.seconds:.1f} s, {basis.solver})")


def cmd_invariance(args: argparse.Namespace) -> None:
    from dataclasses import replace

    from shaperep.harness.invariance import invariance_rows
    from shaperep.harness.run import prepare

    request = _request(args)
    method, evaluation, execution = request.method, request.evaluation, request.execution
    if method.searches_alpha:
        raise ShapeRepError("invariance needs a fixed α (--alpha NUMBER), not --alpha auto")
    mesh = prepare(request.mesh)
    k = evaluation.for_mesh(mesh.n_vertices, mesh.source or mesh.name).k
    kinds = ["scaling", "rigid", "equi-affine"]
    pose = None
    if args.pose is not None:
        pose = prepare(replace(request.mesh, spec=args.pose))
        if pose.n_vertices != mesh.n_vertices or not (pose.faces == mesh.faces).all():
            raise ShapeRepError(f"--pose {args.pose}: not a pose of {args.mesh} (the "
                                "connectivity differs)")
        kinds.append("isometry")
    # the scores compared: the request's projection; the measure asked for, else the
    # dimensionless relative-area; a fitted method is fitted for the request's own score
    measure = args.measure or "relative-area"
    params = method.params_at()
    rows = invariance_rows(mesh, method.name, params, k, kinds, pose,
                           solver=execution.solver, threads=execution.threads,
                           projection=evaluation.projection, measure=measure,
                           fit_for=(evaluation.projection, evaluation.measure),
                           progress=_progress(args, measure))
    if args.json:
        print(json.dumps(rows))
        return
    print(f"{mesh.name}  {method.name}  k={k}  params={params}  {evaluation.projection}  "
          f"{measure}")
    for row in rows:
        mark = "declared invariant" if row["declared"] else ""
        change = "    exact" if row["exact"] else f"{row['score_change']:9.2e}"
        print(f"  {row['transform']:12s} spectrum {row['spectrum_change']:9.2e}   "
              f"score {change}  {mark}")


def cmd_regression(args: argparse.Namespace) -> int:
    from shaperep.harness import regression

    return regression.run(args.action, args.table, args.rtol, args.golden, args.subset,
                          force=args.force)


COMMANDS = {"methods": cmd_methods, "meshes": cmd_meshes, "info": cmd_info, "mse": cmd_mse,
            "basis": cmd_basis, "invariance": cmd_invariance, "regression": cmd_regression}
#: the commands whose work imports SciPy (the others, and every --help, import no NumPy)
SCIPY_COMMANDS = {"info", "mse", "basis", "invariance", "regression"}


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def show_warning(message, category, filename, lineno, file=None, line=None):
        print(f"shaperep: warning: {message}", file=sys.stderr)

    warnings.showwarning = show_warning
    try:
        return COMMANDS[args.command](args) or 0
    except ShapeRepError as exc:
        text = exc.worded(SPELLING) if isinstance(exc, OptionError) else str(exc)
        print(f"shaperep: error: {_with_context(args, text)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # output piped into `head` & co.: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("shaperep: interrupted", file=sys.stderr)
        return 130
    except (OSError, MemoryError) as exc:
        text = f"{type(exc).__name__}: {exc}"
        print(f"shaperep: error: {_with_context(args, text)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except Exception as exc:  # a bug: still one line, but a distinct exit status
        text = f"internal error ({type(exc).__name__}: {exc}); please report it"
        print(f"shaperep: error: {_with_context(args, text)}", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


def _with_context(args: argparse.Namespace, message: str) -> str:
    """One line naming the file (if the message does not already) and the job that failed."""
    from shaperep.geometry.readers import show

    message = " ".join(message.split())
    mesh = getattr(args, "mesh", None)
    if mesh is None:
        return message
    mesh = show(mesh)  # control characters (a newline in a file name) made visible
    job = args.command
    if getattr(args, "method", None):
        job += f" --method {args.method} --k {args.k}"
    elif str(mesh) in message:
        return message
    prefix = "" if str(mesh) in message else f"{mesh}: "
    return f"{prefix}{message} [job: {job}]"


#: NumPy submodules that SciPy's array-API layer (``scipy._lib.array_api_compat.numpy``, a
#: ``from numpy import *`` at ``import scipy.sparse``) loads eagerly and the command never uses
NUMPY_EXTRAS = ("f2py", "testing", "ma", "polynomial")


def defer_numpy_extras() -> None:
    """Make :data:`NUMPY_EXTRAS` lazy modules (the standard library's
    :class:`importlib.util.LazyLoader`): each is executed on its first attribute access, so it
    still works when used, but ``import scipy.sparse`` no longer executes them (≈ 100 ms of a
    ``shaperep basis`` process, most of it compiling ``numpy.f2py``'s regular expressions;
    docs/performance.md). Only the command's own process does this (:func:`entry`), never an
    import of the package; a module already imported, or one NumPy does not have, is left
    alone."""
    import importlib.util

    import numpy

    for name in NUMPY_EXTRAS:
        full = f"numpy.{name}"
        if full in sys.modules:
            continue
        spec = importlib.util.find_spec(full)
        if spec is None or spec.loader is None:
            continue
        spec.loader = importlib.util.LazyLoader(spec.loader)
        module = importlib.util.module_from_spec(spec)
        sys.modules[full] = module
        setattr(numpy, name, module)  # (NumPy's __getattr__ would import it again)
        spec.loader.exec_module(module)


def entry() -> None:
    """The ``shaperep`` command: :func:`main`, then exit with its status.

    Before exiting, every object still alive is moved out of the garbage collector's reach
    (``gc.freeze``): the interpreter's last collection would otherwise walk all of NumPy's and
    SciPy's objects only to free them at exit (≈ 40 ms of a 1.2 s ``shaperep basis`` on the
    horse; docs/performance.md). Nothing is skipped: atexit handlers, flushes and module
    teardown still run. A command that imports SciPy first defers NumPy's unused submodules
    (:func:`defer_numpy_extras`). In-process callers (the tests) call :func:`main`, which does
    neither.
    """
    argv = sys.argv[1:]
    if argv and argv[0] in SCIPY_COMMANDS and not {"-h", "--help"} & set(argv):
        defer_numpy_extras()
    code = main()
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":
    entry()
