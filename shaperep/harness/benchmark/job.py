"""The benchmark's per-(mesh, method) job: one basis at the largest k level, every level scored
from its prefix, and a mesh the method cannot handle kept as a row with the reason.

A benchmark collection (config ``benchmark``) runs each (mesh, method) as one cached job,
:func:`bench_job`: load the mesh, ask the method whether it declines it (``Method.skip(mesh)
-> str | None``, when the method defines it: a ``skipped`` row), search α or fit as the request
says, solve one basis at the largest k level and score every level k from its prefix, in every
projection and measure; a :class:`~shaperep.errors.ShapeRepError` raised on the way (a mesh
that fails validation, an eigen solve that fails verification) becomes one ``failed`` row with
the one-line reason, so the run goes on and the mesh stays in every table. Beside the rows the
job stores the per-vertex error |v − v̂| (n,) at the largest level in the request's projection
(for the gallery) and, when asked, the reconstruction (for the interactive viewers).

The k levels of a mesh of n vertices are ``clip(round(f · n), k_min, k_max)`` for each
fraction f (:func:`k_levels`); the α search and a fitted method's fit run at the largest level,
and the smaller levels are prefixes of that basis (as ``mse_vs_k`` is for the paper's meshes).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from shaperep import registry
from shaperep.errors import ShapeRepError
from shaperep.harness.joblog import log
from shaperep.harness.request import RunRequest
from shaperep.harness.rows import SCORE_COLUMNS
from shaperep.harness.run import execute, prepare
from shaperep.io import atomic_path, write_rows
from shaperep.spectral.projection import Projector

if TYPE_CHECKING:
    import pandas as pd

STATUS_COLUMNS = ["status", "reason"]
CLUSTER_COLUMNS = ["cluster_cut", "k_cluster_end"]
BENCH_COLUMNS = (SCORE_COLUMNS + [c for c in STATUS_COLUMNS if c not in SCORE_COLUMNS]
                 + ["level"] + [c for c in CLUSTER_COLUMNS if c not in SCORE_COLUMNS])
"""The score columns (:data:`shaperep.harness.rows.SCORE_COLUMNS`), then ``status`` (``ok``,
``skipped``, ``failed``), ``reason`` (empty when ok), ``level`` (the k level's fraction of n),
``cluster_cut`` and ``k_cluster_end`` (from the basis's info when the engine reports them)."""


def k_levels(n: int, fractions: Sequence[float], k_min: int, k_max: int) -> list[int]:
    """The k of each level: ``clip(round(f · n), k_min, min(k_max, n))``, one per fraction.

    >>> k_levels(5154, [0.01, 0.03, 0.1], 20, 500)
    [52, 155, 500]
    """
    top = min(int(k_max), int(n))
    return [int(min(max(round(f * n), int(k_min)), top)) for f in fractions]


def _empty_row(r: RunRequest, status: str, reason: str, n_vertices: int | None) -> dict:
    row: dict[str, Any] = {c: None for c in BENCH_COLUMNS}
    row.update({"mesh": r.labels.mesh, "method": r.labels.method, "n_vertices": n_vertices,
                "projection": r.evaluation.projection, "measure": r.evaluation.measure,
                "n_params": 0, "conventions": r.labels.conventions, "status": status,
                "reason": " ".join(reason.split())})
    return row


def bench_job(request: Mapping[str, Any], fractions: Sequence[float], k_min: int,
              projections: Sequence[str], measures: Sequence[str], out: str | Path,
              errors_out: str | Path, keep_reconstruction: bool = False) -> pd.DataFrame:
    """:func:`run_bench_job`, its rows as a DataFrame (columns :data:`BENCH_COLUMNS`)."""
    import pandas as pd

    rows = run_bench_job(request, fractions, k_min, projections, measures, out, errors_out,
                         keep_reconstruction)
    return pd.DataFrame(rows).reindex(columns=BENCH_COLUMNS)


def run_bench_job(request: Mapping[str, Any], fractions: Sequence[float], k_min: int,
                  projections: Sequence[str], measures: Sequence[str], out: str | Path,
                  errors_out: str | Path, keep_reconstruction: bool = False) -> list[dict]:
    """Run one (mesh, method) of a benchmark collection and write its rows (``out``, columns
    :data:`BENCH_COLUMNS`) and its per-vertex errors (``errors_out``, an ``.npz`` with
    ``vertex_error`` (n,) float32 in the mesh's units at the largest level, ``k``, ``status``
    and, if ``keep_reconstruction``, ``reconstructed`` (n, 3) float32); return the rows.

    ``request``: the plan's request with k = the largest level's cap (k_max). ``fractions``:
    the levels' fractions of n (:func:`k_levels`; ``k_min`` their floor). The rows cover every
    level × projection (the request's first) × measure (the request's first); a mesh the
    method declines or a ShapeRepError is one row with ``status`` and ``reason``.
    """
    r = RunRequest.from_dict(request)
    ev, label, mesh_label = r.evaluation, r.labels.method, r.labels.mesh
    projections, measures = ev.projections(projections), ev.measures(measures)
    n_vertices, errors = None, {"status": "failed"}
    try:
        mesh = prepare(r.mesh)
        n_vertices = mesh.n_vertices
        ks = k_levels(mesh.n_vertices, fractions, k_min, ev.k)
        reason = registry.get(r.method.name).skip_reason(mesh, **r.method.params)
        if reason:
            rows = [_empty_row(r, "skipped", reason, n_vertices)]
            errors = {"status": "skipped"}
            log.info("%s %s: skipped (%s)", mesh_label, label, reason)
        else:
            if ev.k_fraction is not None:  # the k rule refuses a k ≥ n (levels are capped)
                ev.for_mesh(mesh.n_vertices, mesh.source or mesh.name)
            at_top = replace(r, evaluation=replace(ev, k=max(ks), k_fraction=None))
            result = execute(at_top, mesh, _progress(ev.measure))
            scored = result.rows(sorted(set(ks)), projections, measures)
            info = result.basis.info
            rows = []  # one row set per level, also where clipping gives two levels one k
            for fraction, k in zip(fractions, ks, strict=True):
                for row in scored:
                    if row["k"] == k:
                        rows.append({**row, "status": "ok", "reason": "", "level": fraction,
                                     **{c: row.get(c, info.get(c)) for c in CLUSTER_COLUMNS}})
            recon = Projector(mesh, result.basis, ev.projection).reconstruct(max(ks))
            errors = {"status": "ok", "k": max(ks),
                      "vertex_error": recon.vertex_error.astype(np.float32)}
            if keep_reconstruction:
                errors["reconstructed"] = recon.reconstructed.astype(np.float32)
            log.info("%s %s: k = %s, %s = %.6g (%.1f s)", mesh_label, label, ks, ev.measure,
                     result.mse, result.seconds)
    except ShapeRepError as exc:
        reason = " ".join(str(exc).split())
        rows = [_empty_row(r, "failed", reason, n_vertices)]
        log.warning("%s %s: failed: %s", mesh_label, label, reason)
    write_rows(rows, BENCH_COLUMNS, out)  # no pandas: ≈ 0.3–0.5 s of a job's start-up
    with atomic_path(errors_out) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, **errors)
    return rows


def _progress(measure: str):
    """Log an α sample (stage, α, error) or a fit's step (text)."""
    def report(step: Any) -> None:
        if hasattr(step, "alpha"):
            log.info("%-6s α = %.4f  %s = %.6g", step.stage, step.alpha, measure, step.mse)
        else:
            log.info("%s", step)

    return report
