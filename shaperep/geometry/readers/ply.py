"""Stanford PLY, ASCII and binary (either byte order), with any elements and properties.

The header is read line by line (``format``, ``element``, ``property``, ``comment``,
``obj_info``, ``end_header``; anything else is an error), and checked: version 1.0, no negative
or absurd counts, no duplicate element or property names, known types, integer list counts.
Every element is read (so that the data stays aligned), but only ``vertex`` (x, y, z) and the
face list are kept: the list named ``vertex_indices`` or ``vertex_index``, or the only list of
the face element, wherever it stands among the face's properties. Faces of any size are split
in their best-fit planes. The data must end where the header says: a shorter file is
truncated, and leftover data (beyond trailing whitespace) means the header does not describe
the file; both are errors, never a silent partial read.

Why hand-written (measured, docs/robustness.md): libigl misreads valid binary files with
``uchar int`` face lists and aborts the process (``free(): double free``) on a truncated one;
meshio 5.3.5 hangs on a file cut inside its header and ends the process (``sys.exit(1)``) on
others; trimesh 5.2.5 wraps an index of 99999999999999999999 to −2147483648 and refuses
lone-CR headers and extra elements.
"""

from __future__ import annotations

import codecs
import re
import struct
from dataclasses import dataclass, field

import numpy as np

from shaperep.geometry.readers.polygons import RawMesh
from shaperep.geometry.readers.text import (
    UNTERMINATED,
    ParseError,
    clip,
    decode,
    ends_cleanly,
    integer,
    line_end_notes,
    lines,
    number,
)

TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
         "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
         "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
         "float64": "f8"}
_STRUCT = {"i1": "b", "u1": "B", "i2": "h", "u2": "H", "i4": "i", "u4": "I", "f4": "f",
           "f8": "d"}
FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
INDEX_NAMES = ("vertex_indices", "vertex_index")


@dataclass
class Property:
    name: str
    type: str
    count: str | None = None  # the list's count type; None for a scalar


@dataclass
class Element:
    name: str
    count: int
    line: int
    properties: list[Property] = field(default_factory=list)


def read(raw: bytes) -> RawMesh:
    """Parse a PLY file's bytes (see the module docstring)."""
    if raw.startswith(codecs.BOM_UTF8):
        raw = raw[len(codecs.BOM_UTF8):]
    header, start = _header_lines(raw)
    order, elements = _parse_header(header)
    names = [e.name for e in elements]
    vertex, face = _choose(elements, names)
    body = raw[start:]
    if order is None:
        tables, notes = _ascii(body, elements, len(header))
    else:
        tables, notes = _binary(body, elements, order), []
    scalars = tables[vertex.name][0]
    vertices = np.column_stack([scalars[c] for c in ("x", "y", "z")]).astype(np.float64)
    sizes, corners = tables[face.name][1][_index_list(face).name]
    where = tables[face.name][2] if order is None else np.arange(face.count)
    return RawMesh(vertices.reshape(-1, 3), sizes, corners, where,
                   unit="line" if order is None else "face row", notes=notes)


def _header_lines(raw: bytes) -> tuple[list[str], int]:
    """Header lines and where the data starts; lines end as the magic line does (``\\n``,
    ``\\r\\n`` or a lone ``\\r``)."""
    magic = re.match(rb"ply[ \t]*(\r\n|\n|\r)", raw)
    if magic is None:
        raise ParseError("not a PLY file (no 'ply' magic line)")
    eol = magic.group(1)
    out, pos = [], 0
    while True:
        end = raw.find(eol, pos)
        if end < 0:
            raise ParseError("no 'end_header' line (not a PLY file, or truncated header)")
        line = raw[pos:end]
        pos = end + len(eol)
        try:
            text = line.decode("ascii")
        except UnicodeDecodeError:
            raise ParseError(f"header line {len(out) + 1}: non-ASCII bytes") from None
        out.append(text)
        if text.strip() == "end_header":
            return out, pos


def _parse_header(header: list[str]) -> tuple[str | None, list[Element]]:
    if header[0].strip() != "ply":
        raise ParseError("not a PLY file (first line should be 'ply')")
    fmt: str | None = None
    elements: list[Element] = []
    for number_, line in enumerate(header[1:-1], start=2):
        toks = line.split()
        if not toks or toks[0] in ("comment", "obj_info"):
            continue
        key = toks[0]
        if key == "format":
            if fmt is not None or len(toks) != 3 or toks[1] not in FORMATS:
                raise ParseError(f"header line {number_}: bad format line '{clip(line)}'")
            if toks[2] != "1.0":
                raise ParseError(f"header line {number_}: PLY version {clip(toks[2])} (only "
                                 "1.0 exists)")
            fmt = toks[1]
        elif key == "element":
            if len(toks) != 3:
                raise ParseError(f"header line {number_}: bad element line '{clip(line)}'")
            count = integer(toks[2], number_, "an element count")
            if count < 0:
                raise ParseError(f"header line {number_}: element {toks[1]!r} has a negative "
                                 f"count ({count})")
            if any(e.name == toks[1] for e in elements):
                raise ParseError(f"header line {number_}: element {toks[1]!r} declared twice")
            elements.append(Element(toks[1], count, number_))
        elif key == "property":
            if not elements:
                raise ParseError(f"header line {number_}: a property before any element")
            elements[-1].properties.append(_property(toks, number_, line))
            props = elements[-1].properties
            if [p.name for p in props].count(props[-1].name) > 1:
                raise ParseError(f"header line {number_}: property {props[-1].name!r} declared "
                                 f"twice in element {elements[-1].name!r}")
        else:
            raise ParseError(f"header line {number_}: unknown header keyword '{clip(key)}'")
    if fmt is None:
        raise ParseError("the header has no 'format' line")
    return FORMATS[fmt], elements


