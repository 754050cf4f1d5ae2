"""What every figure shares: style, colour map, method labels and colours, the shaded mesh
drawing and the saver (PNG and PDF with deterministic metadata, the caption written below the
figure and beside it as text).
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib import colors as mcolors
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from shaperep.io import atomic_path, write_text

CMAP = "inferno_r"
LIGHT = np.array([0.4, 0.8, 0.45])
STYLE = {"font.size": 9, "axes.titlesize": 9, "figure.dpi": 100, "savefig.dpi": 150}
DEFAULT_VIEW = {"elev": 15.0, "azim": -60.0, "vertical_axis": "z"}


Styles = Mapping[str, Mapping[str, str]]
"""Method key → ``{"label": ..., "colour": ...}`` (from each method's declaration; see
:meth:`shaperep.harness.plan.WorkflowPlan.styles`)."""


def method_label(styles: Styles, method: str) -> str:
    return styles.get(method, {}).get("label", method)


def method_colour(styles: Styles, method: str) -> str:
    return styles.get(method, {}).get("colour", "k")


def draw_mesh(ax, vertices: np.ndarray, faces: np.ndarray, values: np.ndarray,
              norm: mcolors.Normalize, view: Mapping[str, Any] | None = None,
              cmap: Any = None, categorical: bool = False) -> None:
    """Shaded surface of (vertices (n, 3), faces (m, 3)) coloured by per-vertex ``values`` (n,)
    (a face: the mean of its corners, or its first corner's value when ``categorical``)."""
    view = {**DEFAULT_VIEW, **(view or {})}
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    light = LIGHT / np.linalg.norm(LIGHT)
    shade = 0.45 + 0.55 * np.abs(normals @ _view_light(view, light))
    face_values = values[faces[:, 0]] if categorical else values[faces].mean(axis=1)
    rgba = plt.get_cmap(cmap or CMAP)(norm(face_values))
    rgba[:, :3] *= shade[:, None]
    # rasterized: in the PDF the surface is one image at the saver's dpi instead of m vector
    # polygons (tens of thousands: most of a figure's time and size); axes, text and curves
    # stay vector. The PNG is the same either way.
    ax.add_collection3d(Poly3DCollection(tri, facecolors=rgba, edgecolors="none",
                                         linewidths=0, rasterized=True))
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


def save(fig, png: str | Path, pdf: str | Path, caption: str | None = None,
         caption_out: str | Path | None = None) -> None:
    """Write PNG and PDF (no creation date, so reruns are byte-stable); caption below, and
    also as a text file ``caption_out`` (one line) when given."""
    if caption:
        # below everything the axes drew (rotated tick labels included)
        renderer = fig.canvas.get_renderer()
        bottom = min([0.0, *(ax.get_tightbbox(renderer).y0 / fig.bbox.height
                            for ax in fig.axes)])
        width = max(60, int(fig.get_figwidth() * 16))
        fig.text(0.5, bottom - 0.02, textwrap.fill(caption, width), ha="center", va="top",
                 fontsize=7)
    # the tight box once, for both files: `bbox_inches="tight"` draws the figure once more per
    # file just to measure it, and a draw is the mesh panels' 3-D projection of every face
    # (most of a gallery's time): 3 draws instead of 4
    # (measured at the PNG's dpi, as savefig would: text extents depend on it)
    screen_dpi = fig.get_dpi()
    fig.set_dpi(plt.rcParams["savefig.dpi"])
    fig.draw_without_rendering()
    box = fig.get_tightbbox(fig.canvas.get_renderer()).padded(plt.rcParams["savefig.pad_inches"])
    fig.set_dpi(screen_dpi)
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", bbox_inches=box)
    with atomic_path(pdf) as tmp:
        fig.savefig(tmp, format="pdf", bbox_inches=box, metadata={"CreationDate": None})
    plt.close(fig)
    if caption_out is not None:
        write_text(caption_out, (caption or "") + "\n")
