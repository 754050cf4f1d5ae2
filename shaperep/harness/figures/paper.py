"""The paper's figures: reconstructions coloured by the per-vertex error and error-vs-α
curves (Figs 1–7), and the gallop poses reconstructed with one basis (Fig 8)."""

from __future__ import annotations

import json
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib import colors as mcolors

from shaperep.geometry.mesh import Mesh
from shaperep.harness.figures.common import (
    CMAP,
    STYLE,
    Styles,
    draw_mesh,
    method_colour,
    method_label,
    plt,
    save,
)
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.projection import Projector


def _curve(ax, samples: pd.DataFrame, star: Mapping[str, Any], paper_alpha: float | None,
           method: str, styles: Styles) -> str:
    """One method's α curve on ``ax``: approximate (Rayleigh–Ritz) samples as a thin line,
    exact solves as markers, α* (ours) as a star and dashed line, the paper's α* dotted."""
    samples = samples.sort_values("alpha", kind="stable")
    colour = method_colour(styles, method)
    label = method_label(styles, method)
    stage = samples["stage"] if "stage" in samples else pd.Series("grid", index=samples.index)
    exact, approx = samples[stage != "approx"], samples[stage == "approx"]
    if len(approx):
        # the curve: approximate samples and exact ones together, in α order
        ax.plot(samples["alpha"], samples["mse"], "-", lw=0.8, color=colour, alpha=0.8)
        ax.plot(exact["alpha"], exact["mse"], "o", ms=4, color=colour, label=label)
    else:
        ax.plot(exact["alpha"], exact["mse"], "o-", ms=3, color=colour, label=label)
    ax.axvline(star["alpha"], color=colour, ls="--", lw=1)
    ax.plot([star["alpha"]], [star["mse"]], "*", ms=12, color=colour, mec="k", mew=0.4,
            label=f"α* = {star['alpha']:.3f} (ours)")
    if paper_alpha is not None:
        ax.axvline(paper_alpha, color=colour, ls=":", lw=1.5,
                   label=f"α* = {paper_alpha:g} (paper)")
    ax.set_xlabel("α")
    ax.set_ylabel(f"error ({star['measure']}, k = {star['k']})")
    ax.set_xlim(0, 1)
    ax.grid(alpha=0.3)
    text = (f"{label}: α* = {star['alpha']:.3f} with {star['measure']} = "
            f"{star['mse']:.4g} ({len(exact)} exact solves")
    text += f", {len(approx)} approximate samples)" if len(approx) else ")"
    if paper_alpha is not None:
        text += f"; the paper's α* = {paper_alpha:g}"
    return text


DECADES = 3  # the logarithmic colour scale spans at most this many decades


def log_scale(errors: Sequence[np.ndarray]) -> tuple[float, float]:
    """(low, high) of a logarithmic colour scale for per-vertex errors: high the largest
    99th percentile, low the smallest 5th percentile (at least high / 10^DECADES). A linear
    scale would let the worst method (often the graph Laplacian) wash out the differences
    between the good ones; on a log scale every panel keeps its detail and stays comparable."""
    high = max(float(np.percentile(e, 99)) for e in errors)
    low = min(float(np.percentile(e, 5)) for e in errors)
    return max(low, high / 10**DECADES, np.finfo(float).tiny), max(high, np.finfo(float).tiny)


def error_scale(mesh: Mesh, bases: Sequence[tuple[str | Path, str]], k: int,
                ) -> tuple[float, float]:
    """The shared colour scale (:func:`log_scale`) of the k-term reconstructions from
    ``bases`` ((path, projection) pairs), so that every figure of one mesh uses one scale."""
    errors = [Projector(mesh, Eigenbasis.load(path), projection).reconstruct(k).vertex_error
              for path, projection in bases]
    return log_scale(errors)


def scale_text(low: float, high: float) -> str:
    return (f"Colour: per-vertex error |v − v̂| on a logarithmic scale from {low:.2g} to "
            f"{high:.2g} (mesh units), shared by every figure of this mesh")


