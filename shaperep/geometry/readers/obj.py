"""Wavefront OBJ (text): ``v`` and ``f`` statements; everything else is skipped or refused.

- ``v x y z``, ``v x y z w`` (w must be 1: OBJ's weight is for rational curves) or
  ``v x y z r g b`` (vertex colours, ignored); every vertex line has the same layout, so a
  damaged line (a number split in two) is an error, not a shifted coordinate.
- ``f`` (and the old ``fo``) with corners ``v``, ``v/vt``, ``v//vn`` or ``v/vt/vn``; indices
  are 1-based, negative ones count back from the latest vertex, 0 is an error. Polygons are
  split in their best-fit planes (:mod:`~shaperep.geometry.readers.polygons`).
- A line ending in ``\\`` continues on the next one; ``#`` starts a comment; lines end with
  ``\\n``, ``\\r\\n`` or ``\\r``; spaces and tabs separate tokens.
- Texture, normal, grouping, material and free-form statements are skipped. An unknown
  keyword is skipped with a note; a line that starts with a number is an error.

Why hand-written (measured, docs/robustness.md "Reader libraries, measured"): libigl's reader
prints to the terminal and fan-splits polygons; meshio 5.3.5 silently loses the first vertex
after a UTF-8 byte-order mark and fails the fuzz oracle; trimesh 5.2.5 fan-splits non-convex
polygons (folding them), merges identical vertices even with ``process=False`` and fails all
five corruption strategies.

Speed: a plain file (``v`` and ``f`` statements, whole-line comments and skipped statements)
is parsed in one vectorised pass (:func:`_fast`); the line-by-line reader runs only when that
pass sees something it does not check itself (a continuation, a comment after data, an
unknown statement, a relative index …), and words the error (:mod:`.text`).
"""

from __future__ import annotations

import re

import numpy as np

from shaperep.geometry.readers.polygons import RawMesh
from shaperep.geometry.readers.text import (
    UNTERMINATED,
    Layout,
    ParseError,
    Rows,
    clip,
    count_note,
    decode,
    ends_cleanly,
    floats,
    integer,
    integers,
    line_end_notes,
    number,
    split_lines,
    tokens,
)

IGNORED = {"vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "l", "p", "cstype", "deg",
           "curv", "curv2", "surf", "parm", "trim", "hole", "end", "bmat", "step", "con", "mg",
           "lod", "shadow_obj", "trace_obj", "ctech", "stech", "bevel", "c_interp",
           "d_interp", "call", "csh", "maplib", "usemap", "res", "sp", "scrv"}
_CORNER = re.compile(r"([+-]?[0-9]+)(?:/[+-]?[0-9]+|//[+-]?[0-9]+|/[+-]?[0-9]+/[+-]?[0-9]+)?",
                     re.ASCII)
_LAYOUTS = {3: "x y z", 4: "x y z w", 6: "x y z r g b"}


def read(raw: bytes) -> RawMesh:
    """Parse an OBJ file's bytes (see the module docstring)."""
    text = decode(raw)
    fast = _fast(text)
    if fast is not None:
        return fast
    physical = split_lines(text)
    vertices: list[list[float]] = []
    polygons: list[list[int]] = []
    where: list[int] = []
    layout = Layout(names=_LAYOUTS)
    unknown: dict[str, list[int]] = {}
    i = 0
    while i < len(physical):
        number_, line = i + 1, physical[i]
        i += 1
        while line.rstrip(" \t").endswith("\\"):
            line = line.rstrip(" \t")[:-1]
            if i < len(physical):
                line, i = line + " " + physical[i], i + 1
        toks = tokens(line, number_)
        if not toks:
            continue
        key = toks[0]
        if key == "v":
            values = toks[1:]
            if len(values) not in _LAYOUTS:
                if len(values) < 3:
                    raise ParseError(f"line {number_}: a vertex needs 3 coordinates, got "
                                     f"{len(values)} (truncated file?)")
                raise ParseError(f"line {number_}: a vertex has {len(values)} values "
                                 "(expected x y z, x y z w or x y z r g b)")
            layout.check(len(values), number_)
            coords = [number(t, number_, "vertex coordinates") for t in values]
            if len(coords) == 4 and coords[3] != 1.0:
                raise ParseError(f"line {number_}: vertex weight w = {clip(values[3])} (OBJ's w "
                                 "is for rational curves; polygon vertices need w = 1)")
            vertices.append(coords[:3])
        elif key in ("f", "fo"):
            polygons.append(_face(toks[1:], number_, len(vertices)))
            where.append(number_)
        elif key in IGNORED:
            continue
        elif key[0] in "0123456789+-.":
            raise ParseError(f"line {number_}: a line starts with a number "
                             f"('{clip(' '.join(toks))}'), not with a keyword such as v or f")
        else:
            unknown.setdefault(key, []).append(number_)
    notes = []
    if unknown:
        if not vertices and not polygons:
            key, at = next(iter(unknown.items()))
            raise ParseError(f"not an OBJ file (line {at[0]}: "
                             f"'{clip(physical[at[0] - 1].strip(), 40)}')")
        total = sum(len(at) for at in unknown.values())
        first = min(unknown.items(), key=lambda item: item[1][0])
        names = ", ".join(sorted(unknown)[:5])
        notes.append(f"skipped {count_note(total, 'line')} with unknown statements ({names}; "
                     f"first on line {first[1][0]})")
    return RawMesh.from_lists(vertices, polygons, where, unit="line", base=1,
                              notes=notes + _notes(text))


