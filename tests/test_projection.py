"""Projection and error: exact cases, prefixes, the spectral bound and the measures."""

import itertools

import numpy as np
import pytest

from shaperep import registry
from shaperep.geometry.operators import voronoi_areas
from shaperep.spectral.eigen import solve_eigenbasis
from shaperep.spectral.projection import Projector

#: methods with an operator (a fitted method's prefix is the smoothest part of its fit at k,
#: not a fit at the smaller k: docs/beyond.md)
NAMES = [name for name in registry.names() if registry.get(name).operator is not None]


def _basis(mesh, name, k, **params):
    method = registry.get(name)
    return solve_eigenbasis(*method.build(mesh, **{**method.example, **params}), k)


@pytest.mark.parametrize("name", NAMES)
def test_prefix_equals_fresh_solve(name, sphere3):
    """A basis of size 60 serves k = 25: same eigenvalues and the same errors as a fresh
    solve of size 25 (compared through scores, not raw eigenvector columns)."""
    big, small = _basis(sphere3, name, 60), _basis(sphere3, name, 25)
    np.testing.assert_allclose(big.eigenvalues[:25], small.eigenvalues, rtol=1e-9,
                               atol=1e-12 * small.eigenvalues[-1])
    for projection in ("metric", "area-optimal"):
        a = Projector(sphere3, big, projection).error(25, "area")
        b = Projector(sphere3, small, projection).error(25, "area")
        assert a == pytest.approx(b, rel=1e-8)


def test_area_optimal_never_worse_than_metric_in_area_measure(sphere3):
    basis = _basis(sphere3, "interpolated", 50, alpha=0.7)
    projector = {p: Projector(sphere3, basis, p) for p in ("metric", "area-optimal")}
    for k in (10, 30, 50):
        metric = projector["metric"].error(k, "area")
        optimal = projector["area-optimal"].error(k, "area")
        assert optimal <= metric * (1 + 1e-12)
        assert optimal < metric  # the conformal mass differs from the area: a real gain


def test_metric_and_area_optimal_coincide_for_lbo(sphere3):
    """The LBO mass is the area itself, so both projections are the same least squares."""
    basis = _basis(sphere3, "lbo", 40)
    a = Projector(sphere3, basis, "metric").error(40, "area")
    b = Projector(sphere3, basis, "area-optimal").error(40, "area")
    assert a == pytest.approx(b, rel=1e-9)


def test_lbo_error_bound(sphere3):
    """MSE_k ≤ 2·Area/λ_{k+1} (Aflalo–Brezis–Kimmel: Σ‖∇x_c‖² = 2·Area)."""
    basis = _basis(sphere3, "lbo", 61)
    projector = Projector(sphere3, basis, "metric")
    area = sphere3.total_area()
    for k in (5, 20, 60):
        assert projector.error(k, "area") <= 2 * area / basis.eigenvalues[k]


def test_error_decreases_with_k(sphere3):
    basis = _basis(sphere3, "lbo", 60)
    projector = Projector(sphere3, basis, "metric")
    errors = [projector.error(k, "area") for k in (5, 10, 20, 40, 60)]
    assert all(b < a for a, b in itertools.pairwise(errors))


def test_signal_in_the_span_is_reconstructed_exactly(sphere3):
    """Coordinates replaced by a combination of the first 10 eigenvectors: zero error at
    k = 10 under the metric projection."""
    basis = _basis(sphere3, "lbo", 20)
    coeffs = np.random.default_rng(4).normal(size=(10, 3))
    signal = sphere3.with_vertices(basis.eigenvectors[:, :10] @ coeffs)
    rec = Projector(signal, basis, "metric").reconstruct(10)
    np.testing.assert_allclose(rec.reconstructed, signal.vertices, atol=1e-10)


def test_measures_agree_with_their_definitions(sphere3):
    basis = _basis(sphere3, "lbo", 20)
    rec = Projector(sphere3, basis).reconstruct(20)
    err2 = ((sphere3.vertices - rec.reconstructed) ** 2).sum(axis=1)
    areas = voronoi_areas(sphere3)
    assert rec.measure("area", sphere3) == pytest.approx(areas @ err2, rel=1e-12)
    assert rec.measure("frobenius", sphere3) == pytest.approx(np.sqrt(err2.sum()), rel=1e-12)
    assert rec.measure("sum-squared", sphere3) == pytest.approx(err2.sum(), rel=1e-12)
    centroid = areas @ sphere3.vertices / areas.sum()
    spread = areas @ ((sphere3.vertices - centroid) ** 2).sum(axis=1)
    assert rec.measure("relative-area", sphere3) == pytest.approx(areas @ err2 / spread,
                                                                  rel=1e-12)
