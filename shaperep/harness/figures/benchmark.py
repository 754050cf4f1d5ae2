"""Figures of the benchmark (:mod:`shaperep.harness.benchmark.leaderboard`), drawn from its
tables and the jobs' stored per-vertex errors only:

- :func:`rank_figure`: mean rank per method with its 95 % bootstrap interval, one panel per
  category (overall first);
- :func:`cost_figure`: error relative to the reference against seconds and against peak memory
  per (mesh, method) (the jobs' Snakemake benchmark TSVs), method medians and their Pareto front;
- :func:`gallery_figure`: one mesh's per-vertex error maps, one panel per method, one shared
  logarithmic colour scale.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib import colors as mcolors
from matplotlib import ticker as mticker

from shaperep.geometry.mesh import Mesh
from shaperep.harness.figures.common import (
    STYLE,
    Styles,
    draw_mesh,
    method_colour,
    method_label,
    save,
)
from shaperep.harness.figures.paper import log_scale


def _main(board: pd.DataFrame, measure: str, level: float) -> pd.DataFrame:
    return board[(board["measure"] == measure) & np.isclose(board["level"], level)]


def rank_figure(board: pd.DataFrame, measure: str, level: float, png: str | Path,
                pdf: str | Path, caption_out: str | Path, styles: Styles) -> str:
    """Mean rank (1 = best) of every method per category, with its 95 % bootstrap interval
    over meshes, at one (measure, level); methods in the overall order on every panel."""
    plt.rcParams.update(STYLE)
    part = _main(board, measure, level)
    categories = list(dict.fromkeys(part["category"]))
    order = list(part[part["category"] == categories[0]]["method"])[::-1]  # best on top
    fig, axes = plt.subplots(1, len(categories), figsize=(1.9 * len(categories) + 1.6,
                                                          0.9 + 0.28 * len(order)),
                             sharey=True, squeeze=False)
    y = np.arange(len(order))
    for ax, category in zip(axes[0], categories, strict=True):
        rows = part[part["category"] == category].set_index("method").reindex(order)
        for j, method in enumerate(order):
            r = rows.loc[method]
            colour = method_colour(styles, method)
            ax.errorbar(r["mean_rank"], j, xerr=[[max(r["mean_rank"] - r["mean_rank_lo"], 0)],
                                                 [max(r["mean_rank_hi"] - r["mean_rank"], 0)]],
                        fmt="o", color=colour, ecolor=colour, capsize=2, ms=5)
        ax.set_title(f"{category} ({int(rows['n_meshes'].max())} meshes)")
        ax.set_xlabel("mean rank (1 = best)")
        ax.set_xlim(0.5, len(order) + 0.5)
        ax.grid(alpha=0.3)
    axes[0][0].set_yticks(y, [method_label(styles, m) for m in order], fontsize=7)
    best = part[part["category"] == categories[0]].iloc[0]
    caption = (f"Mean rank of each method over the meshes of each category ({measure}, k = "
               f"{level:.0%} of n within the clip; each method in its best projection); bars "
               f"are 95 % bootstrap intervals over meshes. Overall best: "
               f"{method_label(styles, best['method'])} (mean rank {best['mean_rank']:.2f}, "
               f"median error ratio to {best['reference']} {best['median_ratio']:.3f}).")
    save(fig, png, pdf, caption, caption_out)
    return caption


CLIP = (1e-2, 1e2)
"""The cost figure's range of error ratios; a mesh's point beyond it is drawn at the edge."""


def pareto_front(points: pd.DataFrame, cost: str) -> pd.DataFrame:
    """Points no other point beats in both ``cost`` and ``ratio`` (sorted by cost)."""
    points = points.dropna(subset=[cost, "ratio"]).sort_values([cost, "ratio"])
    keep, best = [], float("inf")
    for index, row in points.iterrows():
        if row["ratio"] < best:
            keep.append(index)
            best = row["ratio"]
    return points.loc[keep]


def cost_figure(points: pd.DataFrame, measure: str, level: float, png: str | Path,
                pdf: str | Path, caption_out: str | Path, styles: Styles) -> str:
    """Error ratio to the reference vs CPU seconds and vs peak memory (max RSS, MB) of every
    (mesh, method) job (``points``: columns mesh, method, ratio, seconds, max_rss), small and
    faint; each method's medians large; the medians' Pareto front as a line."""
    plt.rcParams.update(STYLE)
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4.0), sharey=True)
    medians = points.groupby("method", sort=False)[["ratio", "seconds", "max_rss"]].median()
    medians = medians.reset_index()
    parts = []
    for ax, cost, label in zip(axes, ("seconds", "max_rss"),
                               ("CPU time of the job (s)", "peak memory of the job (MB)"),
                               strict=True):
        for method, group in points.groupby("method", sort=False):
            colour = method_colour(styles, method)
            ax.scatter(group[cost], group["ratio"].clip(*CLIP), s=8, alpha=0.25, color=colour)
            m = medians[medians["method"] == method]
            ax.scatter(m[cost], m["ratio"], s=60, color=colour, edgecolor="k", zorder=3,
                       label=method_label(styles, method))
        front = pareto_front(medians, cost)
        ax.plot(front[cost], front["ratio"], "k--", lw=0.8, zorder=2)
        parts.append(f"{cost}: " + ", ".join(front["method"]))
        if cost == "seconds":
            ax.set_xscale("log")
            ax.xaxis.set_major_formatter(mticker.ScalarFormatter())
            ax.xaxis.set_minor_formatter(mticker.NullFormatter())
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel(f"error / reference ({measure})")
    axes[1].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    caption = (f"Error relative to the reference against cost per (mesh, method) job ({measure}, "
               f"k = {level:.0%} of n; small points: one mesh, large: the method's medians; "
               "cost from the job's Snakemake benchmark file, which includes the mesh load, the "
               "α search or fit and every level's scoring; ratios beyond "
               f"{CLIP[0]:g}–{CLIP[1]:g} drawn at the edge). Pareto front of the medians: "
               + "; ".join(parts) + ".")
    save(fig, png, pdf, caption, caption_out)
    return caption


def gallery_figure(mesh: Mesh, panels: Sequence[Mapping[str, Any]], measure: str,
                   png: str | Path, pdf: str | Path, caption_out: str | Path, styles: Styles,
                   view: Mapping[str, Any] | None = None) -> str:
    """One mesh's per-vertex error maps |v − v̂| (on the original surface), one panel per
    ``panels`` entry ``{"method", "status", "reason", "k", "vertex_error" (n,) or None,
    "mse"}`` (``mse``: its error in ``measure`` at k); a skipped or failed method is a panel
    with its reason."""
    plt.rcParams.update(STYLE)
    drawn = [p for p in panels if p.get("vertex_error") is not None]
    low, high = log_scale([np.asarray(p["vertex_error"], float) for p in drawn]) if drawn \
        else (1e-3, 1.0)
    norm = mcolors.LogNorm(low, high, clip=True)
    cols = min(len(panels), 6)
    rows = (len(panels) + cols - 1) // cols
    fig = plt.figure(figsize=(2.2 * cols, 2.4 * rows))
    for i, p in enumerate(panels):
        title = method_label(styles, p["method"])
        if p.get("vertex_error") is None:
            ax = fig.add_subplot(rows, cols, i + 1)
            ax.set_axis_off()
            ax.text(0.5, 0.5, f"{p['status']}:\n{_wrap(p.get('reason') or '')}",
                    ha="center", va="center", fontsize=6, transform=ax.transAxes)
        else:
            ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
            draw_mesh(ax, mesh.vertices, mesh.faces,
                      np.clip(np.asarray(p["vertex_error"], float), low, high), norm, view)
            title += f"\n{p.get('mse', float('nan')):.3g}"
        ax.set_title(title, fontsize=7)
    k = next((p["k"] for p in drawn), None)
    caption = (f"{mesh.name} ({mesh.n_vertices} vertices): per-vertex error |v − v̂| of each "
               f"method's reconstruction with k = {k} (the largest level, the method's own "
               f"projection) on a logarithmic scale from {low:.2g} to {high:.2g} (mesh units), "
               f"shared by the panels; the number under a name is its {measure} error.")
    save(fig, png, pdf, caption, caption_out)
    return caption


def _wrap(text: str, width: int = 36) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width)[:6])