def _partition_panel(ax, mesh: Mesh, labels: np.ndarray, view: Mapping[str, Any] | None) -> None:
    """The parts of a fragment basis on the original shape, one categorical colour each."""
    from matplotlib.colors import BoundaryNorm, ListedColormap

    colours = ListedColormap(plt.cm.tab20.colors[: max(1, int(labels.max()) + 1)])
    norm = BoundaryNorm(np.arange(-0.5, labels.max() + 1.0), colours.N)
    draw_mesh(ax, mesh.vertices, mesh.faces, labels.astype(float), norm, view, cmap=colours,
              categorical=True)
    ax.set_title(f"partition ({int(labels.max()) + 1} parts)", pad=-4)


def reconstruction_figure(mesh: Mesh, panels: Sequence[Mapping[str, Any]], k: int,
                          measure: str, view: Mapping[str, Any] | None, title: str,
                          png: str | Path, pdf: str | Path, caption_out: str | Path,
                          styles: Styles, scale: tuple[float, float] | None = None) -> str:
    """Panels: ``{"kind": "reconstruction", "method", "basis", "projection", "paper"}`` or
    ``{"kind": "curve", "curves": [{"method", "samples", "alpha", "paper_alpha"}, ...]}``
    (file paths; several curves share one axes). Approximate samples (stage ``approx``) are
    drawn as a thin line, exact solves as markers.

    ``scale``: the (low, high) of the logarithmic colour scale (:func:`error_scale`);
    default: :func:`log_scale` of the errors shown."""
    plt.rcParams.update(STYLE)
    recon = []
    for p in panels:
        if p["kind"] == "reconstruction":
            basis = Eigenbasis.load(p["basis"])
            r = Projector(mesh, basis, p["projection"]).reconstruct(k)
            recon.append((p, r, r.measure(measure, mesh), basis))
    if scale is None and recon:
        scale = log_scale([r.vertex_error for _, r, _, _ in recon])
    norm = mcolors.LogNorm(*scale, clip=True) if recon else None
    labelled = {id(p): b.info["fit"]["labels"] for p, _, _, b in recon
                if "labels" in b.info.get("fit", {})}  # fragment bases: their partition too
    columns = len(panels) + len(labelled)
    fig = plt.figure(figsize=(3.2 * columns + 0.6, 3.6))
    parts, recon_iter, i = [], iter(recon), 0
    for p in panels:
        i += 1
        if p["kind"] == "reconstruction":
            p, r, value, basis = next(recon_iter)
            if id(p) in labelled:
                _partition_panel(fig.add_subplot(1, columns, i, projection="3d"), mesh,
                                 np.asarray(labelled[id(p)]), view)
                parts.append(f"{len(set(labelled[id(p)]))} parts of "
                             f"{method_label(styles, p['method'])} (colours)")
                i += 1
            ax = fig.add_subplot(1, columns, i, projection="3d")
            draw_mesh(ax, r.reconstructed, mesh.faces, r.vertex_error, norm, view)
            alpha = basis.info.get("params", {}).get("alpha")
            a_text = "" if alpha is None else f", α = {alpha:.3f}"
            name = method_label(styles, p["method"])
            ax.set_title(f"{name}{a_text}\n{measure} = {value:.4g}", pad=-4)
            text = f"{name}{a_text} ({p['projection']} projection): {measure} = {value:.4g}"
            if p.get("paper") is not None:
                text += f" (paper {p['paper']:g})"
            parts.append(text)
        else:
            ax = fig.add_subplot(1, columns, i)
            curves = p.get("curves") or [p]
            for c in curves:
                samples = pd.read_csv(c["samples"])
                star = json.loads(Path(c["alpha"]).read_text())
                parts.append(_curve(ax, samples, star, c.get("paper_alpha"), c["method"], styles))
            ax.legend(fontsize=6 if len(curves) > 1 else 7)
            ax.set_box_aspect(0.9)
            names = " and ".join(method_label(styles, c["method"]) for c in curves)
            ax.set_title(textwrap.fill(f"{names}: error vs α", 40))
    fig.subplots_adjust(wspace=0.45)
    if recon:
        sm = plt.cm.ScalarMappable(norm=norm, cmap=CMAP)
        cbar = fig.colorbar(sm, ax=fig.axes, shrink=0.6, pad=0.02, location="right")
        cbar.set_label("per-vertex error |v − v̂| (mesh units)")
    fig.suptitle(f"{title} (k = {k})")
    caption = f"{title}, {mesh.name} ({mesh.n_vertices} V), k = {k}. " + "; ".join(parts) + "."
    if recon:
        caption += " " + scale_text(*scale) + "."
    save(fig, png, pdf, caption, caption_out)
    return caption


