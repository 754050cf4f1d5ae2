"""Geomview OFF (text) and its variants, read as the spec says.

Header keyword ``[ST][C][N][4][n]OFF`` (optional, as the spec allows: a file may start with
the counts), then for ``nOFF`` the space dimension, then ``NVertices NFaces [NEdges]`` (on
the keyword's line or the next). Each vertex line holds, in this order, the coordinates
(3, or 4 homogeneous ones with ``4``, divided by w here), a normal (``N``: 3), a colour
(``C``: RGB or RGBA) and texture coordinates (``ST``: 2); normals, colours and texture
coordinates are skipped. Each face line holds the corner count, the 0-based indices and an
optional colour of 0 to 4 numbers. Refused, each with its own message: ``BINARY`` OFF, a
dimension other than 3, normals of homogeneous (``4N``) vertices, a vertex or face line
whose values do not match the header (including lines with a different number of values
than the others of their section: a number split in two is not silently a colour), fewer
lines than the header declares (truncated) and *more* (the header would silently drop them).

Why hand-written (measured, docs/robustness.md): meshio 5.3.5 ends the process
(``sys.exit(1)``) on COFF, 4OFF, STCNOFF, nOFF and a byte-order mark, and silently drops the
faces a short header does not count; trimesh 5.2.5 also ignores the header counts, does not
divide 4OFF coordinates by w and refuses nOFF; libigl reads plain OFF only.

Speed: the data of a plain file is parsed in one vectorised pass (:func:`_fast`; about 10 MB/s,
docs/performance.md); the line-by-line reader runs only when that pass sees something it does
not check itself, and words the error (see :mod:`~shaperep.geometry.readers.text`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from shaperep.geometry.readers.polygons import RawMesh
from shaperep.geometry.readers.text import (
    UNTERMINATED,
    Layout,
    ParseError,
    Rows,
    clip,
    decode,
    ends_cleanly,
    floats,
    integer,
    integers,
    iter_lines,
    line_end_notes,
    lines,
    number,
    tokens,
)

_KEYWORD = re.compile(r"(ST)?(C)?(N)?(4)?(n)?OFF")
_BINARY = re.compile(rb"(?:\xef\xbb\xbf)?\s*((?:ST)?C?N?4?n?OFF)[ \t]+BINARY\b")


def _is_int(token: str) -> bool:
    return token.isascii() and token.lstrip("+-").isdigit()


@dataclass(frozen=True)
class _Header:
    """What the header declares: the keyword, the vertex layout and the counts."""

    keyword: str
    n_vertices: int
    n_faces: int
    widths: frozenset[int]  # the numbers of values a vertex line may have
    layout: str  # their meaning, for messages
    coords: int  # 3, or 4 (homogeneous)


def read(raw: bytes) -> RawMesh:
    """Parse an OFF file's bytes (see the module docstring)."""
    binary = _BINARY.match(raw)
    if binary:
        raise ParseError(f"binary {binary.group(1).decode()} files are not supported (only "
                         "the text form)")
    text = decode(raw)
    fast = _fast(text)
    if fast is not None:
        return fast
    data = lines(text)
    header, used = _header(data)
    body = data[used:]
    n_vertices, n_faces = header.n_vertices, header.n_faces
    if len(body) < n_vertices + n_faces:
        got_v = min(len(body), n_vertices)
        got_f = max(len(body) - n_vertices, 0)
        raise ParseError(f"header declares {n_vertices} vertices and {n_faces} faces but the "
                         f"file ends after {got_v} vertices and {got_f} faces (truncated?)")
    if len(body) > n_vertices + n_faces:
        extra_line = body[n_vertices + n_faces][0]
        raise ParseError(f"header declares {n_vertices} vertices and {n_faces} faces but the "
                         f"file has {len(body) - n_vertices - n_faces} more data lines after "
                         f"them (first: line {extra_line}); refusing to drop them")
    vertices = _vertices(body[:n_vertices], header)
    polygons, where = _faces(body[n_vertices:], n_vertices)
    return RawMesh.from_lists(vertices, polygons, where, unit="line", notes=_notes(text))


