"""The workflow's jobs: prepare a mesh, evaluate a (mesh, method), a collection mesh, the gallop.

:func:`evaluate_job` and :func:`collection_mesh_job` are whole jobs (``workflow/scripts/*.py``
only unpack ``snakemake`` and call one); they are made of the steps below, each of which writes
its outputs, so a basis is solved once and read back by its scores and views. A job receives
its :class:`~shaperep.harness.request.RunRequest` as a dict (resolved and checked once by
:mod:`shaperep.harness.plan` when the workflow is planned; rebuilt here by the trusted
:meth:`~shaperep.harness.request.RunRequest.from_dict`), does its numerics through
:mod:`shaperep.harness.run`, and writes its outputs atomically as tidy CSV/JSON/NPZ.
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from shaperep import lazy
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh
from shaperep.harness.joblog import log
from shaperep.harness.request import RunRequest
from shaperep.harness.rows import row_columns, score_rows
from shaperep.harness.run import execute, policy_k, solve
from shaperep.io import write_rows, write_text
from shaperep.spectral.alpha import AlphaSample
from shaperep.spectral.basis import Eigenbasis

pd = lazy.module("pandas")  # a job writes its rows without it (io.write_rows: start-up)

SAMPLE_COLUMNS = ["mesh", "method", "k", "measure", "projection", "alpha", "mse", "stage",
                  "order"]


def prepare_mesh(source: str, out: str | Path, name: str, close_holes: bool = False,
                 components: str = "refuse") -> Mesh:
    """Load and validate ``source`` once; store it for later jobs (:meth:`Mesh.save`)."""
    mesh = load_mesh(source, close_holes=close_holes, components=components)
    mesh = Mesh(mesh.vertices, mesh.faces, name, source, mesh.notes)
    mesh.save(out)
    log.info("%s (%s): %d V, %d F%s", name, source, mesh.n_vertices, mesh.n_faces,
             "".join(f"; {note}" for note in mesh.notes))
    return mesh


def basis_job(request: Mapping[str, Any], mesh_path: str | Path, out: str | Path) -> Eigenbasis:
    """One eigenbasis of size k (the mesh's k_max) at a fixed α; every k' ≤ k is served from
    its prefix."""
    mesh = Mesh.load(mesh_path)
    r = RunRequest.from_dict(request)
    log.info("%s %s k=%d params=%s (%s, %s threads)", mesh.name, r.method.name,
             r.evaluation.for_mesh(mesh.n_vertices).k, r.method.params_at(),
             r.execution.solver, r.execution.threads)
    basis = solve(r, mesh, progress=lambda step: log.info("%s", step))  # a fit's steps
    basis.save(out)
    log.info("solved in %.1f s (%s), residual %.1e", basis.seconds, basis.solver,
             basis.residual)
    return basis


def alpha_search_job(request: Mapping[str, Any], mesh_path: str | Path,
                     samples_out: str | Path, alpha_out: str | Path,
                     basis_out: str | Path) -> float:
    """Search α ∈ [0, 1] minimising the request's error at k (as ``shaperep mse --alpha
    auto``); write every sample, α* (JSON) and the search's own exact basis at α*."""
    mesh = Mesh.load(mesh_path)
    r = RunRequest.from_dict(request)
    ev = r.evaluation.for_mesh(mesh.n_vertices)
    start = time.perf_counter()

    def progress(sample: AlphaSample) -> None:
        log.info("%-6s α = %.4f  %s = %.6g  (%.1f s)", sample.stage, sample.alpha,
                 ev.measure, sample.mse, time.perf_counter() - start)

    result = execute(r, mesh, progress)
    result.basis.save(basis_out)
    if result.reason is not None:  # the method declines this mesh: no samples, no α*
        write_rows([], SAMPLE_COLUMNS, samples_out)
        write_text(alpha_out, json.dumps({
            "mesh": r.labels.mesh or mesh.name, "method": r.labels.method, "k": ev.k,
            "alpha": None, "mse": None, "measure": ev.measure, "projection": ev.projection,
            "status": "skipped", "reason": result.reason}, indent=2) + "\n")
        log.info("skipped: %s", result.reason)
        return float("nan")
    found = result.search
    write_rows([{"mesh": r.labels.mesh or mesh.name, "method": r.labels.method, "k": ev.k,
                 "measure": ev.measure, "projection": ev.projection, "alpha": s.alpha,
                 "mse": s.mse, "stage": s.stage, "order": i}
                for i, s in enumerate(found.samples)], SAMPLE_COLUMNS, samples_out)
    write_text(alpha_out, json.dumps({
        "mesh": r.labels.mesh or mesh.name, "method": r.labels.method, "k": ev.k,
        "alpha": found.alpha, "mse": found.mse, "measure": ev.measure,
        "projection": ev.projection,
        "engine": found.engine, "n_evaluations": found.n_solves, "n_approx": found.n_approx,
        "seconds": result.seconds, "status": "ok", "reason": ""}, indent=2) + "\n")
    log.info("α* = %.4f (%s = %.6g) after %d exact and %d approximate evaluations (%s), "
             "%.1f s", found.alpha, ev.measure, found.mse, found.n_solves, found.n_approx,
             found.engine, result.seconds)
    return found.alpha


