"""The jobs of the view rules (``workflow/rules/views.smk``): rate–distortion, the codec,
invariance, the leaderboard.

Each ``*_job`` is one workflow job (as in :mod:`shaperep.harness.jobs`); each ``*_table``
gathers the jobs' CSVs into ``results/tables/``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from shaperep import lazy
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh
from shaperep.harness.invariance import COLUMNS as INVARIANCE_COLUMNS
from shaperep.harness.invariance import invariance_rows
from shaperep.harness.joblog import log
from shaperep.harness.request import RunRequest
from shaperep.harness.rows import param_columns
from shaperep.harness.run import declined
from shaperep.io import write_csv, write_rows, write_text
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.compression import rate_distortion

pd = lazy.module("pandas")  # a (mesh, method) view job writes its rows without it (io.write_rows)

RD_COLUMNS = ["mesh", "method", "k", "bits", "bits_per_vertex", "projection", "measure", "mse",
              "entropy_bits", "side_bits", "n_params", "connectivity_bits", "decoder_needs"]
#: ``decoder_needs`` of a row: what a decoder must hold besides the coded bits
NEEDS_CONNECTIVITY = "connectivity"  # the basis is rebuilt from the faces alone
NEEDS_BASIS = "basis"                # the basis (or the geometry it is computed from)
NEEDS_NOTHING = "nothing"            # a self-contained mesh codec (connectivity included)
#: the ``projection`` entry of a codec's rows (there are no coefficients)
CODEC = "codec"


def read_all(paths: Sequence[str | Path]) -> pd.DataFrame:
    frames = [pd.read_csv(p) for p in paths]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def rate_distortion_job(request: Mapping[str, Any], mesh_path: str | Path,
                        basis_path: str | Path, ks: Sequence[int], bits: Sequence[int],
                        measures: Sequence[str], band: int,
                        out: str | Path) -> list[dict[str, Any]]:
    """Rate and error of every (k, bits) from one cached basis (:mod:`~shaperep.spectral.
    compression`), in the request's projection; the basis's tuned parameters are in the rate.
    The rows are written to ``out`` and returned."""
    mesh = Mesh.load(mesh_path)
    r = RunRequest.from_dict(request)
    ev, labels = r.evaluation.for_mesh(mesh.n_vertices), r.labels
    basis = Eigenbasis.load(basis_path)
    n_params = int(basis.info.get("n_params", 0))
    params = param_columns(basis.info.get("params", {}))
    measures = ev.measures(measures)
    rows = []
    points = [] if declined(basis) else rate_distortion(
        mesh, basis, [*ks, ev.k], bits, ev.projection, measures, n_params=n_params, band=band)
    needs = (NEEDS_CONNECTIVITY if points and rebuilt_from_connectivity(r, mesh)
             else NEEDS_BASIS)
    for p in points:  # a method that declined the mesh has no points
        for measure in measures:
            rows.append({"mesh": labels.mesh, "method": labels.method, "k": p.k,
                         "bits": p.bits, "bits_per_vertex": p.bits_per_vertex,
                         "projection": ev.projection,
                         "measure": measure, "mse": p.errors[measure],
                         "entropy_bits": p.entropy_bits, "side_bits": p.side_bits,
                         "n_params": n_params, "connectivity_bits": 0,
                         "decoder_needs": needs, **params})
    write_rows(rows, [*RD_COLUMNS, *params], out)
    log.info("%s %s: %d rate–distortion points", labels.mesh, labels.method, len(rows))
    return rows


def rebuilt_from_connectivity(request: RunRequest, mesh: Mesh) -> bool:
    """Whether a decoder holding only the faces rebuilds the request's basis: the method has
    an operator (no fit to the shape) and it is unchanged when the vertices move to random
    positions (measured, not declared: of the shipped methods only the graph Laplacian)."""
    import numpy as np

    from shaperep import registry

    method = registry.get(request.method.name)
    if method.fitted or request.method.searches_alpha:
        return False
    params = request.method.params_at()
    moved = mesh.with_vertices(np.random.default_rng(0).normal(size=mesh.vertices.shape))
    a, b = method.build(mesh, **params), method.build(moved, **params)
    return all(abs(x - y).max() == 0 for x, y in zip(a, b, strict=True))


def codec_job(mesh_path: str | Path, mesh_label: str, bits: Sequence[int],
              measures: Sequence[str], out: str | Path) -> pd.DataFrame:
    """Draco's rate and error at each quantisation level (:mod:`~shaperep.spectral.codec`),
    as rate–distortion rows (method ``draco``, projection ``codec``, k 0; ``bits`` = bits per
    coordinate; ``entropy_bits`` = the encoded size, connectivity included)."""
    from shaperep.spectral.codec import draco_rate_distortion

    mesh = Mesh.load(mesh_path)
    rows = [{"mesh": mesh_label, "method": "draco", "k": 0, "bits": p.bits,
             "bits_per_vertex": p.bits_per_vertex, "projection": CODEC, "measure": measure,
             "mse": p.errors[measure], "entropy_bits": p.encoded_bits, "side_bits": 0,
             "n_params": 0, "connectivity_bits": p.connectivity_bits,
             "decoder_needs": NEEDS_NOTHING}
            for p in draco_rate_distortion(mesh, bits, measures) for measure in measures]
    frame = pd.DataFrame(rows, columns=RD_COLUMNS)
    write_csv(frame, out)
    log.info("%s draco: %d rate–distortion points", mesh_label, len(frame))
    return frame


def invariance_job(request: Mapping[str, Any], mesh_path: str | Path, basis_path: str | Path,
                   k: int, pose: str | None, out: str | Path) -> list[dict[str, Any]]:
    """Invariance rows of one (mesh, method) at the basis's own parameters (α* when searched),
    with ``k`` pairs; ``pose`` (a spec, prepared like the mesh) adds the isometry row. The rows
    are written to ``out`` and returned."""
    mesh = Mesh.load(mesh_path)
    r = RunRequest.from_dict(request)
    basis = Eigenbasis.load(basis_path)
    params = basis.info["params"]
    if declined(basis):  # the method declined this mesh: no invariance rows
        write_rows([], [c for c in INVARIANCE_COLUMNS if c != "params"], out)
        log.info("skipped: %s", declined(basis))
        return []
    kinds = ["scaling", "rigid", "equi-affine"]
    pose_mesh = None
    if pose is not None:
        pose_mesh = load_mesh(pose, close_holes=r.mesh.close_holes,
                              components=r.mesh.components)
        kinds.append("isometry")
    rows = invariance_rows(mesh, r.method.name, params, k, kinds, pose_mesh,
                           solver=r.execution.solver, threads=r.execution.threads,
                           mesh_label=r.labels.mesh, label=r.labels.method,
                           fit_for=(r.evaluation.projection, r.evaluation.measure))
    fixed = [c for c in INVARIANCE_COLUMNS if c != "params"]
    table = [{**{c: row[c] for c in fixed}, "alpha": row["params"].get("alpha"),
              **param_columns(row["params"])} for row in rows]
    write_rows(table, list(dict.fromkeys(c for row in table for c in row)), out)
    return table


def leaderboard_tables(score_paths: Mapping[str, Sequence[str]],
                       methods: Mapping[str, Sequence[str]], sources: Mapping[str, str],
                       labels: Mapping[str, str], board_out: str | Path,
                       winners_out: str | Path, markdown_out: str | Path) -> pd.DataFrame:
    """The leaderboard of every collection (``score_paths``/``methods``: collection → its
    score files / method keys): per-method board, per-mesh winners, and a Markdown version."""
    from shaperep.harness.collections import leaderboard, markdown

    boards, winners, text = [], [], []
    for name, paths in score_paths.items():
        board, winner = leaderboard(read_all(paths), name, methods[name], sources)
        boards.append(board)
        winners.append(winner)
        text.append(f"### {name} ({board['n_meshes'].iloc[0]} meshes; error relative to "
                    f"{board['reference'].iloc[0]}, {board['measure'].iloc[0]})\n\n"
                    + markdown(board, labels))
    board = pd.concat(boards, ignore_index=True)
    write_csv(board, board_out)
    write_csv(pd.concat(winners, ignore_index=True), winners_out)
    write_text(markdown_out, "\n".join(text))
    return board
