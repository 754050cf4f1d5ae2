"""Test shapes with known geometry, built in code."""

from __future__ import annotations

import numpy as np

from shaperep.geometry.mesh import Mesh


def grid_mesh(n: int = 21, half: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """An n×n vertex grid over [−half, half]², with a column of vertices on x = 0 (n odd)."""
    t = np.linspace(-half, half, n)
    x, y = np.meshgrid(t, t)
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    idx = np.arange(n * n).reshape(n, n)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    return v, np.vstack([np.column_stack([a, b, d]), np.column_stack([a, d, c])])


def folded_pair(angle: float = 1.1) -> tuple[Mesh, Mesh]:
    """A bumpy sheet and the same sheet folded along the line x = 0: an exact isometry.

    Bumps sit away from a flat band |x| ≤ 0.25 around the crease; the half x > 0 is rotated
    rigidly about the y axis by ``angle``. Every triangle lies on one side of the crease and
    moves rigidly (its crease vertices have z = 0 and stay put), so every edge length — hence
    every intrinsic quantity — is unchanged, while the embedding changes.
    """
    v, f = grid_mesh()
    x, y = v[:, 0], v[:, 1]
    centres = [(-0.6, -0.5, 0.25), (-0.55, 0.45, -0.2), (0.6, 0.1, 0.3), (0.65, -0.6, -0.15)]
    z = sum(h * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / 0.06) for cx, cy, h in centres)
    z = np.where(np.abs(x) <= 0.25, 0.0, z)
    flat = np.column_stack([x, y, z])
    c, s = np.cos(angle), np.sin(angle)
    folded = flat.copy()
    right = x > 0
    folded[right, 0] = x[right] * c - z[right] * s
    folded[right, 2] = x[right] * s + z[right] * c
    return Mesh(flat, f, "sheet"), Mesh(folded, f, "folded sheet")