def _notes(text: str) -> list[str]:
    return ([] if ends_cleanly(text) else [UNTERMINATED]) + line_end_notes(text)


def _header(data: list[tuple[int, list[str]]]) -> tuple[_Header, int]:
    """The header of the numbered data lines ``data`` (the first ones suffice), and how many
    of them it takes."""
    if not data:
        raise ParseError("no data (only comments or blank lines)")
    line, first = data[0]
    match = _KEYWORD.fullmatch(first[0])
    used = 1
    if match is None:
        if len(first) in (2, 3) and all(_is_int(t) for t in first):
            keyword, header = "OFF", first  # the keyword is optional in the spec
        else:
            raise ParseError(f"not an OFF file (first line should be OFF, got "
                             f"'{clip(' '.join(first), 40)}')")
    else:
        keyword, header = first[0], first[1:]
        if header and header[0].upper() == "BINARY":
            raise ParseError(f"binary {keyword} files are not supported (only the text form)")
    st, colour, normal, four, ndim = (bool(g) for g in match.groups()) if match else (False,) * 5
    if ndim:
        if not header:
            if len(data) <= used:
                raise ParseError("no dimension line after nOFF (truncated file?)")
            (line, header), used = data[used], used + 1
        dim = integer(header[0], line, "the dimension")
        header = header[1:]
        if dim != 3:
            raise ParseError(f"line {line}: {keyword} vertices of dimension {dim}; shaperep "
                             "reads 3-D meshes only")
    if normal and four:
        raise ParseError(f"{keyword}: normals of homogeneous (4D) vertices are not supported")
    if not header:
        if len(data) <= used:
            raise ParseError(f"no vertex/face counts after the {keyword} line (truncated file?)")
        (line, header), used = data[used], used + 1
    if len(header) not in (2, 3) or not all(_is_int(t) for t in header):
        raise ParseError(f"line {line}: cannot read vertex and face counts from "
                         f"'{clip(' '.join(header))}' (expected NVertices NFaces NEdges)")
    n_vertices, n_faces = (integer(t, line, "a count") for t in header[:2])
    if n_vertices < 0 or n_faces < 0:
        raise ParseError(f"line {line}: negative counts in the header ({n_vertices} "
                         f"{n_faces})")
    coords = 4 if four else 3
    layout = ["x y z w" if four else "x y z"] + (["nx ny nz"] if normal else []) + (
        ["r g b [a]"] if colour else []) + (["s t"] if st else [])
    widths = frozenset(coords + 3 * normal + c + 2 * st for c in ((3, 4) if colour else (0,)))
    return _Header(keyword, n_vertices, n_faces, widths, " ".join(layout), coords), used


def _fast(text: str) -> RawMesh | None:
    """The vectorised parse of a plain file (module doc), or None where the line-by-line
    reader must decide (it then also finds any error)."""
    if "_" in text:
        return None
    rows = Rows.of(text)
    if rows is None:
        return None
    head = []
    try:  # the header takes at most three data lines, which may have comments
        for number_, line in enumerate(iter_lines(text), start=1):
            toks = tokens(line, number_)
            if toks:
                head.append((number_, toks))
            if len(head) == 3:
                break
        header, used = _header(head)
    except ParseError:
        return None
    last = head[used - 1][0]  # the header's last line
    hashes = rows.lines_with("#")
    if hashes.size and hashes[-1] > last:
        return None  # a comment in the data
    first = int(np.searchsorted(rows.line, last, side="right"))
    nv, nf = header.n_vertices, header.n_faces
    if len(rows.line) - first != nv + nf:
        return None
    try:
        vertices = _fast_vertices(rows, np.arange(first, first + nv), header)
        sizes, corners = _fast_faces(rows, np.arange(first + nv, first + nv + nf))
    except (ValueError, OverflowError):
        return None
    if vertices is None or sizes is None:
        return None
    where = rows.line[first + nv:].astype(np.int64)
    return RawMesh(vertices, sizes, corners, where, unit="line", notes=_notes(text))