def score_job(request: Mapping[str, Any], mesh_path: str | Path, basis_path: str | Path,
              ks: Iterable[int], projections: Sequence[str], measures: Sequence[str],
              out: str | Path) -> list[dict[str, Any]]:
    """Score rows of one cached basis for every k in ``ks`` and the basis's own k, in the
    request's projection and measure and the extra ones; written to ``out`` and returned."""
    mesh = Mesh.load(mesh_path)
    r = RunRequest.from_dict(request)
    ev = r.evaluation.for_mesh(mesh.n_vertices)
    basis = Eigenbasis.load(basis_path)
    ks = sorted({policy_k(basis, int(k), ev.k_policy) for k in [*ks, ev.k]})
    rows = score_rows(mesh, basis, ks, ev.projections(projections), ev.measures(measures),
                      **r.labels.columns())
    write_rows(rows, row_columns(rows), out)
    log.info("%s %s: %d rows", r.labels.mesh, r.labels.method, len(rows))
    return rows


def gallop_job(bases: Mapping[str, str], requests: Mapping[str, Mapping[str, Any]],
               poses: Sequence[str], close_holes: bool, k: int, projections: Sequence[str],
               measures: Sequence[str], out: str | Path) -> list[dict[str, Any]]:
    """Reconstruct every pose with the one basis per method computed on the reference pose.

    The poses share the reference's connectivity; only the vertex positions change, so the
    basis (and its mass) stays fixed while the signal X is each pose's coordinates.
    ``bases`` and ``requests``: method key → basis path / the reference's request.
    """
    rows = []
    loaded = {key: Eigenbasis.load(path) for key, path in bases.items()}
    for pose in poses:
        mesh = load_mesh(pose, close_holes=close_holes)
        for key, basis in loaded.items():
            r = RunRequest.from_dict(requests[key])
            for row in score_rows(mesh, basis, [k], r.evaluation.projections(projections),
                                  r.evaluation.measures(measures), method=key,
                                  conventions=r.labels.conventions):
                rows.append({"pose": pose, **row})
        log.info("pose %s done", pose)
    write_rows(rows, ["pose", *row_columns(rows)], out)
    return rows


def evaluate_job(request: Mapping[str, Any], mesh_path: str | Path, out: Mapping[str, str],
                 ks: Iterable[int], projections: Sequence[str], measures: Sequence[str],
                 views: Mapping[str, Mapping[str, Any]]) -> None:
    """One (mesh, method) of ``meshes:``, from one process: its basis (α searched when ``out``
    has ``samples`` and ``alpha``: :func:`alpha_search_job`; else :func:`basis_job`), its score
    rows (:func:`score_job`) and each view of ``views`` with an output: ``rd`` (bits, band:
    :func:`~shaperep.harness.view_jobs.rate_distortion_job`) and ``invariance`` (k, pose:
    :func:`~shaperep.harness.view_jobs.invariance_job`). ``out``: basis, score, samples?, alpha?,
    rd?, invariance?"""
    if "samples" in out:
        alpha_search_job(request, mesh_path, out["samples"], out["alpha"], out["basis"])
    else:
        basis_job(request, mesh_path, out["basis"])
    ks = list(ks)
    score_job(request, mesh_path, out["basis"], ks, projections, measures, out["score"])
    if "rd" in out or "invariance" in out:
        from shaperep.harness import view_jobs
    if "rd" in out:
        rd = views["rd"]
        view_jobs.rate_distortion_job(request, mesh_path, out["basis"], ks, rd["bits"],
                                      measures, rd["band"], out["rd"])
    if "invariance" in out:
        inv = views["invariance"]
        view_jobs.invariance_job(request, mesh_path, out["basis"], inv["k"], inv["pose"],
                                 out["invariance"])


def collection_mesh_job(mesh: str, spec: Mapping[str, Any],
                        requests: Mapping[str, Mapping[str, Any]], ks: Iterable[int],
                        projections: Sequence[str], measures: Sequence[str],
                        out: str | Path) -> list[dict[str, Any]]:
    """Every method of one collection mesh from one process: the mesh prepared once
    (:func:`prepare_mesh`), each method's basis solved or α searched, its score rows
    (:func:`score_job`), all in one table. The mesh and bases are the job's scratch (the
    leaderboard reads the scores only)."""
    ks = list(ks)
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="shaperep-") as scratch:
        folder = Path(scratch)
        mesh_path = folder / "mesh.npz"
        prepare_mesh(spec["source"], mesh_path, mesh, spec["close_holes"], spec["components"])
        for method, request in requests.items():
            basis = folder / f"{method}.npz"
            if RunRequest.from_dict(request).method.searches_alpha:
                alpha_search_job(request, mesh_path, folder / f"{method}.samples.csv",
                                 folder / f"{method}.alpha.json", basis)
            else:
                basis_job(request, mesh_path, basis)
            rows += score_job(request, mesh_path, basis, ks, projections, measures,
                              folder / f"{method}.csv")
    write_rows(rows, row_columns(rows), out)
    return rows


def sweep_case_job(request: Mapping[str, Any], mesh_path: str | Path,
                   basis_path: str | Path | None, projections: Sequence[str],
                   normalisations: Sequence[str], out: str | Path) -> pd.DataFrame:
    """One basis of the sensitivity sweep scored under every projection and normalisation
    (:func:`~shaperep.harness.sensitivity.variant_score_job`): a configured basis
    (``basis_path``), else one solved here (:func:`basis_job`, the job's scratch)."""
    from shaperep.harness.sensitivity import variant_score_job

    if basis_path is not None:
        return variant_score_job(request, mesh_path, basis_path, projections, normalisations,
                                 out)
    with tempfile.TemporaryDirectory(prefix="shaperep-") as scratch:
        basis = Path(scratch) / "basis.npz"
        basis_job(request, mesh_path, basis)
        return variant_score_job(request, mesh_path, basis, projections, normalisations, out)
