"""Triangle meshes: the frozen :class:`Mesh` value, reading files, validation, hole filling.

A mesh is named by a *spec* string (see :func:`load_mesh`):

- a file path (``.obj``, ``.off``, ``.ply`` read by libigl, ``.mat`` read by scipy),
- a registry name such as ``horse_ref`` (fetched and sha256-checked by :mod:`shaperep.data`),
- a procedural spec such as ``procedural:bumpy-sphere`` or ``procedural:barbell:3``
  (built in code by :mod:`shaperep.procedural`).

Validation turns every malformed input into a one-line :class:`~shaperep.errors.MeshError`, or,
where a well-defined result exists, into that result and a :class:`MeshWarning`:

=============================  ===============================================================
input                          result
=============================  ===============================================================
missing / unreadable file      error
unknown extension              error
no vertices or no faces        error
NaN or inf coordinates         error
face index out of range        error
repeated index in a face       error (degenerate face)
duplicate faces                error
zero-area faces                error (relative area below ``1e-12`` of the mean)
non-manifold edge or vertex    error
several components             error, or keep the largest with ``components="largest"``
unreferenced vertices          dropped, with a warning
inconsistent orientation       re-oriented face by face (``igl.bfs_orient``), with a warning
open boundary                  accepted: natural (Neumann) boundary; ``close_holes`` fills it
=============================  ===============================================================
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import igl
import numpy as np
import scipy.io
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from shaperep.errors import MeshError

MESH_EXTENSIONS = (".obj", ".off", ".ply", ".mat")
NORMALISATIONS = ("none", "area", "bbox")
COMPONENT_POLICIES = ("refuse", "largest")
DEGENERATE_AREA_FRACTION = 1e-12


class MeshWarning(UserWarning):
    """A mesh was accepted after a documented repair (e.g. unreferenced vertices dropped)."""


@dataclass(frozen=True, eq=False)
class Mesh:
    """An immutable triangle mesh.

    Attributes
    ----------
    vertices : (n, 3) float64 array, read-only, in the file's units.
    faces : (m, 3) int64 array, read-only, 0-based vertex indices, consistently oriented.
    name : short name used in tables and file names.
    source : where it came from (path, registry name or procedural spec).
    """

    vertices: np.ndarray
    faces: np.ndarray
    name: str = "mesh"
    source: str = ""
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        vertices = np.array(self.vertices, dtype=np.float64, order="C")
        faces = np.array(self.faces, dtype=np.int64, order="C")
        vertices.setflags(write=False)
        faces.setflags(write=False)
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "faces", faces)

    @property
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.faces.shape[0])

    def with_vertices(self, vertices: np.ndarray, name: str | None = None) -> Mesh:
        """Same connectivity, new vertex positions (e.g. another pose, a scaled copy)."""
        return Mesh(vertices, self.faces, name or self.name, self.source, self.notes)

    def face_areas(self) -> np.ndarray:
        """Euclidean triangle areas, shape (m,)."""
        return 0.5 * igl.doublearea(self.vertices, self.faces)

    def total_area(self) -> float:
        return float(self.face_areas().sum())

    def bbox_diagonal(self) -> float:
        return float(np.linalg.norm(self.vertices.max(axis=0) - self.vertices.min(axis=0)))


# --------------------------------------------------------------------------- reading files


def read_mesh_file(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read vertices (n, 3) float64 and 0-based faces (m, 3) int64 from a mesh file.

    ``.obj/.off/.ply`` go through ``igl.read_triangle_mesh``; ``.mat`` files must hold ``V``
    (n×3) and 1-based ``T`` (m×3), or a TOSCA-style ``surface`` struct with X, Y, Z, TRIV.
    """
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"{path}: no such file")
    ext = path.suffix.lower()
    if ext not in MESH_EXTENSIONS:
        raise MeshError(
            f"{path}: unknown mesh format {ext or '(no extension)'!r}; "
            f"expected one of {', '.join(MESH_EXTENSIONS)}"
        )
    if path.stat().st_size == 0:
        raise MeshError(f"{path}: file is empty")
    if ext == ".mat":
        return _read_mat(path)
    try:
        vertices, faces = igl.read_triangle_mesh(str(path))
    except Exception as exc:  # libigl raises bare RuntimeErrors with C++ messages
        raise MeshError(f"{path}: cannot parse {ext} file ({_first_line(exc)})") from None
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces)
    if vertices.size == 0 or faces.size == 0:
        raise MeshError(f"{path}: no vertices or no triangles could be read")
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise MeshError(
            f"{path}: expected triangles with 3-D vertices, got vertices {vertices.shape} "
            f"and faces {faces.shape}"
        )
    return vertices, faces.astype(np.int64)


