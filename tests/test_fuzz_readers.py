"""Property-based tests of the readers, as trusted parsers are tested (hypothesis).

**Round trip.** Random meshes (random float64 coordinates — subnormals, signed zeros and huge
values included — and random faces) written in every format read back exactly: vertices bit
for bit, faces equal. STL stores float32 corners and no shared vertices, so there the corners
must come back exactly where they were and welding must give one vertex per distinct corner.

**Corruption.** A clean file (the 42-vertex sphere with jittered coordinates, in every format)
is damaged — cut at any byte, one bit flipped, one byte inserted or deleted, re-encoded — and
loaded as the user would (:func:`shaperep.geometry.sources.load_mesh`: reading and validation).
The oracle, for every damaged file:

1. an error must be a :class:`~shaperep.errors.ShapeRepError` whose message is one line naming
   the file; any other exception fails the test;
2. a mesh equal to the clean one (bit-exact vertices, equal faces) passes;
3. a different mesh passes if it is *flagged*: its notes (the ``shaperep: warning:`` lines)
   say something the clean file's do not (a split polygon, a skipped statement, a dropped
   vertex, a last line without a line break …);
4. a different, unflagged mesh passes only where the damaged file is itself a valid file that
   means something else, and only in these ways:

   - *a number changed*: the byte flipped was an ASCII digit, or the byte inserted or deleted
     was a digit, sign, decimal point or exponent letter next to a digit (text formats); the
     byte lay inside a coordinate or an index of the binary data (PLY, STL), or anywhere in a
     ``.mat`` file (whose layout the test does not model). Even then exactly one vertex row or
     one face row may differ from the clean mesh — never a shift of many;
   - *a declaration changed*: in OBJ the damage is in a line's keyword and turns it into
     another OBJ statement (``f`` → ``g`` is a group, ``f`` → ``v`` a vertex) or a comment
     (``#`` inserted at the start of a line), or OBJ is cut at a line end, since OBJ declares no
     counts (OFF, PLY and STL declare them, so there a cut is always an error or flagged); in a
     ``.mat`` file the bit flipped is in a variable's class byte or data-type tag, which makes
     another valid file (``double`` → ``single`` rounds every coordinate; ``miDOUBLE`` →
     ``miUINT64`` reads the same bytes as integers, as MATLAB would).

Re-encodings (UTF-8 with a byte-order mark, UTF-16/32 with one, ``\\r\\n``, lone ``\\r``, tabs)
must give the clean mesh exactly; UTF-16 without a byte-order mark must be an error.

Budget: the ``ci`` profile (default; ``derandomize=True``, so every run tries the same
examples) runs ``max_examples`` examples per strategy and format; ``HYPOTHESIS_PROFILE=long
pytest tests/test_fuzz_readers.py`` runs 50× more with fresh random examples (see
tests/conftest.py and docs/robustness.md).
"""

from __future__ import annotations

import tempfile
import warnings
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from corpus import sphere, write_obj, write_off, write_ply, write_stl

from shaperep.errors import ShapeRepError
from shaperep.geometry.readers import obj, read_mesh_file
from shaperep.geometry.sources import load_mesh

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

FORMATS = ("obj", "off", "ply", "ply-bin", "stl", "stl-bin", "mat")
TEXT = {"obj", "off", "ply", "stl"}
DIGITS = frozenset(b"0123456789")
NUMBER_CHARS = frozenset(b"0123456789+-.eE")
OBJ_STATEMENTS = {*obj.IGNORED, "v", "f", "fo"}
_SCRATCH = tempfile.TemporaryDirectory(prefix="shaperep-fuzz-")
SCRATCH = Path(_SCRATCH.name)


def suffix(fmt: str) -> str:
    return "." + fmt.split("-")[0]


def write(fmt: str, path: Path, v: np.ndarray, f: np.ndarray) -> bytes:
    """Write ``fmt`` (``ply-bin``/``stl-bin`` binary) to ``path`` and return its bytes."""
    if fmt == "mat":
        scipy.io.savemat(path, {"V": v, "T": f + 1})
    else:
        writer = {"obj": write_obj, "off": write_off, "ply": write_ply, "stl": write_stl}
        kwargs = {"binary": True} if fmt.endswith("-bin") else {}
        writer[fmt.split("-")[0]](path, v, f, **kwargs)
    return path.read_bytes()


def load(fmt: str, data: bytes):
    """("error", message) or ("mesh", vertices, faces, notes), as the user would get it."""
    path = SCRATCH / f"fuzz{suffix(fmt)}"
    path.write_bytes(data)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh = load_mesh(path)
    except ShapeRepError as exc:
        message = str(exc)
        assert "\n" not in message, message
        assert str(path) in message, f"error does not name the file: {message}"
        return ("error", message)
    return ("mesh", mesh.vertices, mesh.faces, set(mesh.notes))


