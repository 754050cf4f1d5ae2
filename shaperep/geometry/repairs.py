"""Topology helpers and repairs: unreferenced vertices, components, boundary loops, holes."""

from __future__ import annotations

from shaperep import lazy
from shaperep.errors import MeshError
from shaperep.geometry.mesh import Mesh

np = lazy.module("numpy")
sp = lazy.module("scipy.sparse")
csgraph = lazy.module("scipy.sparse.csgraph")


def drop_unreferenced(vertices: np.ndarray, faces: np.ndarray):
    used = np.zeros(vertices.shape[0], dtype=bool)
    used[faces.ravel()] = True
    if used.all():
        return vertices, faces, 0
    new_index = np.cumsum(used) - 1
    return vertices[used], new_index[faces], int((~used).sum())


def row_keys(rows: np.ndarray) -> np.ndarray:
    """One int64 per row of non-negative integers (r, c), ordered as the rows
    lexicographically — a 1-D sort instead of ``np.unique(rows, axis=0)``'s row sort; rows
    whose values are too large to pack (n^c ≥ 2⁶³) become structured void keys instead."""
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    base = int(rows.max()) + 1 if rows.size else 1
    if base ** rows.shape[1] >= 2**63:
        return rows.view([("", np.int64)] * rows.shape[1]).ravel()
    keys = np.zeros(rows.shape[0], dtype=np.int64)
    for column in range(rows.shape[1]):
        keys = keys * base + rows[:, column]
    return keys


def vertex_fans(faces: np.ndarray, n: int) -> np.ndarray:
    """(n,) how many fans (groups of incident faces connected through shared edges) meet at
    each vertex: 1 at a manifold vertex, ≥ 2 at a bow-tie, 0 if unreferenced — libigl's
    ``is_vertex_manifold`` (= fans ≤ 1) as one connected-components pass over the corners."""
    return edges_and_fans(faces, n)[1]


def edges_and_fans(faces: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """One sort of the faces' edges for both manifold checks: how many faces share each
    undirected edge ((e,), edges in lexicographic order) and
    :func:`vertex_fans` (n,)."""
    m = faces.shape[0]
    corner = np.arange(3 * m).reshape(m, 3)  # corner (f, i) is node 3 f + i
    a, b = np.array([0, 1, 2]), np.array([1, 2, 0])
    lo, hi = np.minimum(faces[:, a], faces[:, b]), np.maximum(faces[:, a], faces[:, b])
    keys = (lo * n + hi).ravel()  # each face's three edges, (m·3,)
    at_lo = np.where(faces[:, a] == lo, corner[:, a], corner[:, b]).ravel()
    at_hi = np.where(faces[:, a] == lo, corner[:, b], corner[:, a]).ravel()
    order = np.argsort(keys, kind="stable")
    repeat = keys[order[1:]] == keys[order[:-1]]
    same = np.flatnonzero(repeat)  # an edge and its next face
    starts = np.flatnonzero(np.concatenate([[True], ~repeat])) if keys.size else same
    edge_faces = np.diff(np.append(starts, keys.size))
    first, second = order[same], order[same + 1]
    rows = np.concatenate([at_lo[first], at_hi[first]])
    cols = np.concatenate([at_lo[second], at_hi[second]])
    graph = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(3 * m, 3 * m))
    n_fans, label = csgraph.connected_components(graph, directed=False)
    # the distinct (vertex, fan) pairs of the corners, as one int64 key each
    pairs = np.unique(faces.ravel().astype(np.int64) * max(int(n_fans), 1) + label)
    return edge_faces, np.bincount(pairs // max(int(n_fans), 1), minlength=n)


def face_components(faces: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of faces through shared vertices; labels per face."""
    n = int(faces.max()) + 1
    m = faces.shape[0]
    rows = np.repeat(np.arange(m), 3)
    incidence = sp.csr_matrix((np.ones(3 * m), (rows, faces.ravel())), shape=(m, n))
    graph = sp.bmat([[None, incidence], [incidence.T, None]])
    _, labels = csgraph.connected_components(graph, directed=False)
    face_labels = labels[:m]
    _, face_labels = np.unique(face_labels, return_inverse=True)
    return int(face_labels.max()) + 1, face_labels


# --------------------------------------------------------------------------- boundary, holes


def boundary_loops(faces: np.ndarray) -> list[np.ndarray]:
    """Every boundary loop as an array of vertex indices, ordered along the faces' orientation.

    The directed boundary edges (a → b) of a consistently oriented mesh chain into loops.
    """
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    undirected = np.sort(directed, axis=1)
    # one int64 key per edge: a 1-D unique, ten times faster than np.unique(axis=0)'s rows
    keys = undirected[:, 0] * (int(faces.max(initial=0)) + 1) + undirected[:, 1]
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    boundary = directed[counts[inverse] == 1]
    successor = {int(a): int(b) for a, b in boundary}
    loops: list[np.ndarray] = []
    seen: set[int] = set()
    for start in sorted(successor):
        if start in seen:
            continue
        loop = [start]
        seen.add(start)
        nxt = successor[start]
        while nxt != start:
            if nxt in seen or nxt not in successor:
                raise MeshError("boundary edges do not form simple loops")
            loop.append(nxt)
            seen.add(nxt)
            nxt = successor[nxt]
        loops.append(np.array(loop, dtype=np.int64))
    return loops


def fill_holes(mesh: Mesh) -> Mesh:
    """Fill every boundary loop with a fan of triangles from its first vertex (no new vertices).

    A loop of L edges gets L − 2 triangles, oriented to match the mesh. On the Sumner horse
    (two loops of 16 and 3 edges) this adds 15 faces: 16843 → 16858, the paper's face count.
    """
    loops = boundary_loops(mesh.faces)
    if not loops:
        return mesh
    fans = []
    for loop in loops:
        # Boundary edges run a → b in the faces; the filling must use b → a, i.e. reversed loop.
        rev = loop[::-1]
        fans.extend([rev[0], rev[i], rev[i + 1]] for i in range(1, len(rev) - 1))
    faces = np.vstack([mesh.faces, np.array(fans, dtype=np.int64)])
    note = f"closed {len(loops)} holes with {len(fans)} fan triangles"
    return Mesh(mesh.vertices, faces, mesh.name, mesh.source, (*mesh.notes, note))
