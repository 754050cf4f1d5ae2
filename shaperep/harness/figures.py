"""The paper's figures, drawn from cached bases and tables only (matplotlib, Agg backend).

One function per kind of figure:

- :func:`reconstruction_figure`: panels of k-term reconstructions X̂ coloured by the per-vertex
  error |v − v̂| (one colour scale shared by all panels of a figure) and/or error-vs-α curves
  with α* (ours) and the paper's α* marked (Figs 1–7);
- :func:`mse_vs_k_figure`: error against k, one line per method (one per shape);
- :func:`gallop_figure`: poses reconstructed with one basis, two methods, per-pose error (Fig 8);
- :func:`sensitivity_figure`: ratio to the paper of every sweep setting, per choice and shape.

Every function writes PNG and PDF (deterministic metadata) and returns its caption, which states
the error values shown; the caption is also written as text beside the figure.
"""

from __future__ import annotations

import json
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib import colors as mcolors
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from shaperep.geometry.mesh import Mesh
from shaperep.io import atomic_path, write_text
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.projection import Projector

CMAP = "inferno_r"
LIGHT = np.array([0.4, 0.8, 0.45])
STYLE = {"font.size": 9, "axes.titlesize": 9, "figure.dpi": 100, "savefig.dpi": 150}
DEFAULT_VIEW = {"elev": 15.0, "azim": -60.0, "vertical_axis": "z"}


Styles = Mapping[str, Mapping[str, str]]
"""Method key → ``{"label": ..., "colour": ...}`` (from each method's declaration; see
:meth:`shaperep.harness.plan.WorkflowPlan.styles`)."""


def _label(styles: Styles, method: str) -> str:
    return styles.get(method, {}).get("label", method)


def _colour(styles: Styles, method: str) -> str:
    return styles.get(method, {}).get("colour", "k")


def draw_mesh(ax, vertices: np.ndarray, faces: np.ndarray, values: np.ndarray,
              norm: mcolors.Normalize, view: Mapping[str, Any] | None = None) -> None:
    """Shaded surface of (vertices (n, 3), faces (m, 3)) coloured by per-vertex ``values`` (n,)."""
    view = {**DEFAULT_VIEW, **(view or {})}
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    light = LIGHT / np.linalg.norm(LIGHT)
    shade = 0.45 + 0.55 * np.abs(normals @ _view_light(view, light))
    rgba = plt.get_cmap(CMAP)(norm(values[faces].mean(axis=1)))
    rgba[:, :3] *= shade[:, None]
    ax.add_collection3d(Poly3DCollection(tri, facecolors=rgba, edgecolors="none",
                                         linewidths=0))
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1), zoom=1.3)
    ax.view_init(elev=view["elev"], azim=view["azim"], vertical_axis=view["vertical_axis"])
    ax.set_axis_off()


def _view_light(view: Mapping[str, Any], light: np.ndarray) -> np.ndarray:
    """A light direction roughly from the camera, expressed in data coordinates."""
    elev, azim = np.radians(view["elev"]), np.radians(view["azim"])
    cam = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
    axis = view["vertical_axis"]
    if axis == "y":
        cam = cam[[1, 2, 0]]
    elif axis == "x":
        cam = cam[[2, 0, 1]]
    direction = cam + 0.3 * light
    return direction / np.linalg.norm(direction)


def save(fig, png: str | Path, pdf: str | Path, caption: str | None = None) -> None:
    """Write PNG and PDF (no creation date, so reruns are byte-stable); caption below."""
    if caption:
        width = max(60, int(fig.get_figwidth() * 16))
        fig.text(0.5, 0.0, textwrap.fill(caption, width), ha="center", va="top", fontsize=7)
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", bbox_inches="tight")
    with atomic_path(pdf) as tmp:
        fig.savefig(tmp, format="pdf", bbox_inches="tight", metadata={"CreationDate": None})
    plt.close(fig)


def _curve(ax, samples: pd.DataFrame, star: Mapping[str, Any], paper_alpha: float | None,
           method: str, styles: Styles) -> str:
    """One method's α curve on ``ax``: approximate (Rayleigh–Ritz) samples as a thin line,
    exact solves as markers, α* (ours) as a star and dashed line, the paper's α* dotted."""
    samples = samples.sort_values("alpha", kind="stable")
    colour = _colour(styles, method)
    label = _label(styles, method)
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


def error_scale(mesh: Mesh, bases: Sequence[tuple[str | Path, str]], k: int) -> float:
    """Upper end of the colour scale: the largest 99th percentile of |v − v̂| over the k-term
    reconstructions from ``bases`` ((path, projection) pairs), so that every figure of one
    mesh shares one scale."""
    top = 0.0
    for path, projection in bases:
        basis = Eigenbasis.load(path)
        r = Projector(mesh, basis, projection).reconstruct(min(k, basis.k))
        top = max(top, float(np.percentile(r.vertex_error, 99)))
    return top


