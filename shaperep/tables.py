"""The paper's tables as pivots of the tidy score rows (see ``workflow/README.md`` for columns).

Inputs are the per-job CSVs written by :mod:`shaperep.experiments`; outputs are tidy CSVs under
``results/tables/``. No numerics beyond selecting, averaging over poses and dividing.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from shaperep.conventions import get_conventions
from shaperep.experiments import write_csv

COMPARISON_COLUMNS = ["mesh", "method", "k", "quantity", "measure", "projection", "alpha",
                      "paper", "ours", "ratio"]
KEY = ["mesh", "n_vertices", "method", "alpha", "k", "projection", "measure", "mse", "seconds"]


def read_all(paths: Sequence[str | Path]) -> pd.DataFrame:
    frames = [pd.read_csv(p) for p in paths]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def _ordered(frame: pd.DataFrame, first: Sequence[str]) -> pd.DataFrame:
    cols = [c for c in first if c in frame] + [c for c in frame if c not in first]
    return frame[cols]


def mse_table(score_paths: Sequence[str | Path], k_of: Mapping[str, int],
              out: str | Path) -> pd.DataFrame:
    """One row per (mesh, method, α, projection, measure) at the mesh's own k (the paper's)."""
    scores = read_all(score_paths)
    keep = scores["k"] == scores["mesh"].map(lambda m: int(k_of[m]))
    table = _ordered(scores[keep].reset_index(drop=True), KEY)
    write_csv(table, out)
    return table


def mse_vs_k_table(score_paths: Sequence[str | Path], out: str | Path) -> pd.DataFrame:
    """Every k of the configured range, per (mesh, method, projection, measure)."""
    table = _ordered(read_all(score_paths), KEY).sort_values(
        ["mesh", "method", "projection", "measure", "k"], kind="stable")
    write_csv(table, out)
    return table


def alpha_curves_table(sample_paths: Sequence[str | Path], alpha_paths: Sequence[str | Path],
                       paper: Sequence[Mapping[str, Any]], out: str | Path) -> pd.DataFrame:
    """All sampled (α, error) pairs, sorted by α, with α* and the paper's α* beside them."""
    samples = read_all(sample_paths)
    stars = pd.DataFrame([json.loads(Path(p).read_text()) for p in alpha_paths])
    if samples.empty:
        write_csv(samples, out)
        return samples
    stars = stars.rename(columns={"alpha": "alpha_star", "mse": "mse_star"})
    table = samples.merge(stars[["mesh", "method", "alpha_star", "mse_star"]],
                          on=["mesh", "method"], how="left")
    paper_alpha = {(p["mesh"], p["method"]): p.get("alpha") for p in paper}
    table["paper_alpha"] = [paper_alpha.get((m, meth)) for m, meth in
                            zip(table["mesh"], table["method"], strict=True)]
    table = table.sort_values(["mesh", "method", "alpha"], kind="stable")
    table = _ordered(table, ["mesh", "method", "k", "projection", "measure", "alpha", "mse",
                             "stage", "alpha_star", "mse_star", "paper_alpha"])
    write_csv(table, out)
    return table


def poses_table(gallop_path: str | Path, out: str | Path) -> pd.DataFrame:
    """Per-pose scores and, per (method, projection, measure), the average over the poses."""
    rows = pd.read_csv(gallop_path)
    group = ["method", "alpha", "k", "projection", "measure"]
    avg = rows.groupby(group, dropna=False, sort=False)["mse"].mean().reset_index()
    avg["pose"] = "average"
    table = pd.concat([rows[["pose", *group, "mse"]], avg[["pose", *group, "mse"]]],
                      ignore_index=True)
    write_csv(table, out)
    return table


def paper_comparison_table(mse_path: str | Path, poses_path: str | Path | None,
                           alpha_paths: Sequence[str | Path], paper: Sequence[Mapping[str, Any]],
                           conventions: str, extra_projections: Sequence[str],
                           out: str | Path) -> pd.DataFrame:
    """Every number the paper reports (MSE, α*) beside ours and the ratio ours / paper.

    MSE rows use the convention's measure; the convention's projection comes first, then the
    extra projections (e.g. area-optimal) so the better-posed value sits beside the paper's.
    """
    conv = get_conventions(conventions)
    scores = pd.read_csv(mse_path)
    if poses_path is not None:
        poses = pd.read_csv(poses_path)
        avg = poses[poses["pose"] == "average"].assign(mesh="gallop")
        scores = pd.concat([scores, avg], ignore_index=True)
    stars = {(s["mesh"], s["method"]): s["alpha"]
             for s in (json.loads(Path(p).read_text()) for p in alpha_paths)}
    rows = []
    for entry in paper:
        mesh, method, k = entry["mesh"], entry["method"], int(entry["k"])
        projections = list(dict.fromkeys([conv.projection_for(method), *extra_projections]))
        for projection in projections:
            hit = scores[(scores["mesh"] == mesh) & (scores["method"] == method)
                         & (scores["k"] == k) & (scores["projection"] == projection)
                         & (scores["measure"] == conv.measure)]
            ours = float(hit["mse"].iloc[0]) if len(hit) else float("nan")
            alpha = hit["alpha"].iloc[0] if len(hit) else None
            rows.append({"mesh": mesh, "method": method, "k": k, "quantity": "mse",
                         "measure": conv.measure, "projection": projection,
                         "alpha": alpha, "paper": entry["mse"], "ours": ours,
                         "ratio": ours / entry["mse"]})
        if entry.get("alpha") is not None and (mesh, method) in stars:
            ours = float(stars[(mesh, method)])
            rows.append({"mesh": mesh, "method": method, "k": k, "quantity": "alpha_star",
                         "measure": conv.measure, "projection": conv.projection_for(method),
                         "alpha": ours, "paper": entry["alpha"], "ours": ours,
                         "ratio": ours / entry["alpha"] if entry["alpha"] else float("nan")})
    table = pd.DataFrame(rows, columns=COMPARISON_COLUMNS)
    write_csv(table, out)
    return table
