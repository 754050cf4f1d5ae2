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
NEEDLE_RATIO = 1e7  # longest edge² / (2·area) ≈ 1 / (relative height); real meshes stay < 1e3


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

    ``.obj/.off/.ply`` are parsed here in Python (ASCII OBJ and OFF; ASCII and binary PLY), so
    that every malformed file becomes a one-line :class:`MeshError` with the file and, where it
    helps, the line: libigl's readers print to the terminal, misread some valid PLY files and
    crash the process on truncated ones. Polygons with more than three corners are split into
    fans. ``.mat`` files must hold ``V`` (n×3) and 1-based ``T`` (m×3), or a TOSCA-style
    ``surface`` struct with X, Y, Z, TRIV.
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
    raw = path.read_bytes()
    try:
        if ext == ".ply":
            vertices, faces = _read_ply(raw)
        else:
            if b"\0" in raw:
                raise _ParseError(f"binary content (NUL bytes) in a text {ext} file")
            text = raw.decode("utf-8", errors="replace")
            vertices, faces = _read_obj(text) if ext == ".obj" else _read_off(text)
    except _ParseError as exc:
        raise MeshError(f"{path}: cannot parse {ext} file: {exc}") from None
    if vertices.shape[0] == 0 or faces.shape[0] == 0:
        raise MeshError(
            f"{path}: no {'vertices' if vertices.shape[0] == 0 else 'triangles'} could be read "
            f"({vertices.shape[0]} vertices, {faces.shape[0]} faces; empty or truncated file?)"
        )
    return vertices, faces


class _ParseError(Exception):
    """Internal: a reader found malformed content (message without the file name)."""


def _fan(polygons: list[list[int]], where: list[int]) -> np.ndarray:
    """Split polygons into triangle fans; a polygon with < 3 corners is an error."""
    triangles: list[list[int]] = []
    for poly, line in zip(polygons, where, strict=True):
        if len(poly) < 3:
            raise _ParseError(f"line {line}: a face needs at least 3 vertex indices, "
                              f"got {len(poly)}")
        triangles.extend([poly[0], poly[i], poly[i + 1]] for i in range(1, len(poly) - 1))
    return np.array(triangles, dtype=np.int64).reshape(-1, 3)


def _floats(tokens: list[str], line: int, what: str) -> list[float]:
    try:
        return [float(t) for t in tokens]
    except ValueError:
        raise _ParseError(f"line {line}: cannot read {what} from {' '.join(tokens)[:60]!r}"
                          ) from None


_OBJ_IGNORED = {"vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "l", "p", "cstype", "deg",
                "curv", "curv2", "surf", "parm", "trim", "hole", "end", "bmat", "step", "con",
                "mg", "lod", "shadow_obj", "trace_obj", "ctech", "stech", "bevel", "c_interp",
                "d_interp"}


def _read_obj(text: str) -> tuple[np.ndarray, np.ndarray]:
    vertices: list[list[float]] = []
    polygons: list[list[int]] = []
    where: list[int] = []
    unknown: tuple[int, str] | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        tokens = line.split("#", 1)[0].split()
        if not tokens:
            continue
        key = tokens[0]
        if key == "v":
            if len(tokens) < 4:
                raise _ParseError(f"line {number}: a vertex needs 3 coordinates, "
                                  f"got {len(tokens) - 1} (truncated file?)")
            vertices.append(_floats(tokens[1:4], number, "vertex coordinates"))
        elif key == "f":
            try:
                corners = [int(t.split("/", 1)[0]) for t in tokens[1:]]
            except ValueError:
                raise _ParseError(f"line {number}: cannot read face indices from "
                                  f"{line.strip()[:60]!r}") from None
            count = len(vertices)
            # OBJ is 1-based; negative indices count back from the latest vertex; 0 is invalid
            # and maps to −1, which validation reports as out of range.
            polygons.append([c - 1 if c > 0 else (count + c if c < 0 else -1) for c in corners])
            where.append(number)
        elif key not in _OBJ_IGNORED and unknown is None:
            unknown = (number, line.strip()[:40])
    if (not vertices or not polygons) and unknown is not None:
        raise _ParseError(f"not an OBJ file (line {unknown[0]}: {unknown[1]!r})")
    return np.array(vertices, dtype=np.float64).reshape(-1, 3), _fan(polygons, where)


