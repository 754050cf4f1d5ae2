"""Spectral compression: quantised coefficients, their entropy-coded size and the resulting error.

The paper's motivation is compression (its refs. [4], [10]: Karni & Gotsman 2000): a mesh's
coordinates are sent as the k spectral coefficients C (k, 3) of a basis both sides know. Here
the coefficients are cut into bands of :data:`BAND` consecutive indices; each band gets one
uniform mid-tread scalar quantiser with step Δ = 2·max|c| / (2^b − 1) over the band (b bits
per coefficient), so the symbols q = round(c/Δ) lie in [−(2^b−1)/2, (2^b−1)/2]. The coded size
is estimated as the empirical entropy of each band's symbols (bits per symbol × symbols), plus
side information: one 32-bit step per band and :data:`PARAM_BITS` bits per tuned parameter of
the basis (``n_params``; 0 for the paper's methods). The rate is that size per vertex; the
distortion is the error of the reconstruction from the dequantised coefficients.

The basis itself is side information shared by encoder and decoder, as in the paper's
representation setting; of the shipped methods only the graph Laplacian's basis can be
rebuilt by a decoder from the connectivity alone (docs/beyond.md says so beside the figure).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from shaperep.geometry.mesh import Mesh
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.projection import MEASURES, Projector

BAND = 16
STEP_BITS = 32
PARAM_BITS = 32


@dataclass(frozen=True)
class RatePoint:
    """One (k, bits) point: its rate in bits per vertex and its error per measure."""

    k: int
    bits: int
    bits_per_vertex: float
    entropy_bits: float
    side_bits: float
    errors: dict[str, float]


def quantise(coefficients: np.ndarray, bits: int, band: int = BAND) -> tuple[np.ndarray,
                                                                            np.ndarray]:
    """Symbols (k, 3) int64 and the step of each band (n_bands,) of a uniform mid-tread
    quantiser with ``bits`` bits per coefficient; a band of zeros gets step 1 and symbols 0."""
    if bits < 1:
        raise ValueError(f"bits must be ≥ 1, got {bits}")
    k = coefficients.shape[0]
    levels = 2**bits - 1
    steps = []
    symbols = np.empty(coefficients.shape, dtype=np.int64)
    for start in range(0, k, band):
        block = coefficients[start:start + band]
        peak = float(np.abs(block).max())
        step = 2.0 * peak / levels if peak > 0 else 1.0
        symbols[start:start + band] = np.rint(block / step).astype(np.int64)
        steps.append(step)
    return symbols, np.array(steps)


def dequantise(symbols: np.ndarray, steps: np.ndarray, band: int = BAND) -> np.ndarray:
    return symbols * np.repeat(steps, band)[:symbols.shape[0], None]


def entropy_bits(symbols: np.ndarray, band: int = BAND) -> float:
    """Σ over bands of (symbols in the band) × (empirical entropy of the band's symbols)."""
    total = 0.0
    for start in range(0, symbols.shape[0], band):
        block = symbols[start:start + band].ravel()
        _, counts = np.unique(block, return_counts=True)
        p = counts / counts.sum()
        total += float(block.size * -(p * np.log2(p)).sum())
    return total


def rate_distortion(mesh: Mesh, basis: Eigenbasis, ks: Iterable[int], bits: Iterable[int],
                    projection: str, measures: Iterable[str], n_params: int = 0,
                    band: int = BAND) -> list[RatePoint]:
    """Rate and distortion of every (k, bits): the k-term coefficients of ``mesh``'s
    coordinates in ``basis`` (``projection``), quantised with ``bits`` bits per coefficient.
    """
    measures = list(measures)
    for measure in measures:
        if measure not in MEASURES:
            raise ValueError(f"unknown measure {measure!r}")
    projector = Projector(mesh, basis, projection)
    points = []
    for k in sorted(set(int(k) for k in ks)):
        coefficients = projector.coefficients(k)
        for b in sorted(set(int(b) for b in bits)):
            symbols, steps = quantise(coefficients, b, band)
            coded = entropy_bits(symbols, band)
            side = STEP_BITS * len(steps) + PARAM_BITS * n_params
            rec = projector.reconstruct_from(dequantise(symbols, steps, band))
            points.append(RatePoint(k, b, (coded + side) / mesh.n_vertices, coded, side,
                                    {m: rec.measure(m, mesh, projector.areas)
                                     for m in measures}))
    return points