@cache
def clean(fmt: str, seed: int):
    v, f = sphere(1)
    v = v + np.random.default_rng(seed).normal(scale=0.02, size=v.shape)
    if fmt.startswith("stl"):
        v = v.astype(np.float32).astype(np.float64)
    data = write(fmt, SCRATCH / f"clean{seed}{suffix(fmt)}", v, f)
    loaded = load(fmt, data)
    assert loaded[0] == "mesh", loaded
    return data, loaded


def equal(a, b) -> bool:
    return (a[1].shape == b[1].shape and a[2].shape == b[2].shape
            and np.array_equal(a[1].view(np.int64), b[1].view(np.int64))
            and np.array_equal(a[2], b[2]))


def one_row_changed(got, ref) -> bool:
    """Same shapes, and exactly one vertex row (faces equal) or one face row (vertices
    equal) differs."""
    if got[1].shape != ref[1].shape or got[2].shape != ref[2].shape:
        return False
    rows_v = int((got[1].view(np.int64) != ref[1].view(np.int64)).any(axis=1).sum())
    rows_f = int((got[2] != ref[2]).any(axis=1).sum())
    return (rows_v, rows_f) in ((1, 0), (0, 1))


def numeric_region(fmt: str, data: bytes, position: int) -> bool:
    """Whether ``position`` lies in a coordinate or an index of the binary data."""
    if fmt == "mat":
        return True
    if fmt == "stl-bin":
        return position >= 84 and 12 <= (position - 84) % 50 < 48
    if fmt == "ply-bin":
        start = data.index(b"end_header\n") + len(b"end_header\n")
        faces = start + 24 * 42
        if start <= position < faces:
            return True
        return position >= faces and (position - faces) % 13 != 0
    return False


def mat_declarations(raw: bytes) -> set[int]:
    """Byte positions of each variable's class byte and data-type tag in a file written by
    ``scipy.io.savemat`` (uncompressed, little-endian, one-letter names)."""
    out, pos = set(), 128
    while pos + 8 <= len(raw):
        size = int.from_bytes(raw[pos + 4:pos + 8], "little")
        start = pos + 8
        out.add(start + 8)  # the class byte of the array flags
        dims = int.from_bytes(raw[start + 20:start + 24], "little")
        name = start + 24 + (dims + 7) // 8 * 8
        small = int.from_bytes(raw[name:name + 4], "little") >> 16
        length = int.from_bytes(raw[name + 4:name + 8], "little")
        data = name + 8 if small else name + 8 + (length + 7) // 8 * 8
        out.update(range(data, data + 4))
        pos = start + size
    return out


def line_of(data: bytes, position: int) -> tuple[int, bytes]:
    start = max(data.rfind(b"\n", 0, position), data.rfind(b"\r", 0, position)) + 1
    ends = [i for i in (data.find(b"\n", position), data.find(b"\r", position)) if i >= 0]
    return start, data[start:min(ends) if ends else len(data)]


def obj_statement_changed(damaged: bytes, position: int) -> bool:
    """The damage at ``position`` is in the first token of its line, and that line is now
    another OBJ statement or a comment."""
    start, line = line_of(damaged, position)
    stripped = line.lstrip(b" \t")
    if stripped.startswith(b"#"):
        return position <= start + (len(line) - len(stripped))
    first = stripped.split(maxsplit=1)[0] if stripped.split() else b""
    in_keyword = position <= start + (len(line) - len(stripped)) + len(first)
    return in_keyword and first.decode(errors="replace") in OBJ_STATEMENTS


def check(fmt: str, seed: int, damaged: bytes, number_changed: bool, statement_changed: bool,
          what: str) -> None:
    ref = clean(fmt, seed)[1]
    got = load(fmt, damaged)
    if got[0] == "error" or equal(got, ref) or got[3] - ref[3]:
        return
    if number_changed and one_row_changed(got, ref):
        return
    assert statement_changed, f"{what}: a different mesh, unflagged ({fmt})"


seeds = st.integers(0, 3)


@pytest.mark.parametrize("fmt", FORMATS)
@given(seed=seeds, data=st.data())
def test_truncation(fmt, seed, data):
    raw = clean(fmt, seed)[0]
    keep = data.draw(st.integers(0, len(raw) - 1), label="keep")
    cut = raw[:keep]
    at_line_end = fmt == "obj" and cut.endswith(b"\n")
    check(fmt, seed, cut, False, at_line_end, f"cut at byte {keep}")


