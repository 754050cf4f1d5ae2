"""MATLAB ``.mat`` meshes (read by scipy): ``V`` (n×3) and 1-based ``T`` (m×3), or a
TOSCA-style struct ``surface`` with fields ``X``, ``Y``, ``Z`` (n each) and ``TRIV`` (m×3).

Everything is checked before it is converted, each with its own message: a cell array, a
sparse matrix, a struct, text or complex numbers where numbers belong; V given as 3×n (the
transpose); a struct missing a field or with X, Y, Z of different lengths; T holding
non-integers, NaN, indices that do not fit, 0 (the file looks 0-based: MATLAB indices start
at 1) or indices beyond the vertex count. Anything scipy cannot read (MATLAB v7.3/HDF5 files,
a damaged file) is one line too, and so is a file that makes scipy crash or hang: scipy reads
in a forked child process (:func:`load_isolated`).
"""

from __future__ import annotations

import faulthandler
import io
import os
import pickle
import select
import signal
import time
import warnings

import numpy as np
import scipy.sparse

from shaperep.geometry.readers.polygons import RawMesh
from shaperep.geometry.readers.text import ParseError, count_note

#: Seconds scipy may take on one file before the child reading it is killed.
READ_TIMEOUT = 120.0


def read(raw: bytes) -> RawMesh:
    """Parse a ``.mat`` file's bytes (see the module docstring)."""
    data, messages = load_isolated(raw)
    notes = [f"MATLAB reader: {m}" for m in messages]
    keys = sorted(k for k in data if not k.startswith("__"))
    if "V" in data and "T" in data:
        vertices = _numeric(data["V"], "V")
        faces = _numeric(data["T"], "T")
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            hint = " (transposed? expected n×3)" if vertices.ndim == 2 and \
                vertices.shape[0] == 3 else ""
            raise ParseError(f"V must be n×3, got {_shape(vertices)}{hint}")
        if faces.ndim != 2 or faces.shape[1] != 3:
            hint = " (transposed? expected m×3)" if faces.ndim == 2 and \
                faces.shape[0] == 3 else ""
            raise ParseError(f"T must be m×3 (triangles), got {_shape(faces)}{hint}")
        where = "T"
    elif "surface" in data:
        vertices, faces = _tosca(data["surface"])
        where = "surface.TRIV"
    else:
        raise ParseError(f"MATLAB file has no V/T arrays and no 'surface' struct (found: "
                         f"{', '.join(keys) or 'no variables'})")
    corners = _indices(faces, len(vertices), where)
    return RawMesh(vertices.astype(np.float64), np.full(len(faces), 3, dtype=np.int64),
                   corners, np.arange(1, len(faces) + 1), unit=f"{where} row", base=1,
                   notes=notes)


