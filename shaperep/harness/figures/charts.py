"""Charts of the score tables (the harness's own views; no mesh is drawn): error vs k, score
bars, rate–distortion, invariance, leaderboard."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.ticker import NullFormatter

from shaperep.harness.collections import last_scores
from shaperep.harness.figures.common import (
    STYLE,
    Styles,
    method_colour,
    method_label,
    plt,
    save,
)


def mse_vs_k_figure(table: pd.DataFrame, mesh: str, measure: str,
                    projections: Mapping[str, str], png: str | Path, pdf: str | Path,
                    caption_out: str | Path, styles: Styles) -> str:
    """Error vs k for one shape, one line per method (``projections``: method → projection)."""
    plt.rcParams.update(STYLE)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    parts = []
    for method, projection in projections.items():
        rows = table[(table["mesh"] == mesh) & (table["method"] == method)
                     & (table["measure"] == measure) & (table["projection"] == projection)]
        rows = rows.sort_values("k")
        if rows.empty:
            continue
        ax.plot(rows["k"], rows["mse"], "o-", ms=3, color=method_colour(styles, method),
                label=method_label(styles, method))
        last = rows.iloc[-1]
        parts.append(f"{method_label(styles, method)} {measure} = {last['mse']:.4g} at "
                     f"k = {int(last['k'])}")
    ax.set_xlabel("k (basis size)")
    ax.set_ylabel(f"reconstruction error ({measure})")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title(f"{mesh}: error vs k")
    caption = f"Error vs k for {mesh}. " + "; ".join(parts) + "."
    save(fig, png, pdf, caption, caption_out)
    return caption


def pareto(points: pd.DataFrame) -> pd.DataFrame:
    """The operational rate–distortion curve: the points no other point beats in both rate and
    error (sorted by rate)."""
    points = points.sort_values(["bits_per_vertex", "mse"])
    keep, best = [], float("inf")
    for index, row in points.iterrows():
        if row["mse"] < best:
            keep.append(index)
            best = row["mse"]
    return points.loc[keep]


def rate_distortion_figure(table: pd.DataFrame, mesh: str, measure: str,
                           highlight: Sequence[str], png: str | Path, pdf: str | Path,
                           caption_out: str | Path, styles: Styles) -> str:
    """Error vs bits per vertex for one shape: per method the lower envelope over every (k,
    bits per coefficient) point; ``highlight`` (the paper's metrics) drawn bold. A codec's
    rows (projection ``codec``: Draco) are drawn black with squares at their full rate
    (connectivity included) and dotted at their geometry-only rate (less the connectivity
    estimate), the rate to set beside a spectral code whose decoder is given the faces."""
    plt.rcParams.update(STYLE)
    fig, ax = plt.subplots(figsize=(5.4, 3.8))
    rows = table[(table["mesh"] == mesh) & (table["measure"] == measure)]
    is_codec = (rows["projection"] == "codec") if "projection" in rows else False
    parts = []
    for method in dict.fromkeys(rows.loc[~is_codec, "method"]):
        front = pareto(rows[(rows["method"] == method) & ~is_codec])
        bold = method in highlight
        ax.plot(front["bits_per_vertex"], front["mse"], "-" if bold else "--",
                lw=2.0 if bold else 1.0, marker="o", ms=2.5, color=method_colour(styles, method),
                label=method_label(styles, method))
        at = front[front["bits_per_vertex"] <= 2.0]
        if len(at):
            parts.append(f"{method_label(styles, method)} {measure} = {at['mse'].iloc[-1]:.3g} "
                         f"at {at['bits_per_vertex'].iloc[-1]:.2f} bits/vertex")
    codec_parts = []
    for codec in dict.fromkeys(rows.loc[is_codec, "method"]):
        points = rows[(rows["method"] == codec) & is_codec].sort_values("bits")
        name = method_label(styles, codec).replace("draco", "Draco")
        geometry = points["bits_per_vertex"] - points["connectivity_bits"] / _n_vertices(points)
        ax.plot(points["bits_per_vertex"], points["mse"], "-", lw=1.5, marker="s", ms=3,
                color="k", label=f"{name} (connectivity included)")
        ax.plot(geometry, points["mse"], ":", lw=1.2, marker="s", ms=2.5, mfc="none",
                color="k", label=f"{name}, geometry only")
        lo, hi = points.iloc[0], points.iloc[-1]
        codec_parts.append(f"{name} at {int(lo['bits'])}–{int(hi['bits'])} bits per coordinate: "
                           f"{lo['bits_per_vertex']:.1f}–{hi['bits_per_vertex']:.1f} "
                           f"bits/vertex, {measure} {lo['mse']:.3g}–{hi['mse']:.3g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("bits per vertex (entropy-coded coefficients + side information)")
    ax.set_ylabel(f"reconstruction error ({measure})")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6)
    ax.set_title(f"{mesh}: rate–distortion")
    caption = (f"Rate–distortion for {mesh}: each method's best error at each rate over k and "
               f"the bits per coefficient (paper's metrics bold). At ≤ 2 bits/vertex: "
               + ("; ".join(parts) or "no method") + ".")
    if codec_parts:
        caption += " " + "; ".join(codec_parts) + "."
    if "decoder_needs" in rows:
        from_faces = sorted(set(rows.loc[rows["decoder_needs"] == "connectivity", "method"]))
        caption += (" A decoder rebuilds the basis from the connectivity alone only for: "
                    + (", ".join(method_label(styles, m) for m in from_faces) or "none")
                    + "; every other spectral code needs the basis itself.")
    save(fig, png, pdf, caption, caption_out)
    return caption


def _n_vertices(points: pd.DataFrame) -> pd.Series:
    """Vertices of a codec's rows: its encoded bits over its bits per vertex."""
    return points["entropy_bits"] / points["bits_per_vertex"]


def invariance_figure(table: pd.DataFrame, png: str | Path, pdf: str | Path,
                      caption_out: str | Path, styles: Styles) -> str:
    """One heat map per mesh: log10 of the spectrum change per (method, transformation);
    a ✓ marks a declared invariance."""
    plt.rcParams.update(STYLE)
    meshes = list(dict.fromkeys(table["mesh"]))
    transforms = list(dict.fromkeys(table["transform"]))
    fig, axes = plt.subplots(1, len(meshes), figsize=(2.2 + 1.0 * len(transforms) * len(meshes),
                                                      0.9 + 0.32 * table["method"].nunique()),
                             squeeze=False)
    parts, image = [], None
    for ax, mesh in zip(axes[0], meshes, strict=True):
        rows = table[table["mesh"] == mesh]
        methods = list(dict.fromkeys(rows["method"]))
        # every mesh on the same columns; a transformation a mesh lacks (the isometry needs a
        # pose) is a blank cell
        grid = rows.pivot(index="method", columns="transform",
                          values="spectrum_change").reindex(index=methods, columns=transforms)
        declared = rows.pivot(index="method", columns="transform",
                              values="declared").reindex(index=methods, columns=transforms)
        image = ax.imshow(np.log10(np.maximum(grid.to_numpy(float), 1e-16)), cmap="viridis",
                          vmin=-16, vmax=0, aspect="auto")
        for i, j in np.ndindex(grid.shape):
            value = grid.iloc[i, j]
            if not np.isfinite(value):
                ax.text(j, i, "–", ha="center", va="center", fontsize=5.5)
                continue
            mark = " ✓" if bool(declared.iloc[i, j]) else ""
            ax.text(j, i, f"{value:.0e}{mark}", ha="center", va="center",
                    fontsize=5.5, color="w" if value < 1e-6 else "k")
        ax.set_xticks(range(len(transforms)), transforms, rotation=30, ha="right")
        ax.set_yticks(range(len(methods)), [method_label(styles, m) for m in methods]
                      if ax is axes[0][0] else [])
        ax.set_title(mesh)
        worst = rows[rows["declared"].astype(bool) & (rows["transform"] != "isometry")]
        if len(worst):
            parts.append(f"{mesh}: largest change where declared invariant (isometry aside) "
                         f"{worst['spectrum_change'].max():.1e}")
    fig.colorbar(image, ax=list(axes[0]), shrink=0.8, label="log10 max |λ'/λ − 1|")
    caption = ("Invariance: relative change of the first k eigenvalues under each "
               "transformation (✓: the method declares the invariance; isometry = another pose, "
               "only near-isometric). " + "; ".join(parts) + ".")
    save(fig, png, pdf, caption, caption_out)
    return caption


def leaderboard_figure(scores: pd.DataFrame, board: pd.DataFrame, collection: str,
                       png: str | Path, pdf: str | Path, caption_out: str | Path,
                       styles: Styles) -> str:
    """Box plot of each method's error relative to the reference over the collection's meshes,
    methods in leaderboard order."""
    plt.rcParams.update(STYLE)
    board = board[board["collection"] == collection]
    reference = board["reference"].iloc[0]
    _, table, _ = last_scores(scores)  # exact (round-off) scores are NaN: not drawn
    ratio = table.div(table[reference], axis=0)
    methods = list(board["method"])
    fig, ax = plt.subplots(figsize=(1.0 + 0.8 * len(methods), 3.6))
    parts = ax.boxplot([ratio[m].dropna().to_numpy() for m in methods], patch_artist=True,
                       widths=0.6)
    for patch, method in zip(parts["boxes"], methods, strict=True):
        patch.set_facecolor(method_colour(styles, method))
        patch.set_alpha(0.6)
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.set_yscale("log")
    ax.set_xticks(range(1, len(methods) + 1), [method_label(styles, m) for m in methods],
                  rotation=35, ha="right")
    ax.set_ylabel(f"error / {method_label(styles, reference)}")
    ax.set_title(f"{collection}: {len(table)} meshes")
    ax.grid(alpha=0.3, axis="y", which="both")
    best = board.iloc[0]
    caption = (f"Leaderboard of {collection} ({len(table)} meshes, {best['measure']}): error "
               f"relative to {reference} per mesh. Best mean rank: "
               f"{method_label(styles, best['method'])} (median ratio "
               f"{best['median_ratio']:.3f}, {best['wins']} wins).")
    save(fig, png, pdf, caption, caption_out)
    return caption


def score_bars_figure(scores: pd.DataFrame, mesh: str, measure: str,
                      projections: Mapping[str, str], paper: Mapping[str, float],
                      png: str | Path, pdf: str | Path, caption_out: str | Path,
                      styles: Styles) -> str:
    """Every method's error at the mesh's k (its own projection), the paper's printed numbers
    marked where it has them (``paper``: method → number, in the same measure)."""
    plt.rcParams.update(STYLE)
    rows = scores[(scores["mesh"] == mesh) & (scores["measure"] == measure)]
    values = {m: float(rows[(rows["method"] == m) & (rows["projection"] == p)]["mse"].iloc[0])
              for m, p in projections.items()
              if len(rows[(rows["method"] == m) & (rows["projection"] == p)])}
    order = sorted(values, key=values.get)
    fig, ax = plt.subplots(figsize=(1.2 + 0.7 * len(order), 3.6))
    ax.bar(range(len(order)), [values[m] for m in order],
           color=[method_colour(styles, m) for m in order])
    for i, m in enumerate(order):
        if m in paper:
            ax.plot([i - 0.4, i + 0.4], [paper[m]] * 2, "k-", lw=2)
    ax.set_xticks(range(len(order)), [method_label(styles, m) for m in order], rotation=35,
                  ha="right")
    ax.set_ylabel(f"error at k ({measure})")
    ax.set_title(f"{mesh}: every method at k" + (" (black: the paper's number)" if paper else ""))
    ax.grid(alpha=0.3, axis="y")
    caption = (f"{mesh}: error at k of every method, best first: "
               + "; ".join(f"{method_label(styles, m)} {values[m]:.4g}"
                           + (f" (paper {paper[m]:g})" if m in paper else "") for m in order)
               + ".")
    save(fig, png, pdf, caption, caption_out)
    return caption