def _property(toks: list[str], line: int, text: str) -> Property:
    try:
        if toks[1] == "list" and len(toks) == 5:
            prop = Property(toks[4], TYPES[toks[3]], TYPES[toks[2]])
            if prop.count[0] == "f":
                raise ParseError(f"header line {line}: list count type {toks[2]!r} is not an "
                                 "integer type")
            return prop
        if len(toks) == 3:
            return Property(toks[2], TYPES[toks[1]])
    except KeyError as exc:
        raise ParseError(f"header line {line}: unknown property type {exc.args[0]!r}") from None
    raise ParseError(f"header line {line}: bad property line '{clip(text)}'")


def _choose(elements: list[Element], names: list[str]) -> tuple[Element, Element]:
    if "vertex" not in names:
        raise ParseError(f"no 'vertex' element (the header has {names})")
    vertex = elements[names.index("vertex")]
    for c in ("x", "y", "z"):
        if not any(p.name == c and p.count is None for p in vertex.properties):
            raise ParseError(f"the vertex element has no scalar property {c!r}")
    if "face" not in names:
        if "tristrips" in names:
            raise ParseError("triangle strips ('tristrips') are not supported; export faces")
        raise ParseError(f"no 'face' element (a point cloud? the header has {names})")
    face = elements[names.index("face")]
    _index_list(face)
    return vertex, face


def _index_list(face: Element) -> Property:
    lists = [p for p in face.properties if p.count is not None]
    named = [p for p in lists if p.name in INDEX_NAMES]
    if named:
        chosen = named[0]
    elif len(lists) == 1:
        chosen = lists[0]
    elif not lists:
        raise ParseError("the face element has no list property of vertex indices")
    else:
        raise ParseError(f"the face element has several lists ({', '.join(p.name for p in lists)}"
                         ") and none is named vertex_indices")
    if chosen.type[0] == "f":
        raise ParseError(f"face property {chosen.name!r} holds floating-point values; vertex "
                         "indices must be integers")
    return chosen


# --------------------------------------------------------------------------- data


def _ascii(body: bytes, elements: list[Element], offset: int):
    text = decode(body)
    rows = lines(text, comment=None)
    need = sum(e.count for e in elements)
    cursor = 0
    tables = {}
    for e in elements:
        if len(rows) - cursor < e.count:
            raise ParseError(f"element {e.name!r} declares {e.count} rows but the file ends "
                             f"after {max(len(rows) - cursor, 0)} (truncated file?)")
        scalars = {p.name: np.empty(e.count) for p in e.properties if p.count is None}
        lists = {p.name: ([], []) for p in e.properties if p.count is not None}
        for r in range(e.count):
            line, toks = rows[cursor + r]
            line += offset
            pos = 0
            for p in e.properties:
                if pos >= len(toks):
                    raise ParseError(f"line {line}: {e.name} row {r} ends before property "
                                     f"{p.name!r} (truncated or damaged row)")
                if p.count is None:
                    scalars[p.name][r] = _value(toks[pos], p.type, line, p.name)
                    pos += 1
                    continue
                n = integer(toks[pos], line, f"the length of list {p.name!r}")
                items = toks[pos + 1:pos + 1 + n]
                if n < 0 or len(items) != n:
                    raise ParseError(f"line {line}: list {p.name!r} declares {n} items but the "
                                     f"row has {len(items)}")
                lists[p.name][0].append(n)
                lists[p.name][1].extend(_value(t, p.type, line, p.name) for t in items)
                pos += 1 + n
            if pos != len(toks):
                raise ParseError(f"line {line}: {e.name} row {r} has {len(toks) - pos} values "
                                 "more than the header's properties")
        where = np.array([rows[cursor + r][0] + offset for r in range(e.count)], dtype=np.int64)
        cursor += e.count
        tables[e.name] = (scalars, {k: (np.array(s, dtype=np.int64),
                                        np.array(v, dtype=np.int64 if _is_int(e, k) else float))
                                    for k, (s, v) in lists.items()}, where)
    if len(rows) > need:
        raise ParseError(f"line {rows[need][0] + offset}: {len(rows) - need} more data lines "
                         "after the last element (the header does not describe the file)")
    return tables, ([] if ends_cleanly(text) else [UNTERMINATED]) + line_end_notes(text)


