"""The benchmark's gathering jobs: its tables (rows joined with each job's cost, leaderboards
per category and overall), its figures, gallery, interactive viewers and one static HTML page.

Each function is one workflow job of ``workflow/rules/benchmark.smk`` (the scripts only unpack
``snakemake``). Costs come from the Snakemake benchmark TSV of each (mesh, method) job: ``s``
(wall seconds), ``cpu_time`` (CPU seconds of the job's process tree) and ``max_rss`` (peak
resident memory, MB). The cost figure plots CPU seconds: on a shared, loaded machine the wall
time measures the other users as much as the job.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh
from shaperep.harness.benchmark import leaderboard
from shaperep.harness.figures.benchmark import cost_figure, gallery_figure, rank_figure
from shaperep.harness.joblog import log
from shaperep.io import write_csv, write_text


def _cost(tsv: str | Path) -> tuple[float, float, float]:
    """(wall seconds, CPU seconds, max RSS in MB) of one Snakemake benchmark file (NaN where
    unreadable)."""
    try:
        frame = pd.read_csv(tsv, sep="\t")
    except (OSError, ValueError, pd.errors.EmptyDataError):
        return float("nan"), float("nan"), float("nan")
    last = frame.iloc[-1] if len(frame) else pd.Series(dtype=float)
    return tuple(float(pd.to_numeric(last.get(c), errors="coerce"))  # type: ignore[return-value]
                 for c in ("s", "cpu_time", "max_rss"))


def gather(rows: Sequence[str | Path], costs: Sequence[str | Path]) -> pd.DataFrame:
    """Every job's rows, with its ``job_seconds`` (wall), ``job_cpu_seconds`` and
    ``job_max_rss`` (MB) (``costs``: the benchmark files, in the order of ``rows``)."""
    frames = []
    for path, tsv in zip(rows, costs, strict=True):
        frame = pd.read_csv(path)
        frame["job_seconds"], frame["job_cpu_seconds"], frame["job_max_rss"] = _cost(tsv)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def tables_job(rows: Sequence[str], costs: Sequence[str], methods: Sequence[str],
               categories: Mapping[str, Sequence[str]], labels: Mapping[str, str],
               n_boot: int, seed: int, scores_out: str, board_out: str, markdown_out: str,
               meshes_out: str) -> pd.DataFrame:
    """scores.csv (every row with its job's cost), leaderboard.csv/.md (overall and per
    category, every measure and level) and meshes.csv (per mesh and method in its best
    projection, skipped and failed rows with their reasons)."""
    scores = gather(rows, costs)
    write_csv(scores, scores_out)
    board = leaderboard.boards(scores, methods, categories, n_boot=n_boot, seed=seed)
    write_csv(board, board_out)
    write_text(markdown_out, leaderboard.markdown(board, labels))
    per_mesh = leaderboard.per_mesh(scores, leaderboard.best_projections(scores))
    write_csv(per_mesh, meshes_out)
    bad = scores[scores["status"] != "ok"].drop_duplicates(["mesh", "method"])
    log.info("%d rows, %d (mesh, method) not ok", len(scores), len(bad))
    return board


def cost_points(scores: pd.DataFrame, measure: str, level: float) -> pd.DataFrame:
    """(mesh, method, ratio, seconds, max_rss) at one (measure, level), in each method's best
    projection; ratio to the reference of :func:`leaderboard.board`; seconds: the job's CPU
    seconds (its wall seconds where the CPU time is missing)."""
    projections = leaderboard.best_projections(scores)
    ok = leaderboard.per_mesh(scores, projections)
    ok = ok[(ok["status"] == "ok") & (ok["measure"] == measure) & np.isclose(ok["level"], level)]
    methods = list(dict.fromkeys(scores["method"]))
    reference = "lbo" if "lbo" in methods else methods[0]
    ref = ok[ok["method"] == reference].set_index("mesh")["mse"]
    cost = scores.drop_duplicates(["mesh", "method"]).set_index(["mesh", "method"])
    out = pd.DataFrame({"mesh": ok["mesh"], "method": ok["method"],
                        "ratio": ok["mse"].to_numpy() / ok["mesh"].map(ref).to_numpy()})
    cpu = cost["job_cpu_seconds"].fillna(cost["job_seconds"])
    out["seconds"] = [cpu.loc[(m, x)] for m, x in zip(out["mesh"], out["method"], strict=True)]
    out["max_rss"] = [cost.loc[(m, x), "job_max_rss"] for m, x in zip(out["mesh"],
                                                                       out["method"],
                                                                       strict=True)]
    return out


def figures_job(scores_path: str, board_path: str, measure: str, level: float,
                outputs: Mapping[str, str], styles: Mapping[str, Mapping[str, str]]) -> None:
    """The rank figure and the error-vs-cost figure (``outputs``: rank_png, rank_pdf,
    rank_txt, cost_png, cost_pdf, cost_txt)."""
    scores, board = pd.read_csv(scores_path), pd.read_csv(board_path)
    rank_figure(board, measure, level, outputs["rank_png"], outputs["rank_pdf"],
                outputs["rank_txt"], styles)
    cost_figure(cost_points(scores, measure, level), measure, level, outputs["cost_png"],
                outputs["cost_pdf"], outputs["cost_txt"], styles)


def _load(source: str, close_holes: bool, components: str) -> Mesh | None:
    try:
        return load_mesh(source, close_holes=close_holes, components=components)
    except Exception as exc:  # a mesh that fails to load is shown as such, not a dead run
        log.warning("%s: %s", source, exc)
        return None


def gallery_job(mesh_key: str, source: str, close_holes: bool, components: str,
                methods: Sequence[str], rows: Sequence[str], errors: Sequence[str],
                measure: str, png: str, pdf: str, caption: str,
                styles: Mapping[str, Mapping[str, str]], view: Mapping[str, Any] | None
                ) -> None:
    """The error maps of one mesh (``rows``/``errors``: each method's job CSV and npz)."""
    mesh = _load(source, close_holes, components)
    panels = []
    for method, row_path, err_path in zip(methods, rows, errors, strict=True):
        frame = pd.read_csv(row_path)
        first = frame.iloc[0]
        stored = np.load(err_path)
        ok = str(first["status"]) == "ok" and "vertex_error" in stored
        picked = frame[(frame["measure"] == measure) & (frame["k"] == frame["k"].max())] \
            if ok else frame
        panels.append({"method": method, "status": first["status"],
                       "reason": "" if pd.isna(first["reason"]) else str(first["reason"]),
                       "k": int(stored["k"]) if ok else None,
                       "vertex_error": stored["vertex_error"] if ok and mesh else None,
                       "mse": float(picked["mse"].iloc[0]) if ok else float("nan")})
    if mesh is None:
        mesh = Mesh(np.zeros((3, 3)), np.array([[0, 1, 2]]), mesh_key, source)
    mesh = Mesh(mesh.vertices, mesh.faces, mesh_key, source, mesh.notes)
    gallery_figure(mesh, panels, measure, png, pdf, caption, styles, view)


def interactive_job(mesh_key: str, source: str, close_holes: bool, components: str,
                    methods: Sequence[str], errors: Sequence[str], measure: str,
                    labels: Mapping[str, str], out: str) -> None:
    """The interactive viewer of one mesh from the jobs' stored reconstructions."""
    from shaperep.geometry.operators import voronoi_areas
    from shaperep.harness.interactive import reconstruction_page
    from shaperep.spectral.projection import MEASURES

    mesh = load_mesh(source, close_holes=close_holes, components=components)
    mesh = Mesh(mesh.vertices, mesh.faces, mesh_key, source, mesh.notes)
    areas = voronoi_areas(mesh)
    recons, k = [], 0
    for method, path in zip(methods, errors, strict=True):
        stored = np.load(path)
        if "reconstructed" not in stored:
            continue
        error = stored["vertex_error"].astype(float)
        k = int(stored["k"])
        value = float(MEASURES[measure](error**2, areas, mesh.vertices))
        recons.append((labels.get(method, method), stored["reconstructed"], error, value))
    reconstruction_page(mesh, recons, k, measure, out)


PAGE_CSS = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}
table{border-collapse:collapse;font-size:13px;margin:0.5em 0 1.5em}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
td:first-child,th:first-child{text-align:left}img{max-width:100%}
iframe{width:100%;height:720px;border:1px solid #ccc}"""


def _html_board(part: pd.DataFrame, labels: Mapping[str, str]) -> str:
    rows = []
    for _, r in part.iterrows():
        cells = [labels.get(r["method"], r["method"]), r["projection"],
                 f"{r['n_ok']} / {r['n_skipped']} / {r['n_failed']}",
                 f"{leaderboard._num(r['median_ratio'])} [{leaderboard._num(r['median_ratio_lo'])}"
                 f", {leaderboard._num(r['median_ratio_hi'])}]",
                 f"{leaderboard._num(r['mean_rank'], 2)} [{leaderboard._num(r['mean_rank_lo'], 2)}"
                 f", {leaderboard._num(r['mean_rank_hi'], 2)}]", str(r["wins"]),
                 str(r["n_cut"]), leaderboard._num(r["median_seconds"], 1)]
        rows.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells)
                    + "</tr>")
    head = ("<tr><th>method</th><th>projection</th><th>ok / skipped / failed</th>"
            "<th>median error ratio [95 % CI]</th><th>mean rank [95 % CI]</th><th>wins</th>"
            "<th>cut clusters</th><th>median s</th></tr>")
    return f'<table class="board">{head}{"".join(rows)}</table>'