def _read_off(text: str) -> tuple[np.ndarray, np.ndarray]:
    lines = [(i, ln.split("#", 1)[0].split()) for i, ln in enumerate(text.splitlines(), 1)]
    lines = [(i, t) for i, t in lines if t]
    if not lines or not lines[0][1][0].upper().endswith("OFF"):
        first = " ".join(lines[0][1])[:40] if lines else ""
        raise _ParseError(f"not an OFF file (first line should be OFF, got {first!r})")
    header = lines[0][1][1:]
    body = lines[1:]
    if len(header) < 2:
        if not body:
            raise _ParseError("no vertex/face counts after the OFF line (truncated file?)")
        header, body = body[0][1], body[1:]
    try:
        n_vertices, n_faces = int(header[0]), int(header[1])
    except (ValueError, IndexError):
        raise _ParseError(f"cannot read vertex and face counts from {' '.join(header)!r}"
                          ) from None
    if n_vertices < 0 or n_faces < 0:
        raise _ParseError(f"negative counts in the header ({n_vertices} {n_faces})")
    if len(body) < n_vertices + n_faces:
        got_v = min(len(body), n_vertices)
        got_f = max(len(body) - n_vertices, 0)
        raise _ParseError(f"header declares {n_vertices} vertices and {n_faces} faces but the "
                          f"file ends after {got_v} vertices and {got_f} faces (truncated?)")
    vertices = []
    for number, tokens in body[:n_vertices]:
        if len(tokens) < 3:
            raise _ParseError(f"line {number}: a vertex needs 3 coordinates, got {len(tokens)}")
        vertices.append(_floats(tokens[:3], number, "vertex coordinates"))
    polygons, where = [], []
    for number, tokens in body[n_vertices:n_vertices + n_faces]:
        try:
            count = int(tokens[0])
            corners = [int(t) for t in tokens[1:1 + count]]
        except ValueError:
            raise _ParseError(f"line {number}: cannot read a face from "
                              f"{' '.join(tokens)[:60]!r}") from None
        if len(corners) != count:
            raise _ParseError(f"line {number}: face declares {count} corners but lists "
                              f"{len(corners)} (truncated file?)")
        polygons.append(corners)
        where.append(number)
    return np.array(vertices, dtype=np.float64).reshape(-1, 3), _fan(polygons, where)


_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
              "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
              "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
              "float64": "f8"}


def _read_ply(raw: bytes) -> tuple[np.ndarray, np.ndarray]:
    end = raw.find(b"end_header")
    if not raw.startswith(b"ply") or end < 0:
        raise _ParseError("not a PLY file (no 'ply' magic line or no 'end_header')")
    header = raw[:end].decode("ascii", errors="replace").splitlines()
    data_start = raw.find(b"\n", end) + 1
    if data_start == 0:
        raise _ParseError("nothing after 'end_header' (truncated file?)")
    fmt = None
    elements: list[tuple[str, int, list[tuple]]] = []
    for line in header[1:]:
        tokens = line.split()
        if not tokens or tokens[0] in ("comment", "obj_info"):
            continue
        try:
            if tokens[0] == "format":
                fmt = tokens[1]
            elif tokens[0] == "element":
                elements.append((tokens[1], int(tokens[2]), []))
            elif tokens[0] == "property" and tokens[1] == "list":
                elements[-1][2].append((tokens[4], _PLY_TYPES[tokens[2]], _PLY_TYPES[tokens[3]]))
            elif tokens[0] == "property":
                elements[-1][2].append((tokens[2], _PLY_TYPES[tokens[1]], None))
        except (IndexError, KeyError, ValueError):
            raise _ParseError(f"bad header line {line.strip()[:60]!r}") from None
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise _ParseError(f"unknown PLY format {fmt!r}")
    names = [e[0] for e in elements]
    if "vertex" not in names or "face" not in names:
        raise _ParseError(f"needs 'vertex' and 'face' elements, header has {names}")
    for prop in ("x", "y", "z"):
        if prop not in [p[0] for p in elements[names.index("vertex")][2]]:
            raise _ParseError(f"vertex element has no property {prop!r}")
    if fmt == "ascii":
        tables = _ply_ascii(raw[data_start:].decode("ascii", errors="replace"), elements)
    else:
        tables = _ply_binary(raw[data_start:], elements, "<" if "little" in fmt else ">")
    vertex_props = [p[0] for p in elements[names.index("vertex")][2]]
    vertex_rows = tables["vertex"]
    cols = [vertex_props.index(c) for c in ("x", "y", "z")]
    vertices = np.array([[row[c] for c in cols] for row in vertex_rows], dtype=np.float64)
    face_props = elements[names.index("face")][2]
    lists = [i for i, p in enumerate(face_props) if p[2] is not None]
    if not lists:
        raise _ParseError("face element has no list property of vertex indices")
    polygons = [[int(x) for x in row[lists[0]]] for row in tables["face"]]
    return vertices.reshape(-1, 3), _fan(polygons, [0] * len(polygons))