def _read_mat(path: Path) -> tuple[np.ndarray, np.ndarray]:
    try:
        data = scipy.io.loadmat(str(path), squeeze_me=True, struct_as_record=False)
    except Exception as exc:
        raise MeshError(f"{path}: cannot read MATLAB file ({_first_line(exc)})") from None
    if "V" in data and "T" in data:
        vertices, faces = data["V"], data["T"]
    elif "surface" in data and hasattr(data["surface"], "TRIV"):
        s = data["surface"]
        vertices = np.column_stack([s.X, s.Y, s.Z])
        faces = s.TRIV
    else:
        keys = sorted(k for k in data if not k.startswith("__"))
        raise MeshError(f"{path}: MATLAB file has no V/T arrays (found: {', '.join(keys)})")
    vertices = np.atleast_2d(np.asarray(vertices, dtype=np.float64))
    faces = np.atleast_2d(np.asarray(faces))
    if vertices.shape[-1] != 3 or faces.shape[-1] != 3:
        raise MeshError(f"{path}: V must be n×3 and T m×3, got {vertices.shape} and {faces.shape}")
    if not np.all(np.isfinite(faces)) or np.any(faces != np.round(faces)):
        raise MeshError(f"{path}: T must hold integer (1-based) vertex indices")
    return vertices, faces.astype(np.int64) - 1


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


# --------------------------------------------------------------------------- validation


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
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces)
    notes: list[str] = []
    if vertices.ndim != 2 or vertices.shape[1] != 3 or vertices.shape[0] == 0:
        raise MeshError(f"{label}: no vertices (need an n×3 array, got {vertices.shape})")
    if faces.ndim != 2 or faces.shape[1] != 3 or faces.shape[0] == 0:
        raise MeshError(f"{label}: no triangles (need an m×3 array, got {faces.shape})")
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        raise MeshError(
            f"{label}: {int(bad.sum())} vertices have NaN or infinite coordinates "
            f"(first: vertex {int(np.flatnonzero(bad)[0])})"
        )
    faces = faces.astype(np.int64)
    n = vertices.shape[0]
    out_of_range = (faces < 0) | (faces >= n)
    if out_of_range.any():
        f = int(np.flatnonzero(out_of_range.any(axis=1))[0])
        raise MeshError(
            f"{label}: face {f} has vertex index {int(faces[f][out_of_range[f]][0])} "
            f"outside [0, {n - 1}] ({int(out_of_range.any(axis=1).sum())} such faces)"
        )
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (
        faces[:, 0] == faces[:, 2]
    )
    if repeated.any():
        raise MeshError(
            f"{label}: {int(repeated.sum())} degenerate faces repeat a vertex "
            f"(first: face {int(np.flatnonzero(repeated)[0])})"
        )
    _, first, counts = np.unique(np.sort(faces, axis=1), axis=0, return_index=True,
                                 return_counts=True)
    if (counts > 1).any():
        raise MeshError(
            f"{label}: {int((counts > 1).sum())} faces appear more than once "
            f"(first: face {int(first[counts > 1][0])})"
        )

    vertices, faces, dropped = _drop_unreferenced(vertices, faces)
    if dropped:
        notes.append(f"dropped {dropped} unreferenced vertices")

    areas = 0.5 * igl.doublearea(vertices, faces)
    tiny = areas <= DEGENERATE_AREA_FRACTION * max(float(areas.mean()), np.finfo(float).tiny)
    if tiny.any():
        raise MeshError(
            f"{label}: {int(tiny.sum())} faces have zero area "
            f"(first: face {int(np.flatnonzero(tiny)[0])}); remove degenerate triangles first"
        )

    edge_faces = _edge_face_counts(faces)
    if (edge_faces > 2).any():
        raise MeshError(
            f"{label}: {int((edge_faces > 2).sum())} non-manifold edges "
            "(shared by more than two faces)"
        )
    if not igl.is_vertex_manifold(faces).all():
        count = int((~igl.is_vertex_manifold(faces).astype(bool)).sum())
        raise MeshError(f"{label}: {count} non-manifold vertices (bow-tie configurations)")

    n_comp, labels = _face_components(faces)
    if n_comp > 1:
        sizes = np.bincount(labels)
        if components == "refuse":
            raise MeshError(
                f"{label}: {n_comp} connected components (face counts "
                f"{', '.join(str(s) for s in sorted(sizes, reverse=True)[:5])}); spectral bases "
                "are per component: split the mesh or keep the largest (components='largest')"
            )
        faces = faces[labels == np.argmax(sizes)]
        vertices, faces, dropped = _drop_unreferenced(vertices, faces)
        notes.append(f"kept the largest of {n_comp} components ({dropped} vertices dropped)")

    oriented, _ = igl.bfs_orient(faces)
    flipped = int((np.asarray(oriented) != faces).any(axis=1).sum())
    if flipped:
        # bfs_orient makes each component consistent with its first face; report the minority.
        flipped = min(flipped, faces.shape[0] - flipped)
        faces = np.asarray(oriented, dtype=np.int64)
        notes.append(f"re-oriented {flipped} faces to a consistent orientation")

    for note in notes:
        warnings.warn(f"{label}: {note}", MeshWarning, stacklevel=3)
    return vertices, faces, tuple(notes)