def gallop_figure(poses: pd.DataFrame, reference: str, pose_meshes: Mapping[str, Mesh],
                  bases: Mapping[str, tuple[str, str]], k: int, measure: str,
                  view: Mapping[str, Any] | None, png: str | Path, pdf: str | Path,
                  caption_out: str | Path, styles: Styles) -> str:
    """Top rows: the shown poses reconstructed per method; bottom: per-pose error per method.

    ``bases``: method → (basis path, projection); ``pose_meshes``: the poses to draw.
    """
    plt.rcParams.update(STYLE)
    loaded = {m: (Eigenbasis.load(path), proj) for m, (path, proj) in bases.items()}
    recon = {(m, name): Projector(mesh, b, proj).reconstruct(k)
             for m, (b, proj) in loaded.items() for name, mesh in pose_meshes.items()}
    scale = log_scale([r.vertex_error for r in recon.values()])
    norm = mcolors.LogNorm(*scale, clip=True)
    n_rows, n_cols = len(loaded) + 1, len(pose_meshes)
    fig = plt.figure(figsize=(2.6 * n_cols + 0.6, 2.6 * n_rows + 0.5))
    grid = fig.add_gridspec(n_rows, n_cols)
    for row, m in enumerate(loaded):
        for col, (name, mesh) in enumerate(pose_meshes.items()):
            ax = fig.add_subplot(grid[row, col], projection="3d")
            r = recon[(m, name)]
            draw_mesh(ax, r.reconstructed, mesh.faces, r.vertex_error, norm, view)
            ax.set_title(f"{name}\n{measure} = {r.measure(measure, mesh):.3g}", pad=-4)
            if col == 0:
                ax.text2D(-0.05, 0.5, method_label(styles, m), rotation=90,
                          transform=ax.transAxes, ha="right", va="center", fontsize=10)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=CMAP)
    cbar = fig.colorbar(sm, ax=fig.axes, shrink=0.5, pad=0.02)
    cbar.set_label("per-vertex error |v − v̂| (mesh units)")
    ax = fig.add_subplot(grid[n_rows - 1, :])
    parts = []
    for m, (_, proj) in loaded.items():
        rows = poses[(poses["method"] == m) & (poses["measure"] == measure)
                     & (poses["projection"] == proj) & (poses["pose"] != "average")]
        avg = poses[(poses["method"] == m) & (poses["measure"] == measure)
                    & (poses["projection"] == proj) & (poses["pose"] == "average")]
        ax.plot(range(1, len(rows) + 1), rows["mse"], "o-", ms=3,
                color=method_colour(styles, m), label=method_label(styles, m))
        mean = float(avg["mse"].iloc[0])
        ax.axhline(mean, color=method_colour(styles, m), ls=":", lw=1)
        parts.append(f"{method_label(styles, m)} average {measure} = {mean:.4g} "
                     f"(range {rows['mse'].min():.4g}–{rows['mse'].max():.4g})")
    ax.set_xlabel("gallop pose")
    ax.set_ylabel(f"error ({measure})")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.suptitle(f"Gallop poses reconstructed with one basis from {reference} (k = {k})")
    caption = (f"Gallop, {len(poses['pose'].unique()) - 1} poses, one basis per method from "
               f"{reference}, k = {k}. " + "; ".join(parts) + ". "
               + scale_text(*scale).replace("every figure of this mesh", "every pose") + ".")
    save(fig, png, pdf, caption, caption_out)
    return caption