def _loadmat(raw: bytes) -> tuple[dict, list[str]]:
    """scipy's loadmat on ``raw``: (variables, warning messages), or a ParseError."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            import scipy.io  # (here: 30–80 ms of import no other format needs)

            data = scipy.io.loadmat(io.BytesIO(raw), squeeze_me=False, struct_as_record=False)
    except NotImplementedError as exc:
        raise ParseError(f"cannot read this MATLAB file ({_first_line(exc)}; save it with "
                         "-v7 or older)") from None
    except Exception as exc:  # scipy raises many types on damaged files
        raise ParseError(f"not a readable MATLAB file ({type(exc).__name__}: "
                         f"{_first_line(exc)})") from None
    return data, [_first_line(w.message) for w in caught]


def load_isolated(raw: bytes, timeout: float = READ_TIMEOUT) -> tuple[dict, list[str]]:
    """:func:`_loadmat` in a forked child process where the OS has ``fork``.

    scipy's MAT reader dereferences the sizes a damaged file declares: a flipped bit in a
    type tag or in the complex flag ends the whole process with a segmentation fault (found
    by tests/test_fuzz_readers.py). In a child, a crash or a hang (killed after ``timeout``
    seconds) is one :class:`ParseError` line instead, and nothing else changes: the child
    sends back the variables (pickled) or the error message.
    """
    if not hasattr(os, "fork"):
        return _loadmat(raw)
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into the caller's code
        code = 0
        try:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's cleanup handler
            faulthandler.disable()  # a crash here must not print a traceback to the user
            quiet = os.open(os.devnull, os.O_WRONLY)
            os.dup2(quiet, 1)
            os.dup2(quiet, 2)
            os.close(read_end)
            try:
                result: tuple = ("ok", *_loadmat(raw))
            except ParseError as exc:
                result = ("error", str(exc))
            with os.fdopen(write_end, "wb") as fh:
                fh.write(pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL))
        except BaseException:
            code = 1
        finally:
            os._exit(code)
    os.close(write_end)
    chunks, deadline = [], time.monotonic() + timeout
    with os.fdopen(read_end, "rb") as fh:
        while True:
            ready, _, _ = select.select([fh], [], [], max(deadline - time.monotonic(), 0))
            if not ready:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                raise ParseError(f"scipy's MATLAB reader did not finish in {timeout:g} s "
                                 "(a damaged file?)")
            chunk = os.read(fh.fileno(), 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status) or not chunks:
        how = (f"signal {signal.Signals(os.WTERMSIG(status)).name}"
               if os.WIFSIGNALED(status) else f"exit status {os.WEXITSTATUS(status)}")
        raise ParseError(f"scipy's MATLAB reader crashed on this file ({how}): it is damaged "
                         "or not a MATLAB file")
    result = pickle.loads(b"".join(chunks))
    if result[0] == "error":
        raise ParseError(result[1])
    return result[1], result[2]


def _numeric(value, name: str) -> np.ndarray:
    """A dense real numeric array, or a ParseError saying what ``value`` is instead."""
    if scipy.sparse.issparse(value):
        raise ParseError(f"{name} is a sparse matrix; expected a dense numeric array "
                         f"(use full({name}) in MATLAB)")
    value = np.asarray(value)
    kind = value.dtype.kind
    if kind == "O":
        is_struct = value.size and all(hasattr(v, "_fieldnames") for v in value.flat)
        what = "a struct" if is_struct else "a cell array"
        raise ParseError(f"{name} is {what}; expected a numeric array")
    if kind in "US":
        raise ParseError(f"{name} is text; expected a numeric array")
    if kind == "c":
        raise ParseError(f"{name} holds complex numbers; expected real coordinates")
    if kind == "b":
        raise ParseError(f"{name} is a logical array; expected numbers")
    if kind == "V":
        raise ParseError(f"{name} is a struct array; expected a numeric array")
    if kind not in "iuf":
        raise ParseError(f"{name} has MATLAB type {value.dtype}; expected a numeric array")
    return value


def _tosca(surface) -> tuple[np.ndarray, np.ndarray]:
    s = np.asarray(surface)
    if s.dtype.kind != "O" or s.size != 1 or not hasattr(s.flat[0], "_fieldnames"):
        got = f"an array of {s.size} elements" if s.dtype.kind == "O" else f"type {s.dtype}"
        raise ParseError(f"'surface' must be one struct with fields X, Y, Z, TRIV, got {got}")
    s = s.flat[0]
    fields = list(s._fieldnames)
    missing = [f for f in ("X", "Y", "Z", "TRIV") if f not in fields]
    if missing:
        raise ParseError(f"the 'surface' struct has no field {', '.join(missing)} (fields: "
                         f"{', '.join(fields) or 'none'})")
    xyz = []
    for f in ("X", "Y", "Z"):
        a = _numeric(getattr(s, f), f"surface.{f}")
        if a.ndim > 2 or (a.ndim == 2 and min(a.shape) > 1):
            raise ParseError(f"surface.{f} must be a vector, got {_shape(a)}")
        xyz.append(a.reshape(-1))
    if len({len(a) for a in xyz}) != 1:
        raise ParseError(f"surface.X, Y, Z have different lengths "
                         f"({', '.join(str(len(a)) for a in xyz)})")
    faces = _numeric(s.TRIV, "surface.TRIV")
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise ParseError(f"surface.TRIV must be m×3 (triangles), got {_shape(faces)}")
    return np.column_stack(xyz), faces


def _indices(faces: np.ndarray, n: int, name: str) -> np.ndarray:
    """1-based MATLAB indices → flat 0-based int64, checked before any conversion."""
    if faces.size == 0:
        return np.zeros(0, dtype=np.int64)
    values = faces.astype(np.float64) if faces.dtype.kind == "f" else faces
    if values.dtype.kind == "f":
        if not np.isfinite(values).all():
            raise ParseError(f"{name} holds NaN or infinite values; expected integer indices")
        if (values != np.round(values)).any():
            bad = values[values != np.round(values)].flat[0]
            raise ParseError(f"{name} holds non-integer values (e.g. {bad:g}); expected integer "
                             "vertex indices")
    low, high = values.min(), values.max()
    if low == 0:
        raise ParseError(f"{name} looks 0-based (smallest index 0); .mat meshes use MATLAB's "
                         "1-based indices (add 1)")
    if low < 0 or high > n:
        bad = low if low < 0 else high
        raise ParseError(f"{name} has vertex index {bad:.0f} outside [1, {n}] (the file has "
                         f"{count_note(n, 'vertex', 'vertices')})")
    return values.astype(np.int64).reshape(-1) - 1


def _shape(a: np.ndarray) -> str:
    return "×".join(str(d) for d in a.shape) if a.ndim else "a scalar"


def _first_line(exc) -> str:
    text = str(exc).strip().splitlines()
    return " ".join(text[0].split())[:200] if text else type(exc).__name__