def _ply_ascii(text: str, elements) -> dict[str, list]:
    lines = [ln.split() for ln in text.splitlines()]
    lines = [t for t in lines if t]
    tables: dict[str, list] = {}
    cursor = 0
    for name, count, props in elements:
        rows = []
        for _ in range(count):
            if cursor >= len(lines):
                raise _ParseError(f"element {name!r} declares {count} rows but the file ends "
                                  f"after {len(rows)} (truncated file?)")
            tokens, cursor = lines[cursor], cursor + 1
            row, pos = [], 0
            try:
                for _, _, item in props:
                    if item is None:
                        row.append(float(tokens[pos]))
                        pos += 1
                    else:
                        n = int(tokens[pos])
                        values = tokens[pos + 1:pos + 1 + n]
                        if len(values) != n:
                            raise IndexError
                        row.append([int(v) for v in values])
                        pos += 1 + n
            except (IndexError, ValueError):
                raise _ParseError(f"cannot read {name} row {len(rows)}: "
                                  f"{' '.join(tokens)[:60]!r}") from None
            rows.append(row)
        tables[name] = rows
    return tables


def _ply_binary(data: bytes, elements, order: str) -> dict[str, list]:
    tables: dict[str, list] = {}
    offset = 0
    for name, count, props in elements:
        rows = []
        if all(item is None for _, _, item in props):
            dtype = np.dtype([(f"p{i}", order + t) for i, (_, t, _) in enumerate(props)])
            need = dtype.itemsize * count
            if offset + need > len(data):
                raise _ParseError(f"element {name!r} declares {count} rows but the file ends "
                                  f"after {(len(data) - offset) // dtype.itemsize} "
                                  "(truncated file?)")
            arr = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            rows = [list(r) for r in arr.tolist()]
            offset += need
        else:
            for _ in range(count):
                row = []
                for _, t, item in props:
                    size = np.dtype(t).itemsize
                    if offset + size > len(data):
                        raise _ParseError(f"element {name!r} declares {count} rows but the file "
                                          f"ends after {len(rows)} (truncated file?)")
                    value = np.frombuffer(data, order + t, 1, offset)[0]
                    offset += size
                    if item is None:
                        row.append(value)
                        continue
                    isize = np.dtype(item).itemsize
                    n = int(value)
                    if n < 0 or offset + n * isize > len(data):
                        raise _ParseError(f"element {name!r} row {len(rows)} runs past the end "
                                          "of the file (truncated file?)")
                    row.append(np.frombuffer(data, order + item, n, offset).tolist())
                    offset += n * isize
                rows.append(row)
        tables[name] = rows
    return tables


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

    _, first_of, counts = np.unique(vertices, axis=0, return_inverse=True,
                                    return_counts=True)
    first_of = first_of.ravel()
    if (counts > 1).any():
        dup = np.flatnonzero(counts[first_of] > 1)
        twin = dup[first_of[dup] == first_of[dup[0]]]
        raise MeshError(
            f"{label}: {len(dup) - int((counts > 1).sum())} duplicate vertices (same coordinates "
            f"as another vertex; first: vertices {int(twin[0])} and {int(twin[1])}); merge "
            "duplicate vertices first (the mesh would have cracks along them)"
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
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    if len(np.unique(directed, axis=0)) != len(directed):
        raise MeshError(
            f"{label}: not orientable (a Möbius-like strip: no consistent choice of face "
            "orientation exists), so no consistent normals or curvature signs"
        )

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
