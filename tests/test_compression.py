"""Rate–distortion: the quantiser, the entropy estimate, and one point of the horse's LBO curve
recomputed independently."""

from __future__ import annotations

import numpy as np
import pytest

from shaperep.harness.request import RunRequest
from shaperep.harness.run import solve
from shaperep.spectral.compression import (
    BAND,
    PARAM_BITS,
    STEP_BITS,
    dequantise,
    entropy_bits,
    quantise,
    rate_distortion,
)
from shaperep.spectral.projection import Projector


def test_quantiser_error_is_at_most_half_a_step():
    c = np.random.default_rng(1).normal(size=(40, 3)) * np.linspace(10, 0.1, 40)[:, None]
    for bits in (2, 5, 10):
        symbols, steps = quantise(c, bits)
        assert np.abs(symbols).max() <= (2**bits - 1) // 2 + 1
        err = np.abs(dequantise(symbols, steps) - c)
        assert np.all(err <= np.repeat(steps, BAND)[:40, None] / 2 * (1 + 1e-12))


def test_entropy_of_known_distributions():
    constant = np.zeros((16, 3), dtype=np.int64)
    assert entropy_bits(constant) == 0.0
    two = np.array([[0, 1, 0], [1, 0, 1]] * 8)  # 24 zeros, 24 ones in one band: 1 bit each
    assert entropy_bits(two) == pytest.approx(48.0)


def test_more_bits_less_error_more_rate(sphere3):
    basis = solve(RunRequest.create("procedural:bumpy-sphere:3", "lbo", 40), sphere3)
    points = rate_distortion(sphere3, basis, [40], [3, 6, 9, 12], "metric", ["area"])
    rates = [p.bits_per_vertex for p in points]
    errors = [p.errors["area"] for p in points]
    assert rates == sorted(rates) and errors == sorted(errors, reverse=True)
    exact = Projector(sphere3, basis).error(40, "area")
    assert errors[-1] == pytest.approx(exact, rel=1e-3)  # 12 bits: quantisation negligible


def test_tuned_parameters_count_in_the_rate(sphere3):
    basis = solve(RunRequest.create("procedural:bumpy-sphere:3", "lbo", 20), sphere3)
    plain, tuned = (rate_distortion(sphere3, basis, [20], [8], "metric", ["area"],
                                    n_params=n)[0] for n in (0, 31))
    extra = (tuned.bits_per_vertex - plain.bits_per_vertex) * sphere3.n_vertices
    assert extra == pytest.approx(31 * PARAM_BITS)


@pytest.mark.mirror
def test_horse_lbo_point_against_an_independent_computation(mirror):
    """LBO on the horse, k = 100, 8 bits per coefficient: rate and ∫|S−Ŝ|² da recomputed
    here from scratch (coefficients Φᵀ A X, per-band quantiser, histogram entropy)."""
    import shaperep
    from shaperep.geometry.operators import voronoi_areas

    horse = shaperep.load_mesh("horse_ref")
    basis = shaperep.build_basis(horse, "lbo", k=100)
    point = rate_distortion(horse, basis, [100], [8], "metric", ["area"])[0]
    phi, a, x = basis.eigenvectors, voronoi_areas(horse), horse.vertices
    c = phi.T @ (a[:, None] * x)  # the lumped Voronoi mass is the area
    bits, total, c_hat = 0.0, 0.0, np.empty_like(c)
    for start in range(0, 100, 16):
        block = c[start:start + 16]
        step = 2 * np.abs(block).max() / 255
        q = np.round(block / step)
        c_hat[start:start + 16] = q * step
        _, counts = np.unique(q, return_counts=True)
        p = counts / q.size
        bits += -(p * np.log2(p)).sum() * q.size
        total += STEP_BITS
    error = float(a @ ((x - phi @ c_hat) ** 2).sum(axis=1))
    assert point.bits_per_vertex == pytest.approx((bits + total) / horse.n_vertices, rel=1e-12)
    assert point.errors["area"] == pytest.approx(error, rel=1e-10)
    # the LBO mass is the area, so Φᵀ A X is the area-optimal choice: any quantised
    # coefficients do worse
    assert point.errors["area"] > shaperep.score(horse, basis)
