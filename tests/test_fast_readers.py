"""The readers' vectorised fast paths against their line-by-line readers (the spec).

For OBJ, OFF and ASCII PLY, every file below is read twice: as shipped (fast path first) and
with the fast path switched off. The two must agree exactly — the same error message, or the
same vertices (bit for bit), faces, lines and notes — on clean files in several layouts
(comments, colours, polygons, blank lines, CRLF and lone-CR line ends, ``v/vt/vn`` corners,
extra PLY properties) and on 300 damaged copies of each (a byte flipped, inserted or deleted at
a seeded random place), which exercise the point where the fast path must give up. A third test
checks that the clean files do take the fast path (else the first two would test nothing).

The mesh validation's vectorised checks are compared the same way with what they replace:
:func:`~shaperep.geometry.repairs.vertex_fans` with libigl's ``is_vertex_manifold`` (bow-ties
included), :func:`~shaperep.geometry.repairs.row_keys` with ``np.unique(rows, axis=0)``.
"""

from __future__ import annotations

import numpy as np
import pytest
from corpus import sphere

from shaperep.geometry.readers import obj, off, ply
from shaperep.geometry.readers.text import ParseError
from shaperep.geometry.repairs import edges_and_fans, row_keys, vertex_fans

FAST = {obj: "_fast", off: "_fast", ply: "_ascii_fast"}


def _text(v: np.ndarray, f: np.ndarray, fmt: str) -> str:
    coords = [f"{x!r} {y!r} {z!r}" for x, y, z in v.tolist()]
    tris = [" ".join(map(str, t)) for t in f.tolist()]
    if fmt == "obj":
        return "\n".join(["# a comment", "mtllib my_file.mtl", *(f"v {c}" for c in coords),
                          "vt 0.5 0.5", "usemtl skin_1", "s off",
                          *(f"f {' '.join(f'{i + 1}/1' for i in t)}" for t in f.tolist())]) + "\n"
    if fmt == "obj-quads":
        quads = [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f.tolist()[2:]]
        return "\n".join([*(f"v {c}" for c in coords), "", *quads,
                          "f 1//1 2//1 3//1", "f 1/1/1 2/2/2 3/3/3"])
    if fmt == "off":
        return "\n".join(["OFF # header comment", f"{len(v)} {len(f)} 0", *coords, "",
                          *(f"3 {t}" for t in tris)]) + "\n"
    if fmt == "coff":
        return "\n".join(["COFF", f"{len(v)} {len(f)} 0", *(f"{c} 1 0 0 1" for c in coords),
                          *(f"3 {t} 255 0 0" for t in tris)]) + "\n"
    if fmt == "4off":
        return "\n".join(["4OFF", f"{len(v)} {len(f)}", *(f"{c} 2.0" for c in coords),
                          *(f"3 {t}" for t in tris)]) + "\r\n"
    header = ["ply", "format ascii 1.0", f"element vertex {len(v)}", "property float x",
              "property float y", "property float z", "property uchar red",
              f"element face {len(f)}", "property int flags",
              "property list uchar int vertex_indices", "property float quality",
              "element extra 1", "property int a", "end_header"]
    return "\r".join([*header, *(f"{c} 7" for c in coords),
                      *(f"1 3 {t} 0.5" for t in tris), "9"]) + "\r"


CLEAN = {fmt: _text(*sphere(1), fmt).encode() for fmt in
         ("obj", "obj-quads", "off", "coff", "4off", "ply")}
MODULE = {"obj": obj, "obj-quads": obj, "off": off, "coff": off, "4off": off, "ply": ply}


def _outcome(module, raw: bytes, fast: bool, monkeypatch) -> tuple:
    with monkeypatch.context() as m:
        if not fast:
            m.setattr(module, FAST[module], lambda *args: None)
        try:
            mesh = module.read(raw)
        except ParseError as exc:
            return ("error", str(exc))
    return ("mesh", mesh.vertices.dtype, mesh.vertices.tobytes(), mesh.sizes.tolist(),
            mesh.corners.tolist(), mesh.where.tolist(), mesh.unit, mesh.base, mesh.notes)