def _fast_vertices(rows: Rows, which: np.ndarray, header: _Header) -> np.ndarray | None:
    width = rows.common_width(which, header.widths)
    if width is None:
        return None
    values = floats(rows.take(which, 0, width), len(which) * width).reshape(-1, width)
    if header.coords == 4:
        w = values[:, 3:4]
        if (w == 0.0).any():
            return None
        return values[:, :3] / w
    return np.ascontiguousarray(values[:, :3])


def _fast_faces(rows: Rows, which: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray] | tuple[None, None]:
    """Corner counts and corners of face rows whose values are all integers (a colour of
    floating-point values goes the line-by-line way)."""
    if not which.size:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lengths = rows.length[which]
    flat = integers(rows.take(which), int(lengths.sum()))
    starts = np.cumsum(lengths) - lengths
    sizes = flat[starts]
    extras = lengths - 1 - sizes
    if (sizes < 0).any() or (extras != extras[0]).any() or not 0 <= extras[0] <= 4:
        return None, None
    if (lengths == lengths[0]).all():
        corners = flat.reshape(len(which), -1)[:, 1:1 + int(sizes[0])].reshape(-1)
    else:
        offsets = np.cumsum(sizes) - sizes
        inner = np.arange(int(sizes.sum())) - np.repeat(offsets, sizes)
        corners = flat[np.repeat(starts + 1, sizes) + inner]
    return sizes, np.ascontiguousarray(corners)


def _vertices(rows, header: _Header) -> list:
    vertices = []
    widths, keyword = header.widths, header.keyword
    same = Layout()
    for line, toks in rows:
        if len(toks) not in widths:
            hint = ""
            if all(_is_int(t) for t in toks) and int(toks[0]) in range(3, len(toks)):
                hint = " (this looks like a face: does the header declare more vertices than " \
                       "the file has?)"
            expected = " or ".join(str(w) for w in sorted(widths))
            raise ParseError(f"line {line}: a vertex of {keyword} has {expected} values "
                             f"({header.layout}), got {len(toks)}{hint}")
        same.check(len(toks), line)
        values = [number(t, line, "vertex coordinates") for t in toks]
        if header.coords == 4:
            w = values[3]
            if w == 0.0:
                raise ParseError(f"line {line}: homogeneous coordinate w = 0 (a point at "
                                 "infinity)")
            values = [values[0] / w, values[1] / w, values[2] / w]
        vertices.append(values[:3])
    return vertices


def _faces(rows, n_vertices: int) -> tuple[list[list[int]], list[int]]:
    polygons, where = [], []
    extras = Layout("a face", "colour values")
    for line, toks in rows:
        if not _is_int(toks[0]):
            raise ParseError(f"line {line}: expected a face (corner count, then indices), got "
                             f"'{clip(' '.join(toks))}'; does the header declare fewer "
                             f"vertices ({n_vertices}) than the file has?")
        count = integer(toks[0], line, "a corner count")
        corners = toks[1:1 + count]
        if count < 0 or len(corners) != count:
            raise ParseError(f"line {line}: face declares {count} corners but lists "
                             f"{len(corners)} (truncated file?)")
        colour = toks[1 + count:]
        if len(colour) > 4:
            raise ParseError(f"line {line}: {len(colour)} values after the face's {count} "
                             "corners (a face colour has at most 4)")
        extras.check(len(colour), line)
        for t in colour:
            number(t, line, "a face colour")
        polygons.append([integer(t, line, "vertex index") for t in corners])
        where.append(line)
    return polygons, where