def _notes(text: str) -> list[str]:
    return ([] if ends_cleanly(text) else [UNTERMINATED]) + line_end_notes(text)


def _fast(text: str) -> RawMesh | None:
    """The vectorised parse of a plain file (module doc), or None where the line-by-line
    reader must decide (it then also finds any error)."""
    if "\\" in text:
        return None  # continuation lines
    rows = Rows.of(text)
    if rows is None or not rows.start.size:
        return None
    keys = np.array([rows.tokens[i] for i in rows.start.tolist()])
    is_v, is_f = keys == "v", keys == "f"
    comment = np.char.startswith(keys, "#")
    if not set(np.unique(keys[~(is_v | is_f | comment)]).tolist()) <= IGNORED:
        return None  # an unknown statement, "fo", a line starting with a number …
    for char, allowed in (("#", rows.line[comment]), ("_", rows.line[~(is_v | is_f)])):
        marked = rows.lines_with(char)
        if marked.size and not np.isin(marked, allowed).all():
            return None  # a comment after data, an underscore in a number
    v, f = np.flatnonzero(is_v), np.flatnonzero(is_f)
    if not v.size and not f.size:
        return None
    width = rows.common_width(v, _LAYOUTS, offset=1)
    if width is None:
        return None
    try:
        values = floats(rows.take(v, 1, width), v.size * width).reshape(-1, width)
        if width == 4 and (values[:, 3] != 1.0).any():
            return None
        indices = _fast_corners(rows.take(f, 1))
    except (ValueError, OverflowError):
        return None
    if indices is None:
        return None
    if indices.size and indices.min() <= 0:
        return None  # relative indices and 0 go the line-by-line way
    return RawMesh(np.ascontiguousarray(values[:, :3]), rows.length[f] - 1, indices - 1,
                   rows.line[f].astype(np.int64), unit="line", base=1, notes=_notes(text))


def _face(corners: list[str], line: int, count: int) -> list[int]:
    """0-based vertex indices of one ``f`` statement (``count`` vertices defined so far)."""
    out = []
    for token in corners:
        match = _CORNER.fullmatch(token)
        if match is None:
            raise ParseError(f"line {line}: cannot read face indices from '{clip(token)}' "
                             "(expected v, v/vt, v//vn or v/vt/vn)")
        index = integer(match.group(1), line, "vertex index")
        if index > 0:
            out.append(index - 1)
        elif index < 0:
            if count + index < 0:
                raise ParseError(f"line {line}: relative vertex index {index} points before "
                                 f"the first vertex (only {count} defined so far)")
            out.append(count + index)
        else:
            raise ParseError(f"line {line}: vertex index 0 (OBJ indices start at 1)")
    return out


def _fast_corners(corners: list[str]) -> np.ndarray | None:
    """The vertex indices of corner tokens ``v``, ``v/vt``, ``v//vn`` or ``v/vt/vn`` (all
    parts integers); None if one has another form."""
    joined = " ".join(corners)
    if "/" not in joined:
        return integers(corners, len(corners))
    b = np.frombuffer(joined.encode("ascii"), dtype=np.uint8)
    slash, space = b == ord("/"), b == ord(" ")
    token = np.cumsum(space)
    edge = np.concatenate([[True], space, [True]])
    if (slash & (edge[:-2] | edge[2:])).any():
        return None  # a part is missing at a corner's start or end: "/1", "1/", "1//"
    double = slash[:-1] & slash[1:]
    slashes = np.bincount(token[slash], minlength=len(corners))
    if (slashes > 2).any():
        return None
    parts = slashes + 1 - np.bincount(token[:-1][double], minlength=len(corners))
    values = integers(joined.replace("/", " ").split(), int(parts.sum()))
    return values[np.cumsum(parts) - parts]
