"""The paper's experiments as jobs: prepare a mesh, build a basis, search α, score, the gallop.

Each function is one workflow job (``workflow/scripts/*.py`` only unpack ``snakemake`` and call
it). Everything numerical is delegated to :mod:`shaperep.pipeline`, :mod:`shaperep.projection`,
:mod:`shaperep.alpha_fast` and :mod:`shaperep.alpha_search`; this module decides *what* is
computed and writes it atomically (:func:`shaperep.io.atomic_path`) as tidy CSV/JSON/NPZ.

A method *key* (the workflow's method wildcard, a label in every table) may differ from the
registry *method* it runs (config ``methods: {key: {method: ...}}``): jobs take the registry
name for numerics and ``label`` for the tables.

Score rows (see :data:`SCORE_COLUMNS`) are one per (mesh, method, α, k, projection, measure).
"""

from __future__ import annotations

import contextlib
import json
import logging
import platform
import sys
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

import methods
import shaperep
from shaperep.alpha_search import AlphaSample
from shaperep.conventions import get_conventions
from shaperep.eigen import Eigenbasis
from shaperep.errors import ShapeRepError
from shaperep.io import atomic_path, write_text
from shaperep.mesh import Mesh, load_mesh
from shaperep.pipeline import build_basis, find_alpha, resolve_params
from shaperep.projection import Projector

log = logging.getLogger("shaperep.experiments")

SCORE_COLUMNS = ["mesh", "n_vertices", "method", "alpha", "k", "projection", "measure", "mse",
                 "seconds", "conventions", "solver", "residual", "params", "shaperep",
                 "numpy", "python"]


@contextlib.contextmanager
def job_log(path: str | Path | None) -> Iterator[logging.Logger]:
    """Send logging, stdout and stderr of one job to its log file (or leave them alone)."""
    if path is None:
        yield log
        return
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        handler = logging.StreamHandler(fh)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
        root = logging.getLogger()
        root.addHandler(handler)
        root.setLevel(logging.INFO)
        old = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = fh
        try:
            yield log
        except ShapeRepError as exc:
            # a user-facing error (bad mesh, bad parameter, solver failure): one line in the log
            # and on the job's stderr, no traceback; Snakemake reports the failed rule
            message = f"shaperep: error: {' '.join(str(exc).split())}"
            log.error(message)
            print(message, file=old[1], flush=True)
            raise SystemExit(1) from None
        except Exception:
            log.exception("job failed")
            raise
        finally:
            sys.stdout, sys.stderr = old
            root.removeHandler(handler)


def provenance() -> dict[str, str]:
    return {"shaperep": shaperep.__version__, "numpy": np.__version__,
            "python": platform.python_version()}


# --------------------------------------------------------------------------- meshes


def prepare_mesh(source: str, close_holes: bool, out: str | Path, name: str) -> Mesh:
    """Load and validate ``source`` once; store vertices/faces as ``.npz`` for later jobs."""
    mesh = load_mesh(source, close_holes=close_holes)
    with atomic_path(out) as tmp:
        np.savez(tmp, vertices=mesh.vertices, faces=mesh.faces,
                 meta=np.array(json.dumps({"name": name, "source": source,
                                           "close_holes": bool(close_holes),
                                           "notes": list(mesh.notes)})))
    log.info("%s (%s): %d V, %d F", name, source, mesh.n_vertices, mesh.n_faces)
    return mesh