def _is_int(e: Element, name: str) -> bool:
    return next(p for p in e.properties if p.name == name).type[0] in "iu"


def _value(token: str, typ: str, line: int, name: str) -> float | int:
    if typ[0] == "f":
        return number(token, line, f"property {name!r}")
    return integer(token, line, f"property {name!r}")


def _binary(body: bytes, elements: list[Element], order: str):
    offset = 0
    tables = {}
    for e in elements:
        fixed = [(p.name, order + p.type) for p in e.properties if p.count is None]
        if all(p.count is None for p in e.properties):
            dtype = np.dtype([(f"p{i}", t) for i, (_, t) in enumerate(fixed)])
            need = dtype.itemsize * e.count
            if offset + need > len(body):
                raise ParseError(f"element {e.name!r} declares {e.count} rows ({need} bytes) "
                                 f"but only {len(body) - offset} bytes are left (truncated "
                                 "file?)")
            arr = np.frombuffer(body, dtype=dtype, count=e.count, offset=offset)
            offset += need
            tables[e.name] = ({name: arr[f"p{i}"].astype(np.float64)
                               for i, (name, _) in enumerate(fixed)}, {})
            continue
        tables[e.name], offset = _binary_lists(body, e, order, offset)
    rest = body[offset:]
    if rest.strip(b" \t\r\n"):
        raise ParseError(f"{len(rest)} bytes after the last element (the header does not "
                         "describe the file)")
    return tables


def _binary_lists(body: bytes, e: Element, order: str, offset: int):
    """An element with list properties: one structured read when every list has the length
    of the first row's (the usual case), else row by row."""
    if e.count == 0:
        return ({}, {p.name: (np.zeros(0, np.int64), np.zeros(0, np.int64))
                     for p in e.properties if p.count}), offset
    lengths, pos = [], offset
    for p in e.properties:
        size = np.dtype(p.count or p.type).itemsize
        if pos + size > len(body):
            raise ParseError(f"element {e.name!r} row 0 runs past the end of the file "
                             "(truncated file?)")
        if p.count is None:
            pos += size
            continue
        n = int(np.frombuffer(body, order + p.count, 1, pos)[0])
        lengths.append(n)
        pos += size + max(n, 0) * np.dtype(p.type).itemsize
    fields, li = [], 0
    for i, p in enumerate(e.properties):
        if p.count is None:
            fields.append((f"p{i}", order + p.type))
        else:
            fields += [(f"n{i}", order + p.count),
                       (f"p{i}", order + p.type, (max(lengths[li], 0),))]
            li += 1
    dtype = np.dtype(fields)
    if min(lengths) >= 0 and offset + dtype.itemsize * e.count <= len(body):
        arr = np.frombuffer(body, dtype=dtype, count=e.count, offset=offset)
        counts = [arr[f"n{i}"] for i, p in enumerate(e.properties) if p.count]
        if all((c == n).all() for c, n in zip(counts, lengths, strict=True)):
            scalars = {p.name: arr[f"p{i}"].astype(np.float64)
                       for i, p in enumerate(e.properties) if p.count is None}
            lists = {p.name: (np.full(e.count, n, dtype=np.int64),
                              arr[f"p{i}"].reshape(-1).astype(np.int64 if p.type[0] in "iu"
                                                              else np.float64))
                     for (i, p), n in zip([(i, p) for i, p in enumerate(e.properties)
                                           if p.count], lengths, strict=True)}
            return (scalars, lists), offset + dtype.itemsize * e.count
    return _binary_rows(body, e, order, offset)


def _binary_rows(body: bytes, e: Element, order: str, offset: int):
    scalars = {p.name: np.empty(e.count) for p in e.properties if p.count is None}
    lists = {p.name: ([], []) for p in e.properties if p.count is not None}
    smallest = sum(np.dtype(p.count or p.type).itemsize for p in e.properties)
    if offset + smallest * e.count > len(body):
        raise ParseError(f"element {e.name!r} declares {e.count} rows, more than the "
                         f"{len(body) - offset} bytes left can hold (truncated file?)")
    codes = {t: order + _STRUCT[t] for t in _STRUCT}
    for r in range(e.count):
        for p in e.properties:
            code = codes[p.count or p.type]
            size = struct.calcsize(code)
            if offset + size > len(body):
                raise ParseError(f"element {e.name!r} row {r} runs past the end of the file "
                                 "(truncated file?)")
            (value,) = struct.unpack_from(code, body, offset)
            offset += size
            if p.count is None:
                scalars[p.name][r] = value
                continue
            item = codes[p.type]
            step = struct.calcsize(item)
            if value < 0 or offset + value * step > len(body):
                raise ParseError(f"element {e.name!r} row {r} runs past the end of the file "
                                 "(truncated file?)" if value >= 0 else
                                 f"element {e.name!r} row {r}: negative list length {value}")
            lists[p.name][0].append(value)
            lists[p.name][1].extend(struct.unpack_from(order + item[-1] * value, body, offset))
            offset += value * step
    return (scalars, {k: (np.array(s, dtype=np.int64), np.array(v)) for k, (s, v)
                      in lists.items()}), offset