def reconstruction_figure(mesh: Mesh, panels: Sequence[Mapping[str, Any]], k: int,
                          measure: str, view: Mapping[str, Any] | None, title: str,
                          png: str | Path, pdf: str | Path, caption_out: str | Path,
                          styles: Styles, vmax: float | None = None) -> str:
    """Panels: ``{"kind": "reconstruction", "method", "basis", "projection", "paper"}`` or
    ``{"kind": "curve", "curves": [{"method", "samples", "alpha", "paper_alpha"}, ...]}``
    (file paths; several curves share one axes). Approximate samples (stage ``approx``) are
    drawn as a thin line, exact solves as markers.

    ``vmax``: the colour scale's upper end (see :func:`error_scale`); default: the largest
    99th percentile of the errors shown."""
    plt.rcParams.update(STYLE)
    recon = []
    for p in panels:
        if p["kind"] == "reconstruction":
            basis = Eigenbasis.load(p["basis"])
            kk = min(k, basis.k)
            r = Projector(mesh, basis, p["projection"]).reconstruct(kk)
            recon.append((p, r, r.measure(measure, mesh), basis))
    if vmax is None:
        vmax = max((float(np.percentile(r.vertex_error, 99)) for _, r, _, _ in recon),
                   default=1.0)
    norm = mcolors.Normalize(0.0, vmax)
    fig = plt.figure(figsize=(3.2 * len(panels) + 0.6, 3.6))
    parts, recon_iter = [], iter(recon)
    for i, p in enumerate(panels, start=1):
        if p["kind"] == "reconstruction":
            p, r, value, basis = next(recon_iter)
            ax = fig.add_subplot(1, len(panels), i, projection="3d")
            draw_mesh(ax, r.reconstructed, mesh.faces, r.vertex_error, norm, view)
            alpha = basis.info.get("params", {}).get("alpha")
            a_text = "" if alpha is None else f", α = {alpha:.3f}"
            ax.set_title(f"{_label(styles, p['method'])}{a_text}\n{measure} = {value:.4g}", pad=-4)
            text = f"{_label(styles, p['method'])}{a_text} ({p['projection']} projection): " \
                   f"{measure} = {value:.4g}"
            if p.get("paper") is not None:
                text += f" (paper {p['paper']:g})"
            parts.append(text)
        else:
            ax = fig.add_subplot(1, len(panels), i)
            curves = p.get("curves") or [p]
            for c in curves:
                samples = pd.read_csv(c["samples"])
                star = json.loads(Path(c["alpha"]).read_text())
                parts.append(_curve(ax, samples, star, c.get("paper_alpha"), c["method"], styles))
            ax.legend(fontsize=6 if len(curves) > 1 else 7)
            ax.set_box_aspect(0.9)
            names = " and ".join(_label(styles, c["method"]) for c in curves)
            ax.set_title(textwrap.fill(f"{names}: error vs α", 40))
    fig.subplots_adjust(wspace=0.45)
    if recon:
        sm = plt.cm.ScalarMappable(norm=norm, cmap=CMAP)
        cbar = fig.colorbar(sm, ax=fig.axes, shrink=0.6, pad=0.02, location="right")
        cbar.set_label("per-vertex error |v − v̂| (mesh units)")
    fig.suptitle(f"{title} (k = {k})")
    caption = f"{title}, {mesh.name} ({mesh.n_vertices} V), k = {k}. " + "; ".join(parts) + "."
    save(fig, png, pdf, caption)
    write_text(caption_out, caption + "\n")
    return caption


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
        ax.plot(rows["k"], rows["mse"], "o-", ms=3, color=_colour(styles, method),
                label=_label(styles, method))
        last = rows.iloc[-1]
        parts.append(f"{_label(styles, method)} {measure} = {last['mse']:.4g} at "
                     f"k = {int(last['k'])}")
    ax.set_xlabel("k (basis size)")
    ax.set_ylabel(f"reconstruction error ({measure})")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title(f"{mesh}: error vs k")
    caption = f"Error vs k for {mesh}. " + "; ".join(parts) + "."
    save(fig, png, pdf, caption)
    write_text(caption_out, caption + "\n")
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
    recon = {(m, name): Projector(mesh, b, proj).reconstruct(min(k, b.k))
             for m, (b, proj) in loaded.items() for name, mesh in pose_meshes.items()}
    vmax = max(float(np.percentile(r.vertex_error, 99)) for r in recon.values())
    norm = mcolors.Normalize(0.0, vmax)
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
                ax.text2D(-0.05, 0.5, _label(styles, m), rotation=90, transform=ax.transAxes,
                          ha="right", va="center", fontsize=10)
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
                color=_colour(styles, m), label=_label(styles, m))
        mean = float(avg["mse"].iloc[0])
        ax.axhline(mean, color=_colour(styles, m), ls=":", lw=1)
        parts.append(f"{_label(styles, m)} average {measure} = {mean:.4g} "
                     f"(range {rows['mse'].min():.4g}–{rows['mse'].max():.4g})")
    ax.set_xlabel("gallop pose")
    ax.set_ylabel(f"error ({measure})")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.suptitle(f"Gallop poses reconstructed with one basis from {reference} (k = {k})")
    caption = (f"Gallop, {len(poses['pose'].unique()) - 1} poses, one basis per method from "
               f"{reference}, k = {k}. " + "; ".join(parts) + ".")
    save(fig, png, pdf, caption)
    write_text(caption_out, caption + "\n")
    return caption