@pytest.mark.parametrize("fmt", FORMATS)
@given(seed=seeds, data=st.data())
def test_bit_flip(fmt, seed, data):
    raw = clean(fmt, seed)[0]
    position = data.draw(st.integers(0, len(raw) - 1), label="position")
    bit = data.draw(st.integers(0, 7), label="bit")
    damaged = bytearray(raw)
    damaged[position] ^= 1 << bit
    number = raw[position] in DIGITS if fmt in TEXT else numeric_region(fmt, raw, position)
    statement = (fmt == "obj" and obj_statement_changed(bytes(damaged), position)) or (
        fmt == "mat" and position in mat_declarations(raw))
    check(fmt, seed, bytes(damaged), number, statement, f"bit {bit} of byte {position} flipped")


@pytest.mark.parametrize("fmt", FORMATS)
@given(seed=seeds, data=st.data())
def test_inserted_byte(fmt, seed, data):
    raw = clean(fmt, seed)[0]
    position = data.draw(st.integers(0, len(raw)), label="position")
    byte = data.draw(st.one_of(st.sampled_from(b" \t\r\n#-+.eE0123456789/"),
                               st.integers(0, 255)), label="byte")
    damaged = raw[:position] + bytes([byte]) + raw[position:]
    neighbours = raw[max(position - 1, 0):position + 1]
    number = (byte in NUMBER_CHARS and any(b in DIGITS for b in neighbours)) if fmt in TEXT \
        else fmt == "mat"
    statement = fmt == "obj" and obj_statement_changed(damaged, position)
    check(fmt, seed, damaged, number, statement, f"byte {byte} inserted at {position}")


@pytest.mark.parametrize("fmt", FORMATS)
@given(seed=seeds, data=st.data())
def test_deleted_byte(fmt, seed, data):
    raw = clean(fmt, seed)[0]
    position = data.draw(st.integers(0, len(raw) - 1), label="position")
    damaged = raw[:position] + raw[position + 1:]
    neighbours = raw[max(position - 1, 0):position + 2]
    number = (raw[position] in NUMBER_CHARS and any(b in DIGITS for b in neighbours)) \
        if fmt in TEXT else fmt == "mat"
    statement = fmt == "obj" and obj_statement_changed(damaged, min(position, len(damaged) - 1))
    check(fmt, seed, damaged, number, statement, f"byte {position} deleted")


ENCODINGS = {
    "utf8-bom": lambda b: b"\xef\xbb\xbf" + b,
    "utf16": lambda b: b.decode().encode("utf-16"),
    "utf16-be": lambda b: b"\xfe\xff" + b.decode().encode("utf-16-be"),
    "utf32": lambda b: b.decode().encode("utf-32"),
    "crlf": lambda b: b.replace(b"\n", b"\r\n"),
    "cr": lambda b: b.replace(b"\n", b"\r"),
    "tabs": lambda b: b.replace(b" ", b"\t"),
}


@pytest.mark.parametrize("fmt", sorted(TEXT))
@given(seed=seeds, name=st.sampled_from(sorted(ENCODINGS)))
def test_re_encoding(fmt, seed, name):
    raw, ref = clean(fmt, seed)
    if fmt == "ply" and name.startswith("utf"):
        return  # PLY's magic line is ASCII by definition (the corpus has these cases)
    got = load(fmt, ENCODINGS[name](raw))
    assert got[0] == "mesh" and equal(got, ref), (name, got[:2])
    if fmt != "ply":
        assert "without a byte-order mark" in load(fmt, raw.decode().encode("utf-16-le"))[1]


# --------------------------------------------------------------------------- round trip


def coordinates(width: int):
    return st.floats(allow_nan=False, allow_infinity=False, width=width)


@st.composite
def meshes(draw, width: int = 64):
    n = draw(st.integers(3, 24))
    v = draw(hnp.arrays(np.float64, (n, 3), elements=coordinates(width)))
    m = draw(st.integers(1, 30))
    f = draw(hnp.arrays(np.int64, (m, 3), elements=st.integers(0, n - 1)))
    return v, f


@pytest.mark.parametrize("fmt", ["obj", "off", "ply", "ply-bin", "mat"])
@given(mesh=meshes())
def test_round_trip_is_exact(fmt, mesh):
    v, f = mesh
    path = SCRATCH / f"round{suffix(fmt)}"
    write(fmt, path, v, f)
    vertices, faces, _ = read_mesh_file(path)
    assert np.array_equal(vertices.view(np.int64), v.view(np.int64))
    assert np.array_equal(faces, f)


@given(binary=st.booleans(), mesh=meshes(width=32))
def test_stl_round_trip_welds_exactly(binary, mesh):
    v, f = mesh
    path = SCRATCH / "round.stl"
    write_stl(path, v, f, binary=binary)
    vertices, faces, notes = read_mesh_file(path)
    assert np.array_equal(vertices[faces], v[f])  # == : -0.0 and 0.0 weld (equal values)
    distinct = len(np.unique(v[f].reshape(-1, 3), axis=0))
    assert len(vertices) == distinct
    assert notes == (f"welded {3 * len(f)} corners into {distinct} vertices",)
