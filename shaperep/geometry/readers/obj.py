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
"""

from __future__ import annotations

import re

from shaperep.geometry.readers.polygons import RawMesh
from shaperep.geometry.readers.text import (
    UNTERMINATED,
    ParseError,
    clip,
    count_note,
    decode,
    ends_cleanly,
    integer,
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
    physical = split_lines(text)
    vertices: list[list[float]] = []
    polygons: list[list[int]] = []
    where: list[int] = []
    layout: tuple[int, int] | None = None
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
            if layout is None:
                layout = (len(values), number_)
            elif len(values) != layout[0]:
                raise ParseError(f"line {number_}: a vertex with {len(values)} values, but the "
                                 f"one on line {layout[1]} has {layout[0]} "
                                 f"({_LAYOUTS[layout[0]]}); every vertex line must have the "
                                 "same layout")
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
    if not ends_cleanly(text):
        notes.append(UNTERMINATED)
    notes += line_end_notes(text)
    return RawMesh.from_lists(vertices, polygons, where, unit="line", base=1, notes=notes)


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
