"""Projection and error: exact cases, prefixes, invariances and the spectral bound."""

import numpy as np
import pytest

import methods
from shaperep.eigen import solve_eigenbasis
from shaperep.pipeline import build_basis, scores
from shaperep.projection import Projector

ALL = sorted(methods.registry())


@pytest.mark.parametrize("name", ALL)
def test_full_basis_reconstructs_exactly(name, sphere2):
    """k = n: every projection reproduces the coordinates (MSE → 0)."""
    basis = build_basis(sphere2, name, sphere2.n_vertices)
    for projection in ("metric", "area-optimal"):
        err = scores(sphere2, basis, [sphere2.n_vertices], projection, "area")
        assert err[sphere2.n_vertices] < 1e-20 * sphere2.total_area()


@pytest.mark.parametrize("name", ["lbo", "interpolated", "equi-affine"])
def test_prefix_equals_fresh_solve(name, sphere3):
    big = build_basis(sphere3, name, 60)
    small = build_basis(sphere3, name, 25)
    np.testing.assert_allclose(big.eigenvalues[:25], small.eigenvalues, rtol=1e-9,
                               atol=1e-12 * small.eigenvalues[-1])
    for projection in ("metric", "area-optimal"):
        a = scores(sphere3, big, [25], projection, "area")[25]
        b = scores(sphere3, small, [25], projection, "area")[25]
        assert a == pytest.approx(b, rel=1e-8)


def test_area_optimal_never_worse_than_metric_in_area_measure(sphere3):
    basis = build_basis(sphere3, "interpolated", 50, {"alpha": 0.7})
    for k in (10, 30, 50):
        metric = scores(sphere3, basis, [k], "metric", "area")[k]
        optimal = scores(sphere3, basis, [k], "area-optimal", "area")[k]
        assert optimal <= metric * (1 + 1e-12)


def test_metric_and_area_optimal_coincide_for_lbo(sphere3):
    basis = build_basis(sphere3, "lbo", 40)
    a = scores(sphere3, basis, [40], "metric", "area")[40]
    b = scores(sphere3, basis, [40], "area-optimal", "area")[40]
    assert a == pytest.approx(b, rel=1e-9)


def test_lbo_error_bound(sphere3):
    """MSE_k ≤ 2·Area/λ_{k+1} (Aflalo–Brezis–Kimmel: Σ‖∇x_c‖² = 2·Area)."""
    basis = build_basis(sphere3, "lbo", 61)
    projector = Projector(sphere3, basis, "metric")
    area = sphere3.total_area()
    for k in (5, 20, 60):
        assert projector.error(k, "area") <= 2 * area / basis.eigenvalues[k]


@pytest.mark.parametrize("name", ["scale-invariant", "interpolated", "curvedness"])
def test_scale_invariance(name, sphere3):
    """Scaling by β leaves the eigenvector directions unchanged; the area MSE scales as β⁴."""
    beta = 3.7
    scaled = sphere3.with_vertices(sphere3.vertices * beta)
    params = {} if name == "scale-invariant" else {"alpha": 0.6}
    a, b = build_basis(sphere3, name, 30, params), build_basis(scaled, name, 30, params)
    cos = np.abs(np.sum(a.eigenvectors * b.eigenvectors, axis=0)) / (
        np.linalg.norm(a.eigenvectors, axis=0) * np.linalg.norm(b.eigenvectors, axis=0))
    assert cos.min() > 1 - 1e-8
    ea = scores(sphere3, a, [30], "metric", "area")[30]
    eb = scores(scaled, b, [30], "metric", "area")[30]
    assert eb / ea == pytest.approx(beta**4, rel=1e-8)


@pytest.mark.parametrize("name", ALL)
def test_rigid_motion_invariance(name, sphere3):
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moved = sphere3.with_vertices(sphere3.vertices @ q.T + np.array([5.0, -2.0, 1.0]))
    a, b = build_basis(sphere3, name, 30), build_basis(moved, name, 30)
    for projection in ("metric", "area-optimal"):
        ea = scores(sphere3, a, [30], projection, "area")[30]
        eb = scores(moved, b, [30], projection, "area")[30]
        assert eb == pytest.approx(ea, rel=1e-6)


def test_measures_agree_with_their_definitions(sphere3):
    basis = solve_eigenbasis(*methods.get("lbo").build(sphere3), 20)
    rec = Projector(sphere3, basis).reconstruct(20)
    err2 = ((sphere3.vertices - rec.reconstructed) ** 2).sum(axis=1)
    from shaperep.operators import voronoi_areas

    areas = voronoi_areas(sphere3)
    assert rec.measure("area", sphere3) == pytest.approx(areas @ err2, rel=1e-12)
    assert rec.measure("frobenius", sphere3) == pytest.approx(np.sqrt(err2.sum()), rel=1e-12)
    assert rec.measure("sum-squared", sphere3) == pytest.approx(err2.sum(), rel=1e-12)
