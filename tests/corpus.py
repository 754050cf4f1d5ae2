"""The bad-mesh corpus: every case is generated in code (no committed mesh files).

Each :class:`Case` writes one file into a directory and says what the program must do with it:

- ``error``: the CLI exits 2 with exactly one stderr line ``shaperep: error: …`` that names the
  file and contains ``expect`` (the problem), and no traceback;
- ``result``: the CLI exits 0 and every number it prints is finite; ``expect`` (if set) must
  appear in the output (e.g. the warning that documents a repair).

``docs/robustness.md`` lists the same cases with what the program does.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from shaperep.geometry.procedural import icosphere

ERROR, RESULT = "error", "result"


# --------------------------------------------------------------------------- writers


def write_obj(path: Path, v: np.ndarray, f: np.ndarray) -> Path:
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in np.asarray(v)]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in np.asarray(f, dtype=np.int64)]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_off(path: Path, v: np.ndarray, f: np.ndarray) -> Path:
    lines = ["OFF", f"{len(v)} {len(f)} 0"]
    lines += [f"{float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in np.asarray(v)]
    lines += [f"3 {a} {b} {c}" for a, b, c in np.asarray(f, dtype=np.int64)]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_ply(path: Path, v: np.ndarray, f: np.ndarray, binary: bool = False) -> Path:
    """ASCII (or little-endian binary) PLY with float xyz and uchar/int face lists."""
    v = np.asarray(v, dtype=np.float64)
    f = np.asarray(f, dtype=np.int64)
    header = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0",
              f"element vertex {len(v)}", "property double x", "property double y",
              "property double z", f"element face {len(f)}",
              "property list uchar int vertex_indices", "end_header"]
    if not binary:
        body = [f"{float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in v]
        body += [f"3 {a} {b} {c}" for a, b, c in f]
        path.write_text("\n".join(header + body) + "\n")
        return path
    face_dtype = np.dtype([("n", "u1"), ("i", "<i4", (3,))])
    faces = np.zeros(len(f), dtype=face_dtype)
    faces["n"], faces["i"] = 3, f
    path.write_bytes(("\n".join(header) + "\n").encode() + v.astype("<f8").tobytes()
                     + faces.tobytes())
    return path


# --------------------------------------------------------------------------- shapes


def sphere(level: int = 1, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Unit icosphere (level 1: 42 vertices, 80 faces), optionally scaled."""
    v, f = icosphere(level)
    return v * scale, f