def sensitivity_figure(table: pd.DataFrame, png: str | Path, pdf: str | Path,
                       caption_out: str | Path) -> str:
    """One panel per choice: ratio value / paper of every quantity (x, colour: shape) under
    every setting (marker; the paper's setting filled, others open); 1 = the paper's number.
    Quantities without a paper number are drawn relative to the paper's setting."""
    plt.rcParams.update(STYLE)
    table = table.copy()
    # quantities without a paper number (e.g. the demo): relative to the paper's setting
    base = table[table["paper_setting"].astype(bool)].set_index(
        ["shape", "quantity", "choice"])["value"]
    keys = list(zip(table["shape"], table["quantity"], table["choice"], strict=True))
    relative = table["value"] / [base.get(key, float("nan")) for key in keys]
    table["ratio"] = table["ratio"].where(table["ratio"].notna(), relative)
    table = table[table["ratio"].notna()]
    choices = list(dict.fromkeys(table["choice"]))
    shapes = list(dict.fromkeys(table["shape"]))
    colours = dict(zip(shapes, plt.get_cmap("tab10").colors, strict=False))
    n_cols = min(4, len(choices))
    n_rows = -(-len(choices) // n_cols)
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.6 * n_cols, 3.4 * n_rows),
                             squeeze=False)
    parts = []
    markers = ["o", "s", "^", "D", "v", "P"]
    for ax, choice in zip(axes.flat, choices, strict=False):
        rows = table[table["choice"] == choice]
        settings = list(dict.fromkeys(rows["setting"]))
        quantities = list(dict.fromkeys(zip(rows["shape"], rows["quantity"], strict=True)))
        for x, (shape, quantity) in enumerate(quantities):
            q = rows[(rows["shape"] == shape) & (rows["quantity"] == quantity)]
            ax.plot([x, x], [q["ratio"].min(), q["ratio"].max()], "-", lw=1.5,
                    color=colours[shape], alpha=0.4)
            for _, r in q.iterrows():
                i = settings.index(r["setting"])
                ax.plot([x], [r["ratio"]], markers[i % len(markers)], ms=5,
                        color=colours[shape], mfc=colours[shape] if i == 0 else "white")
        labels = [f"{shape} {quantity}" for shape, quantity in quantities]
        ax.set_xticks(range(len(quantities)), labels, rotation=60, ha="right", fontsize=6)
        ax.set_xlim(-0.6, len(quantities) - 0.4)
        ax.axhline(1.0, color="k", lw=0.8, ls=":")
        ax.set_title(choice)
        ax.set_ylabel("ours / paper" if rows["paper"].notna().all()
                      else "ours / paper (or / paper's setting)")
        ax.grid(alpha=0.3, axis="y")
        if rows["ratio"].max() / max(rows["ratio"].min(), 1e-300) > 20:
            ax.set_yscale("log")
        ax.legend(handles=[plt.Line2D([], [], marker=markers[i % len(markers)], ls="",
                                      color="k", mfc="k" if i == 0 else "white",
                                      label=f"{setting}{' (paper)' if i == 0 else ''}")
                           for i, setting in enumerate(settings)], fontsize=6)
        spread = rows.groupby(["shape", "quantity"], sort=False)["ratio"]
        worst = (spread.max() / spread.min()).max()
        parts.append(f"{choice} ({' / '.join(settings)}): a quantity moves by up to "
                     f"×{worst:.3g}")
    for ax in list(axes.flat)[len(choices):]:
        ax.set_axis_off()
    handles = [plt.Line2D([], [], marker="o", ls="", color=c, label=s)
               for s, c in colours.items()]
    fig.legend(handles=handles, loc="upper right", fontsize=7, ncol=len(handles))
    fig.suptitle("Sensitivity: one choice at a time from the paper's setting", x=0.3)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    caption = ("Ratio of our number to the paper's for every sweep setting (one choice changed "
               "at a time from the paper's setting; filled markers: the paper's setting). "
               + "; ".join(parts) + ".")
    save(fig, png, pdf, caption)
    write_text(caption_out, caption + "\n")
    return caption