def _drop_unreferenced(vertices: np.ndarray, faces: np.ndarray):
    used = np.zeros(vertices.shape[0], dtype=bool)
    used[faces.ravel()] = True
    if used.all():
        return vertices, faces, 0
    new_index = np.cumsum(used) - 1
    return vertices[used], new_index[faces], int((~used).sum())


def _undirected_edges(faces: np.ndarray) -> np.ndarray:
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    return np.sort(edges, axis=1)


def _edge_face_counts(faces: np.ndarray) -> np.ndarray:
    _, counts = np.unique(_undirected_edges(faces), axis=0, return_counts=True)
    return counts


def _face_components(faces: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of faces through shared vertices; labels per face."""
    n = int(faces.max()) + 1
    m = faces.shape[0]
    rows = np.repeat(np.arange(m), 3)
    incidence = sp.csr_matrix((np.ones(3 * m), (rows, faces.ravel())), shape=(m, n))
    graph = sp.bmat([[None, incidence], [incidence.T, None]])
    n_comp, labels = csgraph.connected_components(graph, directed=False)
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
    _, inverse, counts = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
    boundary = directed[counts[inverse.ravel()] == 1]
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


# --------------------------------------------------------------------------- normalisation


def normalise(mesh: Mesh, how: str = "none") -> Mesh:
    """Optionally rescale: ``none``; ``area`` (unit total area, area centroid at the origin);
    ``bbox`` (unit bounding-box diagonal, box centre at the origin)."""
    if how not in NORMALISATIONS:
        raise MeshError(f"normalisation must be one of {NORMALISATIONS}, got {how!r}")
    if how == "none":
        return mesh
    v = mesh.vertices
    if how == "area":
        areas = mesh.face_areas()
        centroids = v[mesh.faces].mean(axis=1)
        centre = (areas[:, None] * centroids).sum(axis=0) / areas.sum()
        scale = 1.0 / np.sqrt(areas.sum())
    else:
        centre = 0.5 * (v.max(axis=0) + v.min(axis=0))
        scale = 1.0 / mesh.bbox_diagonal()
    return mesh.with_vertices((v - centre) * scale)


# --------------------------------------------------------------------------- specs


PROCEDURAL_PREFIX = "procedural:"


def load_mesh(
    spec: str | Path,
    *,
    close_holes: bool = False,
    normalisation: str = "none",
    components: str = "refuse",
) -> Mesh:
    """Load and validate a mesh from a file path, a registry name or a procedural spec.

    Parameters
    ----------
    spec : path to a mesh file, a registry name (``shaperep.data.registry_names()``), or
        ``procedural:NAME[:SIZE]`` (``shaperep.procedural.PROCEDURAL_SHAPES``).
    close_holes : fill boundary loops with fan triangles (see :func:`fill_holes`).
    normalisation : ``none`` (default: the file's own units), ``area`` or ``bbox``.
    components : ``refuse`` (default) or ``largest`` for meshes with several components.
    """
    from shaperep import data, procedural

    spec_text = str(spec)
    scale = 1.0
    if spec_text.startswith(PROCEDURAL_PREFIX):
        vertices, faces = procedural.build(spec_text[len(PROCEDURAL_PREFIX):])
        name = procedural.slug(spec_text[len(PROCEDURAL_PREFIX):])
    elif Path(spec_text).suffix.lower() in MESH_EXTENSIONS or Path(spec_text).exists():
        vertices, faces = read_mesh_file(spec_text)
        name = Path(spec_text).stem
    elif spec_text in data.registry_names():
        path, scale = data.fetch_mesh(spec_text)
        vertices, faces = read_mesh_file(path)
        name = spec_text
    else:
        raise MeshError(
            f"{spec_text!r} is not a mesh file, a registry name or a procedural spec "
            "(see `shaperep meshes`)"
        )
    vertices, faces, notes = validate(vertices * scale, faces, label=spec_text,
                                      components=components)
    mesh = Mesh(vertices, faces, name=name, source=spec_text, notes=notes)
    if close_holes:
        mesh = fill_holes(mesh)
    return normalise(mesh, normalisation)