def _damaged(raw: bytes, seed: int) -> bytes:
    rng = np.random.default_rng(seed)
    at = int(rng.integers(len(raw)))
    kind = seed % 3
    if kind == 0:
        return raw[:at] + bytes([raw[at] ^ (1 << int(rng.integers(8)))]) + raw[at + 1:]
    if kind == 1:
        return raw[:at] + bytes([int(rng.choice(list(b"0.-+e/#_ \t\n\r\\x")))]) + raw[at:]
    return raw[:at] + raw[at + 1:]


@pytest.mark.parametrize("fmt", CLEAN)
def test_clean_files_take_the_fast_path(fmt, monkeypatch):
    module = MODULE[fmt]
    calls = []
    original = getattr(module, FAST[module])
    monkeypatch.setattr(module, FAST[module], lambda *a: calls.append(r := original(*a)) or r)
    module.read(CLEAN[fmt])
    assert calls and calls[0] is not None, f"{fmt}: the fast path gave up on a clean file"


@pytest.mark.parametrize("fmt", CLEAN)
def test_fast_path_equals_line_by_line_on_clean_files(fmt, monkeypatch):
    module = MODULE[fmt]
    fast = _outcome(module, CLEAN[fmt], True, monkeypatch)
    assert fast[0] == "mesh", fast
    assert fast == _outcome(module, CLEAN[fmt], False, monkeypatch)


@pytest.mark.parametrize("fmt", CLEAN)
def test_fast_path_equals_line_by_line_on_damaged_files(fmt, monkeypatch):
    module = MODULE[fmt]
    kinds = {"error": 0, "mesh": 0}
    for seed in range(300):
        raw = _damaged(CLEAN[fmt], seed)
        fast = _outcome(module, raw, True, monkeypatch)
        assert fast == _outcome(module, raw, False, monkeypatch), (seed, raw)
        kinds[fast[0]] += 1
    assert kinds["error"] > 30 and kinds["mesh"] > 30, kinds  # both outcomes exercised


def test_vertex_fans_is_libigls_vertex_manifold_check():
    """Fans match libigl's is_vertex_manifold; the edge counts of the same sort match
    np.unique over the sorted edge rows."""
    igl = pytest.importorskip("igl")
    v, f = sphere(2)
    tip = len(v)  # a bow-tie: a second cone glued to vertex 0 only
    cone = np.array([[0, tip, tip + 1], [0, tip + 1, tip + 2], [0, tip + 2, tip]])
    cases = [f, np.vstack([f, cone])]
    rng = np.random.default_rng(1)
    cases += [f[rng.random(len(f)) < 0.55] for _ in range(60)]  # open, split, pinched
    pinched = 0
    for faces in cases:
        n = int(faces.max()) + 1
        fans = vertex_fans(faces, n)
        edge_faces, same_fans = edges_and_fans(faces, n)
        edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]),
                        axis=1)
        assert np.array_equal(edge_faces, np.unique(edges, axis=0, return_counts=True)[1])
        assert np.array_equal(same_fans, fans)
        used = np.bincount(faces.ravel(), minlength=n) > 0
        assert np.array_equal((fans <= 1)[used], igl.is_vertex_manifold(faces).astype(bool)[used])
        assert (fans[used] >= 1).all() and (fans[~used] == 0).all()
        pinched += int((fans > 1).any())
    assert (vertex_fans(cases[1], tip + 3) > 1).sum() == 1  # vertex 0 only
    assert pinched > 10  # the random cases do contain bow-ties


def test_row_keys_sort_as_rows_do():
    rng = np.random.default_rng(2)
    rows = rng.integers(0, 6, size=(400, 3))  # 216 possible rows: many repeats
    keys = row_keys(rows)
    _, index, counts = np.unique(keys, return_index=True, return_counts=True)
    ref, ref_index, ref_counts = np.unique(rows, axis=0, return_index=True, return_counts=True)
    assert np.array_equal(rows[index], ref) and np.array_equal(index, ref_index)
    assert np.array_equal(counts, ref_counts) and counts.max() > 1
    big = np.array([[2**40, 1, 0], [2**40, 0, 5], [0, 2**40, 2**40]])  # too large to pack
    assert np.array_equal(np.argsort(row_keys(big), kind="stable"), [2, 1, 0])
