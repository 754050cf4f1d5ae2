"""Validation of raw mesh arrays: every malformed input becomes a one-line error, or a
documented repair with a :class:`MeshWarning`.

=============================  ===============================================================
input                          result
=============================  ===============================================================
no vertices or no faces        error
NaN or inf coordinates         error
face index out of range        error
repeated index in a face       error (degenerate face)
duplicate faces                error
duplicate (coincident) verts   error (after dropping unreferenced ones)
zero-area faces                error (relative area below ``1e-12`` of the mean)
needle faces                   error (longest edge² / (2·area) above ``1e7``)
non-manifold edge or vertex    error
several components             error, or keep the largest with ``components="largest"``
unreferenced vertices          dropped, with a warning
inconsistent orientation       re-oriented face by face (``igl.bfs_orient``), with a warning
non-orientable (Möbius)        error
open boundary                  accepted: natural (Neumann) boundary; ``close_holes`` fills it
=============================  ===============================================================
"""

from __future__ import annotations

import warnings

import numpy as np

from shaperep import lazy
from shaperep.errors import MeshError
from shaperep.geometry.arrays import check_arrays
from shaperep.geometry.repairs import (
    drop_unreferenced,
    edges_and_fans,
    face_components,
    row_keys,
)

igl = lazy.module("igl")

COMPONENT_POLICIES = ("refuse", "largest")
DEGENERATE_AREA_FRACTION = 1e-12
NEEDLE_RATIO = 1e7  # longest edge² / (2·area) ≈ 1 / (relative height); real meshes stay < 1e3


class MeshWarning(UserWarning):
    """A mesh was accepted after a documented repair (e.g. unreferenced vertices dropped)."""


def validate(
    vertices: np.ndarray,
    faces: np.ndarray,
    *,
    label: str = "mesh",
    components: str = "refuse",
) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Check and, where documented, repair raw arrays; return (vertices, faces, notes).

    Raises :class:`MeshError` naming ``label`` for every invalid input; emits
    :class:`MeshWarning` for repairs (the notes list them too).
    """
    if components not in COMPONENT_POLICIES:
        raise MeshError(f"components must be one of {COMPONENT_POLICIES}, got {components!r}")
    vertices, faces = check_arrays(vertices, faces, label)
    notes: list[str] = []
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (
        faces[:, 0] == faces[:, 2]
    )
    if repeated.any():
        raise MeshError(
            f"{label}: {int(repeated.sum())} degenerate faces repeat a vertex "
            f"(first: face {int(np.flatnonzero(repeated)[0])})"
        )
    _, first, counts = np.unique(row_keys(np.sort(faces, axis=1)), return_index=True,
                                 return_counts=True)
    if (counts > 1).any():
        raise MeshError(
            f"{label}: {int((counts > 1).sum())} faces appear more than once "
            f"(first: face {int(first[counts > 1][0])})"
        )

    vertices, faces, dropped = drop_unreferenced(vertices, faces)
    if dropped:
        notes.append(f"dropped {dropped} unreferenced vertices")

    order = np.lexsort(vertices.T[::-1])  # rows by x, then y, then z: equal rows adjacent
    if (vertices[order[1:]] == vertices[order[:-1]]).all(axis=1).any():
        _, first_of, counts = np.unique(vertices, axis=0, return_inverse=True,
                                        return_counts=True)
        first_of = first_of.ravel()
        dup = np.flatnonzero(counts[first_of] > 1)
        twin = dup[first_of[dup] == first_of[dup[0]]]
        raise MeshError(
            f"{label}: {len(dup) - int((counts > 1).sum())} duplicate vertices (same "
            f"coordinates as another vertex; first: vertices {int(twin[0])} and "
            f"{int(twin[1])}); merge duplicate vertices first (the mesh would have cracks "
            "along them)"
        )

    areas = 0.5 * igl.doublearea(vertices, faces)
    tiny = areas <= DEGENERATE_AREA_FRACTION * max(float(areas.mean()), np.finfo(float).tiny)
    if tiny.any():
        raise MeshError(
            f"{label}: {int(tiny.sum())} faces have zero area "
            f"(first: face {int(np.flatnonzero(tiny)[0])}); remove degenerate triangles first"
        )

    corners = vertices[faces]
    longest = np.max([((corners[:, i] - corners[:, (i + 1) % 3]) ** 2).sum(axis=1)
                      for i in range(3)], axis=0)
    needle = longest > NEEDLE_RATIO * 2.0 * areas
    if needle.any():
        raise MeshError(
            f"{label}: {int(needle.sum())} needle faces (longest edge² / area above "
            f"{NEEDLE_RATIO:.0e}; first: face {int(np.flatnonzero(needle)[0])}): the cotangent "
            "Laplacian would be too ill-conditioned to solve; remesh or collapse them first"
        )

    edge_faces, fans = edges_and_fans(faces, len(vertices))
    if (edge_faces > 2).any():
        raise MeshError(
            f"{label}: {int((edge_faces > 2).sum())} non-manifold edges "
            "(shared by more than two faces)"
        )
    bowties = int((fans > 1).sum())  # igl.is_vertex_manifold
    if bowties:
        raise MeshError(f"{label}: {bowties} non-manifold vertices (bow-tie configurations)")

    n_comp, labels = face_components(faces)
    if n_comp > 1:
        sizes = np.bincount(labels)
        if components == "refuse":
            raise MeshError(
                f"{label}: {n_comp} connected components (face counts "
                f"{', '.join(str(s) for s in sorted(sizes, reverse=True)[:5])}); spectral bases "
                "are per component: split the mesh or keep the largest (components='largest')"
            )
        faces = faces[labels == np.argmax(sizes)]
        vertices, faces, dropped = drop_unreferenced(vertices, faces)
        notes.append(f"kept the largest of {n_comp} components ({dropped} vertices dropped)")

    # every edge is in at most two faces (above), so the orientation is consistent exactly
    # when no directed edge occurs twice; only then is libigl's BFS (25 ms on the centaur)
    # needed, to re-orient, and the check repeated on its answer
    if _directed_edge_twice(faces):
        oriented, _ = igl.bfs_orient(faces)
        flipped = int((np.asarray(oriented) != faces).any(axis=1).sum())
        if flipped:
            # bfs_orient makes each component consistent with its first face; report the
            # minority
            flipped = min(flipped, faces.shape[0] - flipped)
            faces = np.asarray(oriented, dtype=np.int64)
            notes.append(f"re-oriented {flipped} faces to a consistent orientation")
        if _directed_edge_twice(faces):
            raise MeshError(
                f"{label}: not orientable (a Möbius-like strip: no consistent choice of face "
                "orientation exists), so no consistent normals or curvature signs"
            )

    for note in notes:
        warnings.warn(f"{label}: {note}", MeshWarning, stacklevel=3)
    return vertices, faces, tuple(notes)


def _directed_edge_twice(faces: np.ndarray) -> bool:
    """True when some directed edge (a → b) belongs to two faces: two neighbours disagree on
    the orientation (or a face is doubled, refused earlier)."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    keys = np.sort(row_keys(directed))
    return bool((keys[1:] == keys[:-1]).any())