def grid(n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Flat n×n vertex grid in the z = 0 plane, side 1 (K = 0 at every interior vertex)."""
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    idx = np.arange(n * n).reshape(n, n)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    f = np.vstack([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
    return v, f


def open_cylinder(rings: int = 6, around: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Open tube: developable, K = 0 at every vertex (boundary rims included)."""
    t = 2 * np.pi * np.arange(around) / around
    z = np.linspace(0.0, 1.0, rings)
    v = np.array([[np.cos(a), np.sin(a), h] for h in z for a in t])
    f = []
    for r in range(rings - 1):
        for j in range(around):
            a, b = r * around + j, r * around + (j + 1) % around
            c, d = a + around, b + around
            f += [[a, b, d], [a, d, c]]
    return v, np.array(f)


def mobius(n: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """A Möbius strip: two rows of n vertices, joined with a half twist (non-orientable)."""
    t = 2 * np.pi * np.arange(n) / n
    v = []
    for s in (-0.3, 0.3):
        v += [[(1 + s * np.cos(a / 2)) * np.cos(a), (1 + s * np.cos(a / 2)) * np.sin(a),
               s * np.sin(a / 2)] for a in t]
    v = np.array(v)
    f = []
    for j in range(n - 1):
        a, b, c, d = j, j + 1, n + j, n + j + 1
        f += [[a, b, d], [a, d, c]]
    # closing quad with the twist: the bottom row meets the top row
    f += [[n - 1, n, 0], [n - 1, 0, 2 * n - 1]]
    return v, np.array(f)


def tetrahedron() -> tuple[np.ndarray, np.ndarray]:
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    f = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    return v, f


def cube(n: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Closed cube with n×n grid faces: K = 0 except at the 8 corners (median |K| = 0)."""
    import igl

    v, f = grid(n + 1)
    faces_v, faces_f, offset = [], [], 0
    # six copies of the unit square, placed on the faces of [0,1]^3, then welded
    for axis in range(3):
        for side in (0.0, 1.0):
            w = np.insert(v[:, :2], axis, side, axis=1)
            ff = f if side == 1.0 else f[:, ::-1]
            ff = ff if axis != 1 else ff[:, ::-1]
            faces_v.append(w)
            faces_f.append(ff + offset)
            offset += len(w)
    vv, ff = np.vstack(faces_v), np.vstack(faces_f)
    vv, _, _, ff = igl.remove_duplicate_vertices(vv, ff, 1e-9)
    ff, _ = igl.bfs_orient(ff)
    return np.asarray(vv), np.asarray(ff)


# --------------------------------------------------------------------------- cases


@dataclass(frozen=True)
class Case:
    """One corpus entry.

    ``outcome`` is ``error`` (loading fails: ``shaperep info`` and ``shaperep mse`` both give the
    one-line error containing ``expect``) or ``result`` (the mesh loads, ``expect`` appears in
    the ``info`` output or its warnings, and every registered method either gives a finite
    score or — only where the case allows it — a one-line error containing one of ``allowed``
    (e.g. a |K|-weighted metric on a developable surface). With ``allowed``, at least one
    method must hit one of those errors, and at least one must succeed unless ``all_fail``).
    """

    name: str
    description: str
    build: Callable[[Path], Path]
    outcome: str
    expect: str = ""
    options: tuple[str, ...] = ()
    allowed: tuple[str, ...] = ()
    all_fail: bool = False
    k: int = 5


def _raw(name: str, content: bytes | str) -> Callable[[Path], Path]:
    def build(d: Path) -> Path:
        path = d / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
        return path
    return build


def _mesh(name: str, shape: Callable[[], tuple[np.ndarray, np.ndarray]],
          edit: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
          ) -> Callable[[Path], Path]:
    writers = {".obj": write_obj, ".off": write_off, ".ply": write_ply}

    def build(d: Path) -> Path:
        v, f = shape()
        v, f = np.array(v, dtype=float), np.array(f, dtype=np.int64)
        if edit is not None:
            v, f = edit(v, f)
        return writers[Path(name).suffix](d / name, v, f)
    return build


def _truncated(name: str, keep: float) -> Callable[[Path], Path]:
    def build(d: Path) -> Path:
        full = _mesh("full" + Path(name).suffix, sphere)(d)
        data = full.read_bytes()
        full.unlink()
        path = d / name
        path.write_bytes(data[: int(len(data) * keep)])
        return path
    return build


def _set(v, f, vertex=None, value=None, face=None, index=None):
    v, f = v.copy(), f.copy()
    if vertex is not None:
        v[vertex, 1] = value
    if face is not None:
        f[face, 1] = index
    return v, f


def _duplicate_faces(v, f):
    return v, np.vstack([f, f[:3]])


def _zero_area(v, f):
    # move vertex 0 onto the midpoint of the opposite edge of its first face: a flat triangle
    a, b, c = f[0]
    v = v.copy()
    v[a] = 0.5 * (v[b] + v[c])
    return v, f


def _squash(height: float):
    """Squash face 0 to ``height`` × its height by moving one corner towards the base."""
    def edit(v, f):
        a, b, c = f[0]
        v = v.copy()
        mid = 0.5 * (v[b] + v[c])
        v[a] = mid + height * (v[a] - mid)
        return v, f
    return edit


def _repeat_vertex(v, f):
    f = f.copy()
    f[7, 2] = f[7, 0]
    return v, f


def _duplicate_vertex(v, f):
    # vertex 0 copied; the faces around it split between the two copies (a crack)
    v = np.vstack([v, v[:1]])
    f = f.copy()
    around = np.flatnonzero((f == 0).any(axis=1))
    half = around[: len(around) // 2]
    f[half] = np.where(f[half] == 0, len(v) - 1, f[half])
    return v, f


def _unreferenced(v, f):
    return np.vstack([v, [[3.0, 3.0, 3.0], [4.0, 4.0, 4.0]]]), f


def _nonmanifold_edge(v, f):
    # a fin: an extra triangle on an existing edge, pointing outwards
    a, b, _ = f[0]
    tip = 2.0 * 0.5 * (v[a] + v[b])
    return np.vstack([v, tip]), np.vstack([f, [a, b, len(v)]])


def _bowtie(v, f):
    # a second sphere touching the first at one shared vertex
    w, g = sphere()
    w = -w + 2 * w[0]  # reflected through vertex 0: touches the first sphere only at v0
    mapping = np.concatenate([[0], np.arange(len(v), len(v) + len(w) - 1)])
    return np.vstack([v, w[1:]]), np.vstack([f, mapping[g][:, ::-1]])


def _open(v, f):
    around = np.flatnonzero((f == 0).any(axis=1))  # remove the fan around vertex 0: one hole
    keep = np.setdiff1d(np.arange(len(f)), around)
    return v, f[keep]


def _two_holes(v, f):
    # like the Sumner horse: two holes of different sizes (fans around two far-apart vertices)
    far = int(np.argmin(v @ v[0]))
    one = np.flatnonzero((f == 0).any(axis=1))
    two = np.flatnonzero((f == far).any(axis=1))[:1]
    return v, np.delete(f, np.concatenate([one, two]), axis=0)


def _components(v, f):
    return np.vstack([v, v + np.array([3.0, 0.0, 0.0])]), np.vstack([f, f + len(v)])


def _flipped(v, f):
    f = f.copy()
    f[[3, 11, 19]] = f[[3, 11, 19]][:, ::-1]
    return v, f


def _quad_obj(d: Path) -> Path:
    v, _ = grid(4)
    path = d / "quads.obj"
    idx = np.arange(16).reshape(4, 4)
    lines = [f"v {x} {y} {z + 0.1 * x * y}" for x, y, z in v]
    for i in range(3):
        for j in range(3):
            a, b, c, e = idx[i, j], idx[i, j + 1], idx[i + 1, j + 1], idx[i + 1, j]
            lines.append(f"f {a + 1}/1 {b + 1}/1 {c + 1}/1 {e + 1}/1")
    path.write_text("\n".join(lines) + "\n")
    return path


def _cut(path: Path, keep: float) -> Path:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])
    return path


def _obj_cut_in_vertex(d: Path) -> Path:
    text = write_obj(d / "cut.obj", *sphere()).read_text()
    lines = text.splitlines()
    (d / "cut.obj").unlink()
    cut = " ".join(lines[10].split()[:3])  # "v x y": the z coordinate is missing
    path = d / "truncated.obj"
    path.write_text("\n".join([*lines[:10], cut]))
    return path


def _obj_cut_after_vertices(d: Path) -> Path:
    lines = write_obj(d / "cut.obj", *sphere()).read_text().splitlines()
    (d / "cut.obj").unlink()
    path = d / "nofaces.obj"
    path.write_text("\n".join(lines[:42]) + "\n")
    return path


def _obj_cut_in_faces(d: Path) -> Path:
    lines = write_obj(d / "cut.obj", *sphere()).read_text().splitlines()
    (d / "cut.obj").unlink()
    path = d / "truncated_faces.obj"
    path.write_text("\n".join(lines[: 42 + 30]) + "\n")  # 42 vertices, first 30 faces
    return path


CASES: tuple[Case, ...] = (
    Case("empty-file", "0-byte .obj", _raw("empty.obj", ""), ERROR, "file is empty"),
    Case("truncated-obj", "OBJ cut in the middle of a vertex line",
         _obj_cut_in_vertex, ERROR, "a vertex needs 3 coordinates, got 2 (truncated file?)"),
    Case("truncated-obj-vertices", "OBJ cut after the vertex section (no faces left)",
         _obj_cut_after_vertices, ERROR, "no triangles could be read"),
    Case("truncated-obj-faces", "OBJ cut at a line boundary among the faces: indistinguishable "
         "from a valid open mesh", _obj_cut_in_faces, RESULT, "unreferenced vertices"),
    Case("truncated-off", "OFF whose header promises more rows than the file has",
         _truncated("truncated.off", 0.6), ERROR, "truncated"),
    Case("truncated-ply", "binary PLY cut short (libigl's reader crashes the process here)",
         lambda d: _cut(write_ply(d / "truncated.ply", *sphere(), binary=True), 0.7),
         ERROR, "truncated"),
    Case("unknown-extension", "a mesh with a .fbx suffix", _raw("mesh.fbx", "; FBX 7.4.0\n"),
         ERROR, "unknown mesh format"),
    Case("no-extension", "a file without a suffix", _raw("meshfile", "v 0 0 0\n"),
         ERROR, "unknown mesh format"),
    Case("garbage-obj", "text garbage named .obj", _raw("garbage.obj", "hello world\nno mesh\n"),
         ERROR, "not an OBJ file"),
    Case("garbage-off", "text garbage named .off", _raw("garbage.off", "hello world\n"),
         ERROR, "not an OFF file"),
    Case("garbage-ply", "text garbage named .ply", _raw("garbage.ply", "hello world\n"),
         ERROR, "not a PLY file"),
    Case("binary-obj", "binary bytes named .obj", _raw("binary.obj", bytes(range(256)) * 4),
         ERROR, "binary content"),
    Case("bad-number", "a vertex coordinate that is not a number",
         _raw("badnumber.obj", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n"), ERROR,
         "cannot read vertex coordinates"),
    Case("nan-coordinate", "one vertex with a NaN coordinate",
         _mesh("nan.obj", sphere, lambda v, f: _set(v, f, vertex=3, value=np.nan)), ERROR,
         "NaN or infinite"),
    Case("inf-coordinate", "one vertex with an infinite coordinate",
         _mesh("inf.ply", sphere, lambda v, f: _set(v, f, vertex=3, value=np.inf)), ERROR,
         "NaN or infinite"),
    Case("index-out-of-range", "a face index beyond the vertex count",
         _mesh("oor.off", sphere, lambda v, f: _set(v, f, face=5, index=99)), ERROR,
         "outside [0, 41]"),
    Case("negative-index", "a negative face index (PLY, 0-based)",
         _mesh("negative.ply", sphere, lambda v, f: _set(v, f, face=5, index=-3)), ERROR,
         "vertex index -3 outside"),
    Case("obj-index-zero", "OBJ face index 0 (OBJ is 1-based)",
         _raw("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), ERROR,
         "line 4: vertex index 0 (OBJ indices start at 1)"),
    Case("face-too-short", "a face with two indices",
         _raw("short.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"), ERROR,
         "at least 3 vertex indices"),
    Case("repeated-index", "a face repeating a vertex", _mesh("repeat.obj", sphere, _repeat_vertex),
         ERROR, "degenerate faces repeat a vertex"),
    Case("duplicate-faces", "three faces listed twice",
         _mesh("dupfaces.obj", sphere, _duplicate_faces), ERROR, "appear more than once"),
    Case("zero-area-face", "a face with collinear corners",
         _mesh("zeroarea.obj", sphere, _zero_area), ERROR, "zero area"),
    Case("needle-face", "a face squashed to 1e-9 of its height (tiny but not zero area)",
         _mesh("needle.obj", sphere, _squash(1e-9)), ERROR, "needle faces"),
    Case("thin-face", "a face squashed to 1e-5 of its height (thin, still solvable)",
         _mesh("thin.obj", sphere, _squash(1e-5)), RESULT, ""),
    Case("duplicate-vertices", "a vertex copied and half its faces moved to the copy",
         _mesh("dupverts.obj", sphere, _duplicate_vertex), ERROR, "duplicate vertices"),
    Case("unreferenced-vertices", "two vertices no face uses",
         _mesh("unref.obj", sphere, _unreferenced), RESULT, "dropped 2 unreferenced vertices"),
    Case("non-manifold-edge", "a fin triangle on an existing edge",
         _mesh("fin.obj", sphere, _nonmanifold_edge), ERROR, "non-manifold edges"),
    Case("non-manifold-vertex", "two spheres sharing one vertex (bow-tie)",
         _mesh("bowtie.obj", sphere, _bowtie), ERROR, "non-manifold vertices"),
    Case("open-boundary", "a sphere with one hole", _mesh("open.obj", sphere, _open), RESULT,
         "boundary_loops  1"),
    Case("two-holes", "two holes of different sizes, like the Sumner horse",
         _mesh("twoholes.obj", sphere, _two_holes), RESULT, "boundary_loops  2"),
    Case("two-holes-closed", "the same, with --close-holes (fan filling)",
         _mesh("twoholes_closed.obj", sphere, _two_holes), RESULT, "closed 2 holes",
         options=("--close-holes",)),
    Case("several-components", "two disjoint spheres",
         _mesh("twospheres.obj", sphere, _components), ERROR, "2 connected components"),
    Case("several-components-largest", "two disjoint spheres, --components largest",
         _mesh("twospheres_largest.obj", sphere, _components), RESULT, "kept the largest",
         options=("--components", "largest")),
    Case("flipped-faces", "three faces with reversed orientation (as in TOSCA centaur3/4)",
         _mesh("flipped.off", sphere, _flipped), RESULT, "re-oriented 3 faces"),
    Case("non-orientable", "a Möbius strip", _mesh("mobius.obj", mobius), ERROR,
         "not orientable"),
    Case("flat-grid", "a flat square: K = 0 at every interior vertex, median |K| = 0",
         _mesh("flat.obj", grid), RESULT, "boundary_loops  1",
         allowed=("curvedness is zero at every vertex",)),
    Case("flat-grid-eps0", "the flat square with ε = 0: zero curvature weights, singular mass",
         _mesh("flat0.obj", grid), RESULT, "boundary_loops  1", options=("--param", "eps=0"),
         allowed=("mass matrix would be singular", "curvedness is zero at every vertex")),
    Case("developable-tube", "an open cylinder: K = 0 at every vertex",
         _mesh("tube.obj", open_cylinder), RESULT, "boundary_loops  2",
         allowed=("Gaussian curvature is zero at every vertex",
                  "mass matrix would be singular")),
    Case("cube", "a closed cube: K = 0 except at 8 corners (median |K| = 0)",
         _mesh("cube.obj", cube), RESULT, "boundary_loops  0"),
    Case("fewer-vertices-than-k", "a tetrahedron (4 vertices) with k = 10",
         _mesh("tetra.obj", tetrahedron), RESULT, "n_vertices      4", k=10,
         allowed=("k = 10 is larger than the mesh's 4 vertices",), all_fail=True),
    Case("huge-scale", "the sphere scaled by 1e6", _mesh("huge.obj", lambda: sphere(1, 1e6)),
         RESULT, ""),
    Case("tiny-scale", "the sphere scaled by 1e-6", _mesh("tiny.obj", lambda: sphere(1, 1e-6)),
         RESULT, ""),
    Case("binary-ply", "a valid binary PLY (libigl misreads uchar/int lists)",
         lambda d: write_ply(d / "binary.ply", *sphere(), binary=True), RESULT,
         "n_vertices      42"),
    Case("quads-obj", "OBJ with quads and v/vt indices: split into triangles",
         _quad_obj, RESULT, "n_faces         18"),
)
