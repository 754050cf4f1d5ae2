"""Faces of any size → triangles, in each polygon's best-fit plane.

A fan from the first corner folds a non-convex polygon over itself (half of it then lies
outside the polygon, with the opposite orientation). Here every polygon with more than three
corners is projected onto its best-fit plane (normal by Newell's method, which stays right for
non-convex polygons) and split by ear clipping there. A convex polygon gets the fan from its
first corner (what every other reader gives, so nothing changes for convex quads); a quad
with one reflex corner is split along the diagonal from that corner. A polygon that repeats a
vertex, has zero area in its plane or crosses itself (a bow-tie) is refused. A non-planar
polygon has no single right split; it is split in its best-fit plane and the note says how
far its corners are from that plane. Splitting is always announced (a note: how many
polygons, into how many triangles).

Indices are checked against the vertex count first (a bad index is an error naming the line,
never an ``IndexError``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shaperep.geometry.readers.text import ParseError, count_note

#: Corners further than this (relative to the polygon's diameter) from the best-fit plane make
#: the polygon non-planar in the note (round-off of printed coordinates stays far below).
PLANAR_TOLERANCE = 1e-6
#: Polygons with more corners are refused (the simplicity check is quadratic).
MAX_CORNERS = 4096
_EPS = 1e-12


def check_indices(corners: np.ndarray, sizes: np.ndarray, where: np.ndarray, n: int,
                  unit: str = "line", base: int = 0) -> None:
    """Every corner index in ``[0, n)``; else a :class:`ParseError` naming the line (or row)
    and the index as the file writes it (``base`` 1 for OBJ)."""
    bad = (corners < 0) | (corners >= n)
    if not bad.any():
        return
    first = int(np.flatnonzero(bad)[0])
    face = int(np.searchsorted(np.cumsum(sizes), first, side="right"))
    has = count_note(n, "vertex", "vertices")
    raise ParseError(f"{unit} {int(where[face])}: vertex index {int(corners[first]) + base} "
                     f"outside [{base}, {n - 1 + base}] (the file has {has}; "
                     f"{int(bad.sum())} such indices)")


def triangulate(vertices: np.ndarray, sizes: np.ndarray, corners: np.ndarray,
                where: np.ndarray, unit: str = "line", base: int = 0,
                ) -> tuple[np.ndarray, list[str]]:
    """Triangles (m', 3) int64 for faces of ``sizes`` corners listed in ``corners``; notes
    (``base``: how the file numbers vertices, for messages)."""
    sizes = np.asarray(sizes, dtype=np.int64)
    corners = np.asarray(corners, dtype=np.int64)
    if sizes.size == 0:
        return np.zeros((0, 3), dtype=np.int64), []
    short = np.flatnonzero(sizes < 3)
    if short.size:
        i = int(short[0])
        raise ParseError(f"{unit} {int(where[i])}: a face needs at least 3 vertex indices, "
                         f"got {int(sizes[i])}")
    if (sizes == 3).all():
        return corners.reshape(-1, 3), []
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    out_starts = np.concatenate([[0], np.cumsum(sizes - 2)[:-1]])
    out = np.empty((int((sizes - 2).sum()), 3), dtype=np.int64)
    tri = np.flatnonzero(sizes == 3)
    out[out_starts[tri]] = corners[starts[tri, None] + np.arange(3)]
    polygons = np.flatnonzero(sizes > 3)
    for i in polygons:
        ring = corners[starts[i]:starts[i] + sizes[i]]
        if len(np.unique(ring)) < len(ring):
            values, counts = np.unique(ring, return_counts=True)
            raise ParseError(f"{unit} {int(where[i])}: the polygon repeats vertex "
                             f"{int(values[counts > 1][0]) + base} (a degenerate face)")
    quads = polygons[sizes[polygons] == 4]
    deviation = np.zeros(len(sizes))
    general = list(polygons[sizes[polygons] > 4])
    if quads.size:
        q = corners[starts[quads, None] + np.arange(4)]
        tris, ok, dev = _split_quads(vertices[q])
        local = np.take_along_axis(q[:, None, :].repeat(2, axis=1), tris, axis=2)
        out[out_starts[quads[ok]]] = local[ok, 0]
        out[out_starts[quads[ok]] + 1] = local[ok, 1]
        deviation[quads] = dev
        general = sorted([*general, *quads[~ok]])
    for i in general:
        ring = corners[starts[i]:starts[i] + sizes[i]]
        try:
            local, deviation[i] = ear_clip(vertices[ring])
        except ParseError as exc:
            raise ParseError(f"{unit} {int(where[i])}: {exc}") from None
        out[out_starts[i]:out_starts[i] + sizes[i] - 2] = ring[local]
    return out, [_note(sizes[polygons], len(out), deviation[polygons])]


def _note(sizes: np.ndarray, triangles: int, deviation: np.ndarray) -> str:
    low, high = int(sizes.min()), int(sizes.max())
    corners = f"{low}" if low == high else f"{low} to {high}"
    note = (f"split {count_note(len(sizes), 'polygon')} ({corners} corners) into triangles in "
            f"their best-fit planes ({triangles} faces in all)")
    bent = deviation > PLANAR_TOLERANCE
    if bent.any():
        note += (f"; {int(bent.sum())} not planar (corners up to "
                 f"{100 * float(deviation.max()):.2g}% of their size off the plane: the split "
                 "is one of several possible surfaces)")
    return note


def _newell(points: np.ndarray) -> np.ndarray:
    """Newell's polygon normal (length = twice the area), for (..., k, 3) corners."""
    nxt = np.roll(points, -1, axis=-2)
    return np.cross(points, nxt).sum(axis=-2)


def _split_quads(p: np.ndarray):
    """Vectorised quads (k, 4, 3): local triangles (k, 2, 3), which were simple, deviations."""
    normal = _newell(p)
    pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    diam = np.max([np.linalg.norm(p[:, a] - p[:, b], axis=1) for a, b in pairs], axis=0)
    length = np.linalg.norm(normal, axis=1)
    scale = np.maximum(diam**2, np.finfo(float).tiny)
    unit = normal / np.where(length > 0, length, 1.0)[:, None]
    edge_in = p - np.roll(p, 1, axis=1)
    edge_out = np.roll(p, -1, axis=1) - p
    turn = np.einsum("kij,kj->ki", np.cross(edge_in, edge_out), unit) / scale[:, None]
    convex = (turn > _EPS).all(axis=1)
    reflex = (turn < -_EPS).sum(axis=1) == 1
    reflex &= ((turn > _EPS).sum(axis=1) == 3)
    ok = (length > _EPS * scale) & (convex | reflex)
    r = np.where(reflex & ~convex, np.argmin(turn, axis=1), 0)
    idx = (r[:, None] + np.arange(4)) % 4
    tris = np.stack([idx[:, [0, 1, 2]], idx[:, [0, 2, 3]]], axis=1)
    centred = p - p.mean(axis=1, keepdims=True)
    dev = np.abs(np.einsum("kij,kj->ki", centred, unit)).max(axis=1) / np.maximum(diam, 1e-300)
    return tris, ok, np.where(ok, dev, 0.0)


def ear_clip(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Triangles (k − 2, 3) of local corner numbers for one polygon (k, 3), and its deviation
    from planarity; :class:`ParseError` if it has no area or crosses itself in its plane."""
    k = len(points)
    if k > MAX_CORNERS:
        raise ParseError(f"a polygon with {k} corners (more than {MAX_CORNERS}) is not supported")
    diam = float(np.max(np.linalg.norm(points[:, None] - points[None], axis=2)))
    normal = _newell(points)
    length = float(np.linalg.norm(normal))
    if not np.isfinite(diam) or length <= _EPS * max(diam**2, np.finfo(float).tiny):
        raise ParseError(f"a polygon of {k} corners has no area in its plane (degenerate or "
                         "folded onto itself)")
    unit = normal / length
    helper = np.eye(3)[int(np.argmin(np.abs(unit)))]
    u = np.cross(unit, helper)
    u /= np.linalg.norm(u)
    v = np.cross(unit, u)
    centred = points - points.mean(axis=0)
    q = np.column_stack([centred @ u, centred @ v]) / diam
    deviation = float(np.abs(centred @ unit).max() / diam)
    _check_simple(q)
    ring = list(range(k))
    triangles: list[tuple[int, int, int]] = []
    pos, misses = 1, 0
    while len(ring) > 3:
        size = len(ring)
        a, b, c = ring[(pos - 1) % size], ring[pos % size], ring[(pos + 1) % size]
        if _is_ear(q, ring, a, b, c):
            triangles.append((a, b, c))
            ring.pop(pos % size)
            pos, misses = pos % len(ring), 0
        else:
            pos, misses = (pos + 1) % size, misses + 1
            if misses > size:
                raise ParseError(f"a polygon of {k} corners could not be split into triangles "
                                 "(it is not simple in its best-fit plane)")
    triangles.append((ring[0], ring[1], ring[2]))
    return np.array(triangles, dtype=np.int64), deviation


def _cross2(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (
        a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def _is_ear(q: np.ndarray, ring: list[int], a: int, b: int, c: int) -> bool:
    if _cross2(q[a], q[b], q[c]) <= _EPS:
        return False
    others = np.array([i for i in ring if i not in (a, b, c)], dtype=np.int64)
    if others.size == 0:
        return True
    p = q[others]
    inside = (_cross2(q[a], q[b], p) >= -_EPS) & (_cross2(q[b], q[c], p) >= -_EPS) & (
        _cross2(q[c], q[a], p) >= -_EPS)
    return not inside.any()


def _check_simple(q: np.ndarray) -> None:
    """No two non-adjacent edges of the closed polygon ``q`` (k, 2) meet."""
    k = len(q)
    a, b = q, np.roll(q, -1, axis=0)
    for i in range(k - 2):
        j = np.arange(i + 2, k if i > 0 else k - 1)
        if j.size == 0:
            continue
        c, d = a[j], b[j]
        d1 = _cross2(c, d, a[i][None])
        d2 = _cross2(c, d, b[i][None])
        d3 = _cross2(a[i][None], b[i][None], c)
        d4 = _cross2(a[i][None], b[i][None], d)
        proper = (d1 * d2 < 0) & (d3 * d4 < 0)
        touch = (((np.abs(d1) <= _EPS) & _on(c, d, a[i])) | ((np.abs(d2) <= _EPS) & _on(c, d, b[i]))
                 | ((np.abs(d3) <= _EPS) & _on(a[i], b[i], c))
                 | ((np.abs(d4) <= _EPS) & _on(a[i], b[i], d)))
        if (proper | touch).any():
            raise ParseError(f"a polygon of {k} corners crosses itself in its best-fit plane "
                             f"(edges {i + 1} and {int(j[np.argmax(proper | touch)]) + 1})")


def _on(c: np.ndarray, d: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Points ``p`` within the bounding boxes of segments (c, d) (used with collinearity);
    either the segments or the points may be a single one."""
    lo, hi = np.minimum(c, d) - _EPS, np.maximum(c, d) + _EPS
    return ((p >= lo) & (p <= hi)).all(axis=-1)


@dataclass
class RawMesh:
    """What a format reader hands over: vertices and faces of any size, before splitting.

    ``sizes`` (m,) corner counts, ``corners`` (Σ sizes,) 0-based indices, ``where`` (m,) the
    line (or row) of each face in the file, named by ``unit``; ``base`` is the file's own index
    base (1 for OBJ and ``.mat``), used only to show indices as the file writes them.
    """

    vertices: np.ndarray
    sizes: np.ndarray
    corners: np.ndarray
    where: np.ndarray
    unit: str = "line"
    base: int = 0
    notes: list[str] = field(default_factory=list)

    @classmethod
    def from_lists(cls, vertices: list, polygons: list[list[int]], where: list[int],
                   **kwargs) -> RawMesh:
        """From Python lists: vertex rows and polygons (lists of 0-based indices)."""
        sizes = np.fromiter((len(p) for p in polygons), dtype=np.int64, count=len(polygons))
        corners = np.fromiter((c for p in polygons for c in p), dtype=np.int64,
                              count=int(sizes.sum()))
        return cls(np.array(vertices, dtype=np.float64).reshape(-1, 3), sizes, corners,
                   np.array(where, dtype=np.int64), **kwargs)

    def finish(self) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """Check the indices and split the polygons: (vertices, triangles, notes)."""
        check_indices(self.corners, self.sizes, self.where, len(self.vertices), self.unit,
                      self.base)
        faces, notes = triangulate(self.vertices, self.sizes, self.corners, self.where,
                                   self.unit, self.base)
        return self.vertices, faces, [*self.notes, *notes]
