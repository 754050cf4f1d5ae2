"""Mesh file readers: OBJ, OFF, PLY (ASCII and binary) and MATLAB ``.mat``.

Each reader returns raw arrays — vertices (n, 3) float64 and 0-based faces (m, 3) int64 — and
turns every malformed file into a one-line :class:`~shaperep.errors.MeshError` naming the file
and, where it helps, the line. Validation and repairs are :mod:`shaperep.geometry.validation`'s
job. The text formats are parsed here in Python because libigl's readers print to the terminal,
misread some valid PLY files and crash the process on truncated ones.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io

from shaperep.errors import MeshError

MESH_EXTENSIONS = (".obj", ".off", ".ply", ".mat")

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

