"""The readers give exactly the file's geometry or one clear error: encodings and line ends do
not change the arrays, polygons are split inside themselves, OFF variants are read as their
spec says, PLY layouts and STL welding are exact, .mat variants and paths are refused with
what they are. (The CLI-level outcome of each hostile input is in tests/corpus.py.)"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from corpus import l_prism, quad_cube, sphere, write_obj, write_off, write_ply, write_stl

from shaperep.cli import main
from shaperep.errors import MeshError, ShapeRepError
from shaperep.geometry import catalog
from shaperep.geometry.readers import read_mesh_file
from shaperep.geometry.readers.polygons import ear_clip
from shaperep.geometry.sources import load_mesh
from shaperep.geometry.validation import MeshWarning

V, F = sphere()


def read(path: Path):
    return read_mesh_file(path)


def same(a, b) -> bool:
    """Bit-exact vertices, equal faces."""
    return (a[0].shape == b[0].shape and np.array_equal(a[0].view(np.int64), b[0].view(np.int64))
            and np.array_equal(a[1], b[1]))


def error_of(path: Path) -> str:
    with pytest.raises(MeshError) as info:
        read_mesh_file(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    return message


def write(path: Path, data: bytes | str) -> Path:
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


# --------------------------------------------------------------------------- encodings


@pytest.mark.parametrize("writer", [write_obj, write_off, write_ply, write_stl],
                         ids=["obj", "off", "ply", "stl"])
@pytest.mark.parametrize("change", [
    lambda b: b"\xef\xbb\xbf" + b,
    lambda b: b.decode().encode("utf-16"),
    lambda b: b"\xfe\xff" + b.decode().encode("utf-16-be"),
    lambda b: b.decode().encode("utf-32"),
    lambda b: b.replace(b"\n", b"\r\n"),
    lambda b: b.replace(b"\n", b"\r"),
    lambda b: b.replace(b" ", b" \t "),
    lambda b: b.replace(b"\n", b"   \n"),
], ids=["utf8-bom", "utf16-le", "utf16-be", "utf32", "crlf", "cr", "tabs", "trailing-space"])
def test_encodings_and_line_ends_give_the_same_arrays(tmp_path, writer, change):
    suffix = writer.__name__[-3:]
    clean = read(writer(tmp_path / f"clean.{suffix}", V, F))
    data = change((tmp_path / f"clean.{suffix}").read_bytes())
    if suffix == "ply" and not data.startswith(b"ply"):
        pytest.skip("PLY's magic line is ASCII bytes by definition")
    assert same(read(write(tmp_path / f"changed.{suffix}", data)), clean)


def test_latin1_comment_is_harmless_but_a_damaged_number_is_an_error(tmp_path):
    clean = read(write_obj(tmp_path / "c.obj", V, F))
    text = (tmp_path / "c.obj").read_bytes()
    assert same(read(write(tmp_path / "l.obj", "# créé\n".encode("latin-1") + text)), clean)
    damaged = text.replace(b"v ", b"v \xe9", 1)
    assert "cannot read vertex coordinates" in error_of(write(tmp_path / "d.obj", damaged))


@pytest.mark.parametrize("token, problem", [
    ("١", "cannot read"), ("1_0", "cannot read"), ("0x10", "cannot read"),
    ("1\x0c", "control character"), ("1\x0b", "control character")])
def test_numbers_are_ascii_and_strict(tmp_path, token, problem):
    path = write(tmp_path / "n.obj", f"v 0 0 0\nv 1 0 0\nv 0 1 {token}\nf 1 2 3\n")
    assert problem in error_of(path)


def test_utf16_without_bom_and_binary_are_refused(tmp_path):
    text = (write_obj(tmp_path / "c.obj", V, F)).read_text()
    assert "without a byte-order mark" in error_of(
        write(tmp_path / "u.obj", text.encode("utf-16-le")))
    assert "NUL bytes" in error_of(write(tmp_path / "b.off", b"OFF\n3 1 0\n\0\0\0"))


# --------------------------------------------------------------------------- OBJ


def test_obj_corner_forms_and_relative_indices_are_the_same_faces(tmp_path):
    base = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\n"
    forms = ["f 1 2 3\nf 1 4 2\n", "f 1/1 2/1 3/1\nf 1/1/1 4/1/1 2/1/1\n",
             "f 1//1 2//1 3//1\nf -4//1 -1//1 -3//1\n", "f -4 -3 -2\nf 1 \\\n 4 2\n"]
    results = [read(write(tmp_path / f"{i}.obj", base + f)) for i, f in enumerate(forms)]
    assert all(same(r, results[0]) for r in results)
    assert results[0][1].tolist() == [[0, 1, 2], [0, 3, 1]]


@pytest.mark.parametrize("body, problem", [
    ("f 1 2 0", "vertex index 0 (OBJ indices start at 1)"),
    ("f 1 2 -9", "relative vertex index -9 points before the first vertex"),
    ("f 1 2 4", "vertex index 4 outside [1, 3]"),
    ("f 1 2 99999999999999999999", "does not fit a 64-bit integer"),
    ("f 1/2/3/4 2 3", "cannot read face indices"),
    ("f 1 2", "a face needs at least 3 vertex indices"),
    ("v 1 2 3 2\nf 1 2 3", "line 4: a vertex with 4 values"),
    ("1 2 3", "a line starts with a number"),
])
def test_obj_face_errors_name_the_line(tmp_path, body, problem):
    path = write(tmp_path / "e.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + body + "\n")
    assert problem in error_of(path)


def test_obj_vertex_layouts(tmp_path):
    plain = read(write(tmp_path / "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"))
    for name, rows in (("w", " 1"), ("rgb", " 0.5 0.5 0.5")):
        text = "".join(f"v {c}{rows}\n" for c in ("0 0 0", "1 0 0", "0 1 0")) + "f 1 2 3\n"
        assert same(read(write(tmp_path / f"{name}.obj", text)), plain)
    assert "vertex weight w = 2" in error_of(
        write(tmp_path / "w2.obj", "v 0 0 0 2\nv 1 0 0 2\nv 0 1 0 2\nf 1 2 3\n"))


# --------------------------------------------------------------------------- polygons


def _areas(v, f):
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]),
                                axis=1)


def test_non_convex_polygons_are_split_inside_themselves(tmp_path):
    """The L-shaped caps of the prism: 4 triangles of total area 3 each, all facing like the
    polygon (a fan from corner 0 would fold over the notch)."""
    v, faces = l_prism()
    text = "".join(f"v {x} {y} {z}\n" for x, y, z in v)
    text += "".join("f " + " ".join(str(i + 1) for i in face) + "\n" for face in faces)
    vertices, tris, notes = read(write(tmp_path / "l.obj", text))
    caps = tris[:8]
    normals = np.cross(vertices[caps[:, 1]] - vertices[caps[:, 0]],
                       vertices[caps[:, 2]] - vertices[caps[:, 0]])
    assert (normals[:4, 2] < 0).all() and (normals[4:, 2] > 0).all()
    assert _areas(vertices, caps[:4]).sum() == pytest.approx(3.0)
    assert _areas(vertices, caps[4:]).sum() == pytest.approx(3.0)
    assert notes == ("split 8 polygons (4 to 6 corners) into triangles in their best-fit "
                     "planes (20 faces in all)",)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)
        mesh = load_mesh(tmp_path / "l.obj")  # a closed, valid mesh once split properly
    assert mesh.total_area() == pytest.approx(2 * 3.0 + 1.5 * 8.0)


@pytest.mark.parametrize("reflex", range(4))
def test_a_quad_with_a_reflex_corner_is_split_from_it(reflex):
    arrow = np.array([[0, 0, 0], [2, 1, 0], [0, 2, 0], [1, 1, 0]], dtype=float)
    arrow = np.roll(arrow, reflex, axis=0)
    from shaperep.geometry.readers.polygons import triangulate

    tris, _ = triangulate(arrow, np.array([4]), np.arange(4), np.array([1]))
    assert _areas(arrow, tris).sum() == pytest.approx(1.0)  # the arrow's area


def test_ear_clipping_matches_the_polygon_area():
    rng = np.random.default_rng(5)
    for k in (5, 8, 13, 40):
        t = np.sort(rng.uniform(0, 2 * np.pi, k))
        r = rng.uniform(0.3, 1.0, k)  # a star-shaped (non-convex) polygon, tilted in 3-D
        pts = np.column_stack([r * np.cos(t), r * np.sin(t), np.zeros(k)])
        pts = pts @ np.linalg.qr(rng.standard_normal((3, 3)))[0]
        tris, dev = ear_clip(pts)
        shoelace = 0.5 * abs(np.sum(r * np.roll(r, -1) * np.sin(np.roll(t, -1) - t)))
        assert len(tris) == k - 2 and dev < 1e-9
        assert _areas(pts, tris).sum() == pytest.approx(shoelace)


def test_convex_quads_keep_the_fan_and_bent_ones_are_announced(tmp_path):
    v, faces = quad_cube()
    _, tris, notes = read(write(tmp_path / "c.obj", "".join(f"v {x} {y} {z}\n" for x, y, z in v)
                                + "".join("f " + " ".join(str(i + 1) for i in f) + "\n"
                                          for f in faces)))
    assert tris[:2].tolist() == [[0, 2, 3], [0, 3, 1]]
    assert "not planar" not in notes[0]
    bent, faces = quad_cube(0.2)
    _, _, notes = read(write(tmp_path / "b.obj", "".join(f"v {x} {y} {z}\n" for x, y, z in bent)
                             + "".join("f " + " ".join(str(i + 1) for i in f) + "\n"
                                       for f in faces)))
    assert "; 3 not planar (corners up to" in notes[0]


@pytest.mark.parametrize("coords, problem", [
    ("0 0 0\nv 1 1 0\nv 1 0 0\nv 0 1 0", "no area in its plane"),
    ("0 0 0\nv 2 2 0\nv 2 0 0\nv 0 1 0", "crosses itself"),
    ("0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0", "no area in its plane"),
])
def test_degenerate_polygons_are_refused(tmp_path, coords, problem):
    assert problem in error_of(write(tmp_path / "p.obj", f"v {coords}\nf 1 2 3 4\n"))


# --------------------------------------------------------------------------- OFF


def _off_lines(tmp_path):
    return write_off(tmp_path / "c.off", V, F).read_text().splitlines()


@pytest.mark.parametrize("keyword, extra, w", [
    ("COFF", " 255 0 0 255", 1), ("COFF", " 1 0.5 0", 1), ("NOFF", " 0 0 1", 1),
    ("STOFF", " 0.5 0.25", 1), ("CNOFF", " 0 0 1 1 0 0 1", 1),
    ("STCNOFF", " 0 0 1 1 0 0 0.5 0.5", 1), ("4OFF", "", 4), ("nOFF", "", 1),
    ("4nOFF", "", 8)])
def test_off_variants_are_read_as_the_spec_says(tmp_path, keyword, extra, w):
    lines = _off_lines(tmp_path)
    clean = read(tmp_path / "c.off")
    rows = []
    for row in lines[2:44]:
        if "4" in keyword:
            row = " ".join([*(repr(float(t) * w) for t in row.split()), repr(float(w))])
        rows.append(row + extra)
    head = [keyword, *(["3"] if keyword.endswith("nOFF") else []), lines[1]]
    got = read(write(tmp_path / "v.off", "\n".join(head + rows + lines[44:]) + "\n"))
    assert same(got, clean)


def test_off_face_colours_and_optional_keyword(tmp_path):
    lines = _off_lines(tmp_path)
    clean = read(tmp_path / "c.off")
    coloured = lines[:44] + [f"{row} 0.1 0.2 0.3 1" for row in lines[44:]]
    assert same(read(write(tmp_path / "fc.off", "\n".join(coloured) + "\n")), clean)
    assert same(read(write(tmp_path / "nk.off", "\n".join(lines[1:]) + "\n")), clean)
    inline = [f"OFF {lines[1]}", *lines[2:]]
    assert same(read(write(tmp_path / "in.off", "\n".join(inline) + "\n")), clean)


@pytest.mark.parametrize("head, problem", [
    ("OFF\n42 79 0", "1 more data lines after them"),
    ("OFF\n41 81 0", "does the header declare fewer vertices (41)"),
    ("OFF\n43 79 0", "does the header declare more vertices"),
    ("OFF\n42 81 0", "file ends after 42 vertices and 80 faces"),
    ("OFF\n-1 80 0", "negative counts"),
    ("COFF\n42 80 0", "a vertex of COFF has 6 or 7 values"),
    ("N4OFF\n42 80 0", "normals of homogeneous"),
    ("4NOFF\n42 80 0", "not an OFF file"),
    ("nOFF\n4\n42 80 0", "dimension 4"),
    ("OFFX\n42 80 0", "not an OFF file"),
    ("OFF BINARY\n42 80 0", "binary OFF files are not supported"),
])
def test_off_header_body_mismatches_are_errors(tmp_path, head, problem):
    lines = _off_lines(tmp_path)
    path = write(tmp_path / "m.off", head + "\n" + "\n".join(lines[2:]) + "\n")
    assert problem in error_of(path)


# --------------------------------------------------------------------------- PLY


def _ply(header: list[str], body: list[str]) -> str:
    return "\n".join(["ply", "format ascii 1.0", *header, "end_header", *body]) + "\n"


def test_ply_layouts_give_the_same_arrays(tmp_path):
    clean = read(write_ply(tmp_path / "c.ply", V, F))
    vert = [f"element vertex {len(V)}", "property double x", "property double y",
            "property double z"]
    rows = [" ".join(repr(float(c)) for c in row) for row in V]
    faces = [f"3 {a} {b} {c}" for a, b, c in F]
    variants = {
        "vertex_index": ([*vert, f"element face {len(F)}",
                          "property list uchar int vertex_index"], rows + faces),
        "list-first": ([*vert, f"element face {len(F)}", "property list uchar float uv",
                        "property list uchar int vertex_indices", "property int tag"],
                       rows + [f"2 0.5 0.5 {f} 9" for f in faces]),
        "face-first": ([f"element face {len(F)}", "property list int uint vertex_indices",
                        *vert, "element edge 1", "property int a", "property int b"],
                       faces + rows + ["0 1"]),
        "extra-props": (["comment x", *vert[:2], "property uchar red", *vert[2:],
                         "obj_info y", f"element face {len(F)}",
                         "property list uchar int vertex_indices"],
                        [" ".join([*r.split()[:1], "7", *r.split()[1:]]) for r in rows]
                        + faces),
    }
    for name, (header, body) in variants.items():
        assert same(read(write(tmp_path / f"{name}.ply", _ply(header, body))), clean), name


def test_binary_ply_with_mixed_face_sizes_and_both_byte_orders(tmp_path):
    quads = np.array([[0, 1, 2, 3]])
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 2, 0]], float)
    results = []
    for order, tag in (("<", "little"), (">", "big")):
        header = (f"ply\nformat binary_{tag}_endian 1.0\nelement vertex 5\nproperty double x\n"
                  "property double y\nproperty double z\nelement face 2\n"
                  "property list uchar int vertex_indices\nend_header\n").encode()
        body = square.astype(order + "f8").tobytes() + bytes([4]) + quads.astype(
            order + "i4").tobytes() + bytes([3]) + np.array([3, 2, 4], order + "i4").tobytes()
        results.append(read(write(tmp_path / f"{tag}.ply", header + body)))
    assert same(results[0], results[1])
    assert results[0][1].tolist() == [[0, 1, 2], [0, 2, 3], [3, 2, 4]]


@pytest.mark.parametrize("header, body, problem", [
    (["element vertex -1"], [], "negative count (-1)"),
    (["element vertex 3", "property float x", "property float x"], [], "declared twice"),
    (["property float x"], [], "a property before any element"),
    (["element vertex 3", "property quad x"], [], "unknown property type 'quad'"),
    (["element vertex 3", "property float x", "property float y", "property float z",
      "element face 1", "property list float int vertex_indices"], [], "not an integer type"),
    (["element vertex 3", "property float x", "property float y", "property float z",
      "element tristrips 1", "property list int int vertex_indices"], [], "triangle strips"),
    (["element vertex 3", "property float x", "property float y", "property float z",
      "element face 1", "property list uchar int vertex_indices"],
     ["0 0 0", "1 0 0", "0 1 0", "3 0 1 2", "3 0 1 2"], "1 more data lines"),
    (["element vertex 3", "property float x", "property float y", "property float z",
      "element face 1", "property list uchar int vertex_indices"],
     ["0 0 0", "1 0 0", "0 1 0", "3 0 1 2 5"], "1 values more than the header"),
    (["element vertex 3", "property float x", "property float y", "property float z",
      "element face 1", "property list uchar int vertex_indices"],
     ["0 0 0", "1 0 0", "0 1 0", "3 0 1 99999999999999999999"], "does not fit"),
    (["bogus line"], [], "unknown header keyword"),
])
def test_ply_header_errors(tmp_path, header, body, problem):
    assert problem in error_of(write(tmp_path / "e.ply", _ply(header, body)))


def test_ply_version_and_magic(tmp_path):
    assert "PLY version 2.0" in error_of(write(tmp_path / "v.ply", "ply\nformat ascii 2.0\n"
                                               "element vertex 0\nend_header\n"))
    assert "no 'end_header'" in error_of(write(tmp_path / "h.ply", "ply\nformat ascii 1.0\n"))


# --------------------------------------------------------------------------- STL


@pytest.mark.parametrize("binary", [False, True])
def test_stl_welds_exactly_equal_corners_in_order_of_appearance(tmp_path, binary):
    v = V.astype(np.float32).astype(np.float64)  # binary STL stores float32
    vertices, faces, notes = read(write_stl(tmp_path / "s.stl", v, F, binary=binary))
    assert notes == ("welded 240 corners into 42 vertices",)
    assert np.array_equal(vertices[faces], v[F])  # every corner exactly where it was
    order = np.unique(F.ravel(), return_index=True)[1]
    assert np.array_equal(vertices, v[F.ravel()[np.sort(order)]])


def test_stl_near_corners_are_not_welded(tmp_path):
    v = V.copy()
    shifted = v[F].reshape(-1, 3)
    shifted[0] += 1e-9  # one corner of face 0, a hair away from its twins
    path = tmp_path / "near.stl"
    lines = ["solid s"]
    for tri in shifted.reshape(-1, 3, 3):
        lines += ["facet normal 0 0 0", "outer loop", *(f"vertex {x!r} {y!r} {z!r}"
                                                         for x, y, z in tri.tolist()),
                  "endloop", "endfacet"]
    write(path, "\n".join([*lines, "endsolid s"]) + "\n")
    assert read(path)[2] == ("welded 240 corners into 43 vertices",)


def test_stl_multiple_solids_and_keyword_case(tmp_path):
    text = write_stl(tmp_path / "a.stl", V, F).read_text()
    one = read(tmp_path / "a.stl")
    head, _, tail = text.partition("  facet")
    split = text.replace("endfacet\n  facet", "endfacet\nendsolid corpus\nsolid two\n  facet", 1)
    assert same(read(write(tmp_path / "two.stl", split)), one)
    assert same(read(write(tmp_path / "up.stl", text.upper())), one)
    assert head and tail


# --------------------------------------------------------------------------- MAT


def test_mat_variants_give_the_same_arrays(tmp_path):
    clean = read(write_obj(tmp_path / "c.obj", V, F))
    for name, variables in {
        "vt": {"V": V, "T": F + 1},
        "vt-int32": {"V": V, "T": (F + 1).astype(np.int32)},
        "tosca": {"surface": {"X": V[:, 0], "Y": V[:, 1], "Z": V[:, 2], "TRIV": F + 1.0}},
    }.items():
        scipy.io.savemat(tmp_path / f"{name}.mat", variables)
        assert same(read(tmp_path / f"{name}.mat"), clean), name


@pytest.mark.parametrize("variables, problem", [
    ({"V": V, "T": F}, "looks 0-based (smallest index 0)"),
    ({"V": V, "T": F - 1}, "outside [1, 42]"),
    ({"V": V, "T": F + 1.5}, "non-integer"),
    ({"V": V, "T": np.where(F == 0, np.nan, F + 1.0)}, "NaN or infinite"),
    ({"V": V, "T": (F + 1)[:, :2]}, "T must be m×3"),
    ({"V": V.astype(complex), "T": F + 1}, "complex"),
    ({"V": "text", "T": F + 1}, "text"),
    ({"V": {"a": 1}, "T": F + 1}, "a struct"),
    ({"surface": np.array([1, 2])}, "'surface' must be one struct"),
    ({"surface": {"X": V[:, 0], "Y": V[:, 1], "Z": V[:, :2], "TRIV": F + 1}},
     "surface.Z must be a vector"),
    ({"x": 1}, "no V/T arrays and no 'surface' struct (found: x)"),
])
def test_mat_errors(tmp_path, variables, problem):
    scipy.io.savemat(tmp_path / "e.mat", variables)
    assert problem in error_of(tmp_path / "e.mat")


def test_a_mat_file_that_crashes_scipy_is_one_line(tmp_path):
    """scipy segfaults on a V whose complex flag is set without an imaginary part; the read
    runs in a child process, so this is an error, not the end of the process."""
    scipy.io.savemat(tmp_path / "ok.mat", {"V": V, "T": F + 1})
    data = bytearray((tmp_path / "ok.mat").read_bytes())
    data[145] |= 0x08
    assert "crashed on this file (signal SIGSEGV)" in error_of(write(tmp_path / "c.mat",
                                                                     bytes(data)))


def test_a_hanging_mat_read_is_stopped(monkeypatch):
    from shaperep.geometry.readers import mat

    monkeypatch.setattr(mat, "_loadmat", lambda raw: __import__("time").sleep(30))
    with pytest.raises(Exception, match=r"did not finish in 0.5 s"):
        mat.load_isolated(b"", timeout=0.5)


def test_damaged_mat_is_one_line(tmp_path):
    scipy.io.savemat(tmp_path / "ok.mat", {"V": V, "T": F + 1})
    data = (tmp_path / "ok.mat").read_bytes()
    for cut in (130, 200, len(data) // 2, len(data) - 5):
        try:
            read(write(tmp_path / "cut.mat", data[:cut]))
        except MeshError as exc:
            assert "\n" not in str(exc)


# --------------------------------------------------------------------------- paths


def test_a_fifo_is_refused_without_opening_it(tmp_path):
    """In a real process with a timeout: opening a FIFO for reading would block forever."""
    os.mkfifo(tmp_path / "pipe.obj")
    proc = subprocess.run([sys.executable, "-m", "shaperep", "info", str(tmp_path / "pipe.obj")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.splitlines() == [
        f"shaperep: error: {tmp_path / 'pipe.obj'}: is a named pipe (FIFO), not a mesh file"]


def test_devices_are_refused(tmp_path):
    assert "character device" in error_of(Path("/dev/null"))


def test_an_unreadable_file_is_one_line(tmp_path, monkeypatch):
    path = write_obj(tmp_path / "secret.obj", V, F)
    if os.geteuid() == 0:  # root reads anything: simulate the refusal the kernel would give
        real_open = os.open

        def refuse(p, *args, **kwargs):
            if str(p) == str(path):
                raise PermissionError(13, "Permission denied")
            return real_open(p, *args, **kwargs)

        monkeypatch.setattr(os, "open", refuse)
    else:
        path.chmod(0)
    message = error_of(path)
    assert "permission denied (cannot read the file; mode" in message


def test_a_file_name_with_a_newline_gives_a_one_line_error(tmp_path):
    path = tmp_path / "two\nlines.obj"
    write(path, "v 0 0 0\n")
    with pytest.raises(ShapeRepError) as info:
        load_mesh(path)
    assert "\n" not in str(info.value) and "two\\nlines.obj" in str(info.value)


def test_a_file_name_with_a_newline_gives_one_cli_line(tmp_path, capfd):
    path = tmp_path / "two\nlines.obj"
    write(path, "v 0 0 0\n")
    assert main(["info", str(path)]) == 2
    assert len(capfd.readouterr().err.strip().splitlines()) == 1


def _small_registry_mesh(tmp_path, monkeypatch) -> str:
    name = catalog.registry_names()[0]
    mesh = write_obj(tmp_path / "registry_copy.obj", V, F)
    monkeypatch.setattr(catalog, "fetch_mesh", lambda n: (mesh, 1.0))
    return name


@pytest.mark.parametrize("kind", ["directory", "file"])
def test_a_path_shadowing_a_registry_name_is_named_and_the_registry_wins(tmp_path,
                                                                          monkeypatch, capfd,
                                                                          kind):
    name = _small_registry_mesh(tmp_path, monkeypatch)
    monkeypatch.chdir(tmp_path)
    (tmp_path / name).mkdir() if kind == "directory" else write(tmp_path / name, "v 0 0 0\n")
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert main(["info", name]) == 0
    out, err = capfd.readouterr()
    assert "n_vertices      42" in out
    (line,) = err.strip().splitlines()
    what = "a directory" if kind == "directory" else "a file without a mesh extension"
    assert line == (f"shaperep: warning: {name}: using the registry mesh {name!r}; the path "
                    f"{tmp_path / name} in the working directory is not a mesh file ({what}; "
                    "give a file path with a mesh extension to read a file)")


@pytest.mark.mirror
def test_the_real_horse_ref_with_a_folder_of_that_name(tmp_path, monkeypatch, mirror, capfd):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "horse_ref").mkdir()
    assert main(["info", "horse_ref", "--json"]) == 0
    out, err = capfd.readouterr()
    assert '"n_vertices": 8431' in out and "using the registry mesh 'horse_ref'" in err


def test_an_unknown_spec_says_what_was_looked_for(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(MeshError, match=r"no such path: looked for .*nothing_here"):
        load_mesh("nothing_here")
    with pytest.raises(MeshError, match="empty mesh spec"):
        load_mesh("")


# --------------------------------------------------------------------------- notes


def test_reading_notes_are_warned_and_kept_in_the_mesh(tmp_path):
    path = write_stl(tmp_path / "s.stl", V, F)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = load_mesh(path)
    assert mesh.notes[0] == "welded 240 corners into 42 vertices"
    assert next(str(w.message) for w in caught if issubclass(w.category, MeshWarning)) == \
        f"{path}: welded 240 corners into 42 vertices"