def read_mesh(path: str | Path) -> Mesh:
    """A mesh written by :func:`prepare_mesh`."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        return Mesh(z["vertices"], z["faces"], meta["name"], meta["source"],
                    tuple(meta["notes"]))


# --------------------------------------------------------------------------- bases


def method_params(method: str, params: Mapping[str, Any] | None, conventions: str,
                  eps: float | None, alpha: float | None = None) -> dict[str, Any]:
    """Resolved parameters: convention defaults, ε (where declared), config params, α."""
    declared = {p.name for p in methods.get(method).parameters}
    merged: dict[str, Any] = {}
    if eps is not None and "eps" in declared:
        merged["eps"] = eps
    merged.update(params or {})
    if alpha is not None:
        merged["alpha"] = alpha
    return resolve_params(method, merged, conventions)


def basis_job(mesh_path: str | Path, method: str, k: int, params: Mapping[str, Any],
              out: str | Path, solver: str | None = None) -> Eigenbasis:
    """One eigenbasis of size k_max; every k ≤ k_max is served from its prefix."""
    mesh = read_mesh(mesh_path)
    k = min(int(k), mesh.n_vertices)
    log.info("%s %s k=%d params=%s", mesh.name, method, k, dict(params))
    basis = build_basis(mesh, method, k, params, solver)
    basis.save(out)
    log.info("solved in %.1f s (%s), residual %.1e", basis.seconds, basis.solver,
             basis.residual)
    return basis


def alpha_search_job(mesh_path: str | Path, method: str, k: int, params: Mapping[str, Any],
                     settings: Mapping[str, Any], conventions: str, samples_out: str | Path,
                     alpha_out: str | Path, basis_out: str | Path,
                     solver: str | None = None, label: str | None = None) -> float:
    """Search α ∈ [0, 1] minimising the error at k; write samples, α* and the basis at α*.

    The search is :func:`shaperep.pipeline.find_alpha`, as for ``shaperep mse --alpha auto``;
    α* is the best *exactly* evaluated α and the basis saved at α* is an exact solve of size k.

    ``settings``: ``grid`` (exact search only), ``xtol``, ``measure`` and ``projection``
    (``null`` means the convention's own for this method). ``label``: the method key written
    to the tables (default ``method``).
    """
    mesh = read_mesh(mesh_path)
    k = min(int(k), mesh.n_vertices)
    label = label or method
    conv = get_conventions(conventions)
    measure = settings.get("measure") or conv.measure
    projection = settings.get("projection") or conv.projection_for(method)
    xtol = float(settings.get("xtol", 5e-3))
    start = time.perf_counter()

    def progress(sample: AlphaSample) -> None:
        log.info("%-6s α = %.4f  %s = %.6g  (%.1f s)", sample.stage, sample.alpha, measure,
                 sample.mse, time.perf_counter() - start)

    found = find_alpha(mesh, method, k, params, projection=projection, measure=measure,
                       solver=solver, grid=int(settings.get("grid", 6)), xtol=xtol,
                       progress=progress)
    engine = found.engine
    basis = build_basis(mesh, method, k, {**params, "alpha": found.alpha}, solver)
    seconds = time.perf_counter() - start
    n_exact = sum(s.stage != "approx" for s in found.samples)
    info = dict(basis.info, alpha_search_seconds=seconds)
    Eigenbasis(basis.eigenvalues, basis.eigenvectors, basis.mass, basis.residual,
               basis.solver, basis.seconds, info).save(basis_out)
    frame = pd.DataFrame([{"mesh": mesh.name, "method": label, "k": k, "measure": measure,
                           "projection": projection, "alpha": s.alpha, "mse": s.mse,
                           "stage": s.stage, "order": i}
                          for i, s in enumerate(found.samples)])
    write_csv(frame, samples_out)
    write_text(alpha_out, json.dumps({"mesh": mesh.name, "method": label, "k": k,
                                      "alpha": found.alpha, "mse": found.mse,
                                      "measure": measure, "projection": projection,
                                      "engine": engine, "n_evaluations": n_exact,
                                      "n_approx": found.n_evaluations - n_exact,
                                      "seconds": seconds}, indent=2) + "\n")
    log.info("α* = %.4f (%s = %.6g) after %d exact and %d approximate evaluations (%s), "
             "%.1f s", found.alpha, measure, found.mse, n_exact, found.n_evaluations - n_exact,
             engine, seconds)
    return found.alpha


# --------------------------------------------------------------------------- scores


def projections_for(method: str, conventions: str, extra: Iterable[str]) -> list[str]:
    """The convention's projection for ``method`` first, then the extra ones (no repeats)."""
    return list(dict.fromkeys([get_conventions(conventions).projection_for(method), *extra]))


def measures_for(conventions: str, extra: Iterable[str]) -> list[str]:
    return list(dict.fromkeys([get_conventions(conventions).measure, *extra]))


def score_rows(mesh: Mesh, basis: Eigenbasis, method: str, ks: Iterable[int],
               projections: Sequence[str], measures: Sequence[str], conventions: str,
               label: str | None = None) -> list[dict[str, Any]]:
    """Tidy rows for every (k, projection, measure) from one basis (k clipped to its size)."""
    ks = sorted({int(k) for k in ks if 1 <= int(k) <= basis.k})
    params = basis.info.get("params", {})
    seconds = float(basis.info.get("alpha_search_seconds", basis.seconds))
    rows = []
    for projection in projections:
        projector = Projector(mesh, basis, projection)
        for k in ks:
            recon = projector.reconstruct(k)
            for measure in measures:
                rows.append({
                    "mesh": label or mesh.name, "n_vertices": mesh.n_vertices,
                    "method": method, "alpha": params.get("alpha"), "k": k,
                    "projection": projection, "measure": measure,
                    "mse": recon.measure(measure, mesh, projector.areas), "seconds": seconds,
                    "conventions": conventions, "solver": basis.solver,
                    "residual": basis.residual, "params": json.dumps(params, sort_keys=True),
                    **provenance(),
                })
    return rows


def score_job(mesh_path: str | Path, basis_path: str | Path, method: str, label: str,
              ks: Iterable[int], projections: Sequence[str], measures: Sequence[str],
              conventions: str, out: str | Path) -> pd.DataFrame:
    """Scores of one cached basis for every k in ``ks`` (and its own k_max)."""
    mesh = read_mesh(mesh_path)
    basis = Eigenbasis.load(basis_path)
    rows = score_rows(mesh, basis, method, [*ks, basis.k], projections, measures,
                      conventions, label)
    frame = pd.DataFrame(rows, columns=SCORE_COLUMNS)
    write_csv(frame, out)
    log.info("%s %s: %d rows", label, method, len(frame))
    return frame


def gallop_job(basis_paths: Mapping[str, str], poses: Sequence[str], close_holes: bool,
               k: int, projections: Sequence[str], measures: Sequence[str], conventions: str,
               out: str | Path, registry: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Reconstruct every pose with the one basis per method computed on the reference pose.

    The poses share the reference's connectivity; only the vertex positions change, so the
    basis (and its mass) stays fixed while the signal X is each pose's coordinates.
    ``registry``: method key → registry method (default: the key).
    """
    registry = dict(registry or {})
    rows = []
    bases = {method: Eigenbasis.load(path) for method, path in basis_paths.items()}
    for pose in poses:
        mesh = load_mesh(pose, close_holes=close_holes)
        for method, basis in bases.items():
            projs = projections_for(registry.get(method, method), conventions, projections)
            for row in score_rows(mesh, basis, method, [k], projs, measures, conventions):
                rows.append({"pose": pose, **row})
        log.info("pose %s done", pose)
    frame = pd.DataFrame(rows)
    write_csv(frame, out)
    return frame


# --------------------------------------------------------------------------- sensitivity

NORMALISATIONS = ("none", "area")


def normalised(mesh: Mesh, normalisation: str) -> Mesh:
    """``mesh`` as given (``none``) or scaled about the origin to unit total area (``area``).

    Every operator here is scale-equivariant (cotangent stiffness is scale free, masses and
    |K|-type weights scale uniformly, ε is relative to the median and the quadric radius is in
    rings), so the basis computed on the file's mesh serves the scaled one; reconstruction is
    linear in X, hence the scaled error is the file-unit error times 1/√area.
    """
    if normalisation == "none":
        return mesh
    if normalisation != "area":
        raise ValueError(f"normalisation must be one of {NORMALISATIONS}, got {normalisation!r}")
    return mesh.with_vertices(mesh.vertices / np.sqrt(mesh.total_area()))


def variant_score_job(mesh_path: str | Path, basis_path: str | Path, method: str, label: str,
                      projections: Sequence[str], measures: Sequence[str],
                      normalisations: Sequence[str], conventions: str,
                      out: str | Path) -> pd.DataFrame:
    """Scores of one sweep basis at its own k for every projection × normalisation × measure
    (:data:`SCORE_COLUMNS` plus ``normalisation``)."""
    mesh = read_mesh(mesh_path)
    basis = Eigenbasis.load(basis_path)
    rows = []
    for normalisation in normalisations:
        scaled = normalised(mesh, normalisation)
        for row in score_rows(scaled, basis, method, [basis.k], projections, measures,
                              conventions, label):
            rows.append({**row, "normalisation": normalisation})
    frame = pd.DataFrame(rows, columns=[*SCORE_COLUMNS, "normalisation"])
    write_csv(frame, out)
    log.info("%s %s: %d rows", label, method, len(frame))
    return frame


def sensitivity_plan(sensitivity: Mapping[str, Any],
                     paper: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One entry per (quantity, choice, setting) of the config's ``sensitivity`` section.

    A quantity is ``{mesh, method, alpha?, name?}`` (a method key, α fixed: the paper's); a
    choice is ``{meshes?, methods?, settings}`` where ``meshes``/``methods`` restrict the
    quantities it applies to and ``settings`` maps a setting name to an override of the
    quantity: ``mesh`` (another mesh entry), ``method`` (another method key or sensitivity
    variant), ``projection`` (default: the conventions'), ``normalisation`` (``none``/``area``).
    The first setting of a choice is the paper's (normally ``{}``). Each entry names the basis
    (mesh, method, α) and the scoring (projection, normalisation), plus the paper's value of
    the quantity (``paper``: config ``paper`` entry of (mesh, method) at its k, if any).
    """
    printed = {(p["mesh"], p["method"]): float(p["mse"]) for p in paper}
    plan = []
    for q in sensitivity.get("quantities", []):
        alpha = q.get("alpha")
        name = q.get("name") or (q["method"] if alpha is None else f"{q['method']}@{alpha:g}")
        for choice, spec in sensitivity.get("choices", {}).items():
            if spec.get("meshes") and q["mesh"] not in spec["meshes"]:
                continue
            if spec.get("methods") and q["method"] not in spec["methods"]:
                continue
            for i, (setting, override) in enumerate(spec["settings"].items()):
                override = override or {}
                unknown = set(override) - {"mesh", "method", "projection", "normalisation"}
                if unknown:
                    raise ValueError(f"sensitivity choice {choice!r} setting {setting!r}: "
                                     f"unknown override {sorted(unknown)}")
                plan.append({
                    "shape": q["mesh"], "quantity": name, "choice": choice,
                    "setting": str(setting), "paper_setting": i == 0,
                    "mesh": override.get("mesh", q["mesh"]),
                    "method": override.get("method", q["method"]),
                    "label": q["method"], "alpha": alpha,
                    "projection": override.get("projection"),
                    "normalisation": override.get("normalisation", "none"),
                    "paper": printed.get((q["mesh"], q["method"])),
                })
    return plan


def write_csv(frame: pd.DataFrame, out: str | Path) -> None:
    with atomic_path(out) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.10g")