def page_job(board_path: str, meshes_path: str, figures: Sequence[str],
             gallery: Sequence[str], viewers: Sequence[str], labels: Mapping[str, str],
             title: str, out: str) -> None:
    """One static HTML page: every leaderboard (per category, measure, level), the figures,
    the gallery, the per-mesh table with every skipped or failed row's reason, and the
    interactive viewers in frames; links are relative to the page's folder."""
    board, meshes = pd.read_csv(board_path), pd.read_csv(meshes_path)
    base = Path(out).parent
    rel = [str(Path(f).relative_to(base)) if Path(f).is_relative_to(base) else f
           for f in [*figures, *gallery, *viewers]]
    figs, gals, views = rel[:len(figures)], rel[len(figures):len(figures) + len(gallery)], \
        rel[len(figures) + len(gallery):]
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
             f"</title><style>{PAGE_CSS}</style></head><body><h1>{html.escape(title)}</h1>"]
    parts.append("<h2>Leaderboards</h2>")
    for (category, measure, level), part in board.groupby(["category", "measure", "level"],
                                                          sort=False):
        parts.append(f"<h3>{html.escape(category)}: {html.escape(measure)}, k = {level:.0%} "
                     f"of n ({part['n_meshes'].iloc[0]} meshes; error relative to "
                     f"{html.escape(str(part['reference'].iloc[0]))})</h3>")
        parts.append(_html_board(part, labels))
    parts.append("<h2>Figures</h2>")
    parts += [f'<p><img src="{html.escape(f)}" alt="{html.escape(Path(f).stem)}"></p>'
              for f in figs]
    parts.append("<h2>Gallery: per-vertex error maps</h2>")
    parts += [f'<p><img loading="lazy" src="{html.escape(f)}" '
              f'alt="{html.escape(Path(f).stem)}"></p>' for f in gals]
    parts.append("<h2>Interactive viewers</h2>")
    parts += [f'<p><a href="{html.escape(f)}">{html.escape(Path(f).stem)}</a></p>'
              f'<iframe loading="lazy" src="{html.escape(f)}" title="{html.escape(Path(f).stem)}">'
              "</iframe>" for f in views]
    bad = meshes[meshes["status"] != "ok"]
    parts.append(f"<h2>Skipped and failed ({len(bad)})</h2>")
    parts.append(bad[["mesh", "method", "status", "reason"]].to_html(index=False,
                                                                      classes="status"))
    parts.append("</body></html>")
    write_text(out, "\n".join(parts) + "\n")
