"""A real mesh codec on the rate–distortion axis: Google's Draco (through the optional
``DracoPy`` package, a dependency), beside the spectral codes of
:mod:`shaperep.spectral.compression`.

Draco quantises each coordinate to ``bits`` bits on the mesh's bounding cube, predicts the
quantised positions along the connectivity (parallelogram prediction) and entropy-codes the
residuals together with the connectivity (Edgebreaker). The rate is the size of the encoded
buffer in bits per vertex, **connectivity included**: Draco's decoder needs nothing else. A
spectral code's rate counts only its coefficients and side parameters; its decoder must
already hold the basis — of the shipped methods only the graph Laplacian's basis can be
rebuilt from the connectivity alone, every geometric basis (LBO, interpolated, …) needs the
geometry it is supposed to code. ``connectivity_bits`` estimates Draco's share of the
connectivity as the size of the same mesh at 1 bit per coordinate (what remains is the
geometry's rate, to compare with a spectral code that is sent the connectivity for free).

Draco reorders the vertices; the error is measured per original vertex against its decoded
position, found as the nearest decoded point (the decoded points are the quantisation grid's
points, and a vertex's own grid point is its nearest one).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from shaperep.geometry.mesh import Mesh
from shaperep.spectral.projection import MEASURES, Reconstruction

#: Draco's compression level (0 fastest … 10 smallest); 7 is its command-line default
COMPRESSION_LEVEL = 7


def available() -> bool:
    """Whether ``DracoPy`` is importable (a dependency; an environment built without it still
    runs, without Draco's rows)."""
    try:
        import DracoPy  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass(frozen=True)
class CodecPoint:
    """One quantisation level: its rate (bits per vertex, connectivity included), the
    encoded size and the connectivity estimate (bits), and its error per measure."""

    bits: int
    bits_per_vertex: float
    encoded_bits: int
    connectivity_bits: int
    errors: dict[str, float]


def encode(mesh: Mesh, bits: int, level: int = COMPRESSION_LEVEL) -> bytes:
    """The Draco buffer of ``mesh`` with ``bits`` bits per coordinate."""
    import DracoPy

    return DracoPy.encode(np.ascontiguousarray(mesh.vertices, dtype=np.float32),
                          np.ascontiguousarray(mesh.faces, dtype=np.uint32),
                          quantization_bits=int(bits), compression_level=int(level))


def decoded_positions(mesh: Mesh, buffer: bytes) -> np.ndarray:
    """The decoded position (n, 3) of each of ``mesh``'s vertices (in its own order)."""
    import DracoPy

    decoded = DracoPy.decode(buffer)
    points = np.asarray(decoded.points, dtype=np.float64).reshape(-1, 3)
    _, nearest = cKDTree(points).query(np.asarray(mesh.vertices))
    return points[nearest]


def draco_rate_distortion(mesh: Mesh, bits: Iterable[int], measures: Iterable[str],
                          level: int = COMPRESSION_LEVEL) -> list[CodecPoint]:
    """Rate and error of Draco at each quantisation level of ``bits`` (1–30)."""
    measures = list(measures)
    for measure in measures:
        if measure not in MEASURES:
            raise ValueError(f"unknown measure {measure!r}")
    n = mesh.n_vertices
    connectivity = 8 * len(encode(mesh, 1, level))
    points = []
    for b in sorted(set(int(b) for b in bits)):
        buffer = encode(mesh, b, level)
        x_hat = decoded_positions(mesh, buffer)
        rec = Reconstruction(0, x_hat, np.linalg.norm(mesh.vertices - x_hat, axis=1))
        points.append(CodecPoint(b, 8 * len(buffer) / n, 8 * len(buffer), connectivity,
                                 {m: rec.measure(m, mesh) for m in measures}))
    return points
