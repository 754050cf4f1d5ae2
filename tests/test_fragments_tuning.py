"""Fragment bases and tuned metrics (fitting/fragments.py, tuning.py): small procedural meshes,
deterministic.

Tolerances, and why:

* gradients with U = I (the reduced problem *is* the full one): relative error of the whole
  gradient vector against central differences with h = 1e-5 below 1e-6. Central differences
  are O(h²) ≈ 1e-10 relative here and round-off ε·f/h ≈ 1e-11; measured 1e-8 to 1e-9 (the
  eigen solves converge to ~1e-12). The test points are chosen with a clear gap λ_{k+1} − λ_k.
* the reduced gradient (U = exact eigenvectors at θ, p = 2k) against differences of the same
  reduced score: 1e-6 for the same reason; against the full score it is an approximation
  (the eigenvector sum is truncated at p): measured 8–12 % relative, asserted < 25 % and
  cosine > 0.95.
* equalities between bases (β = 0 vs interpolated, v = 0 vs LBO, one part vs global):
  1e-9 relative on errors (solver tolerance ~1e-12).
* seams: the mean area-weighted squared error on the blend zone (0 < max_p χ_p < 1) is at
  most 1.5 × the mean elsewhere (measured 0.89 on the sphere, 0.73 on the barbell); the
  Dirichlet energy of each χ_p is below half that of its part's indicator (measured ≤ 0.34).
"""

from __future__ import annotations

import numpy as np
import pytest

from shaperep.api import build_basis, score
from shaperep.fitting.fragments import fragment_basis
from shaperep.fitting.partition import partition, partition_of_unity
from shaperep.fitting.tuning import (
    ReducedScore,
    exact_score,
    hamiltonian,
    tune,
    tuned_conformal,
)
from shaperep.geometry.operators import cotan_stiffness, voronoi_areas
from shaperep.spectral.eigen import solve_eigenbasis

K = 20


def families(mesh):
    conformal = tuned_conformal(mesh, 5)
    theta_c = np.array([0.4, 0.3, -0.2, 0.1, 0.25, -0.15])
    ham = hamiltonian(mesh, K, 5)
    theta_h = np.array([0.3, 0.05, 0.5, 0.2, 0.4])
    return [(conformal, theta_c), (ham, theta_h)]


def exact(family, theta, x, objective, k=K):
    basis = solve_eigenbasis(*family.operators(theta), k + 1)
    return exact_score(family, theta, basis.eigenvectors[:, :k], x, objective), basis


def central_differences(fun, theta, h=1e-5):
    grad = np.zeros(len(theta))
    for t in range(len(theta)):
        e = np.zeros(len(theta))
        e[t] = h
        grad[t] = (fun(theta + e) - fun(theta - e)) / (2 * h)
    return grad


@pytest.mark.parametrize("objective", ["frobenius", "area"])
def test_gradient_full_problem_matches_finite_differences(sphere2, objective):
    x = sphere2.vertices
    for family, theta in families(sphere2):
        _, basis = exact(family, theta, x, objective)
        gap = basis.eigenvalues[K] - basis.eigenvalues[K - 1]
        assert gap > 1e-3 * basis.eigenvalues[K - 1]  # away from a crossing at k
        value, grad = ReducedScore(family, np.eye(sphere2.n_vertices), x, K, objective)(theta)
        assert value == pytest.approx(exact(family, theta, x, objective)[0], rel=1e-10)
        fd = central_differences(lambda t, f=family: exact(f, t, x, objective)[0], theta)
        assert np.linalg.norm(grad - fd) <= 1e-6 * np.linalg.norm(fd), family.kind


@pytest.mark.parametrize("objective", ["frobenius", "area"])
def test_reduced_gradient(sphere2, objective):
    x = sphere2.vertices
    for family, theta in families(sphere2):
        basis = solve_eigenbasis(*family.operators(theta), 2 * K)
        u, _ = np.linalg.qr(basis.eigenvectors)
        model = ReducedScore(family, u, x, K, objective)
        value, grad = model(theta)
        assert value == pytest.approx(exact(family, theta, x, objective)[0], rel=1e-9)
        fd_model = central_differences(lambda t, mdl=model: mdl(t)[0], theta)
        assert np.linalg.norm(grad - fd_model) <= 1e-6 * np.linalg.norm(fd_model)
        fd = central_differences(lambda t, f=family: exact(f, t, x, objective)[0], theta)
        assert np.linalg.norm(grad - fd) <= 0.25 * np.linalg.norm(fd)
        assert grad @ fd / (np.linalg.norm(grad) * np.linalg.norm(fd)) > 0.95


def test_tuned_conformal_beta_zero_is_interpolated(sphere3):
    family = tuned_conformal(sphere3, 4)
    for alpha in (0.0, 0.35, 1.0):
        stiffness, mass = family.operators(np.r_[alpha, np.zeros(4)])
        reference = build_basis(sphere3, "interpolated", 30, alpha=alpha)
        assert abs(mass - reference.mass).max() <= 1e-12 * reference.mass.diagonal().max()
        ours = solve_eigenbasis(stiffness, mass, 30)
        np.testing.assert_allclose(ours.eigenvalues, reference.eigenvalues, rtol=1e-9,
                                   atol=1e-12)
        value = exact_score(family, np.r_[alpha, np.zeros(4)], ours.eigenvectors,
                            sphere3.vertices, "frobenius")
        expected = score(sphere3, reference, 30, projection="metric", measure="frobenius") ** 2
        assert value == pytest.approx(expected, rel=1e-9)
    assert family.n_params == 5


def test_hamiltonian_zero_potential_is_lbo(sphere3):
    family = hamiltonian(sphere3, 30, 6)
    stiffness, mass = family.operators(np.zeros(family.n_params))
    reference = build_basis(sphere3, "lbo", 30)
    assert abs(stiffness - cotan_stiffness(sphere3)).max() == 0
    ours = solve_eigenbasis(stiffness, mass, 30)
    np.testing.assert_allclose(ours.eigenvalues, reference.eigenvalues, rtol=1e-9, atol=1e-12)
    value = exact_score(family, np.zeros(6), ours.eigenvectors, sphere3.vertices, "area")
    expected = score(sphere3, reference, 30, projection="area-optimal", measure="area")
    assert value == pytest.approx(expected, rel=1e-9)
    assert family.n_params == 6


def test_tuning_respects_bounds_and_nonnegative_potential(sphere3):
    x = sphere3.vertices
    family = hamiltonian(sphere3, 30, 6, gamma_max=1.0)
    assert np.all(family.potentials >= 0)
    result = tune(family, x, 30, objective="area", max_solves=3, radius=1.0)
    assert result.n_solves <= 3
    assert np.all(result.theta >= 0) and np.all(result.theta <= 1.0)
    assert np.all(family.potential(result.theta) >= 0)
    start = result.history[0]["value"]
    assert result.value <= start  # the best exactly evaluated point, never worse than θ0
    conformal = tuned_conformal(sphere3, 3, beta_max=0.5)
    result = tune(conformal, x, 30, max_solves=3)
    assert np.all(result.theta >= conformal.lower) and np.all(result.theta <= conformal.upper)
    assert result.value <= result.history[0]["value"]


def test_partition_of_unity_sums_to_one_and_is_smooth(barbell):
    labels = partition(barbell, 4)
    assert sorted(np.unique(labels)) == [0, 1, 2, 3]
    chi = partition_of_unity(barbell, labels, width=0.4)
    np.testing.assert_allclose(chi.sum(axis=1), 1.0, atol=1e-12)
    assert chi.min() >= 0
    w = cotan_stiffness(barbell)
    for p in range(4):
        indicator = (labels == p).astype(float)
        assert chi[:, p] @ w @ chi[:, p] < 0.5 * (indicator @ w @ indicator)
        assert np.mean(chi[labels == p, p] == 1.0) > 0.3  # exactly 1 deep inside its part
        assert np.any(chi[:, p] == 0)  # compact support


def test_one_part_is_the_global_basis(sphere3):
    k, alpha = 40, 0.5
    fb = fragment_basis(sphere3, k, 1, alpha=alpha, refine=False)
    reference = build_basis(sphere3, "interpolated", k, alpha=alpha)
    expected = score(sphere3, reference, k, projection="area-optimal", measure="area")
    assert fb.error(sphere3.vertices) == pytest.approx(expected, rel=1e-9)
    a = voronoi_areas(sphere3)
    phi = reference.eigenvectors
    inside = fb.orthonormal @ (fb.orthonormal.T @ (a[:, None] * phi))
    assert np.abs(inside - phi).max() <= 1e-8 * np.abs(phi).max()  # same span
    assert fb.projection == "area-optimal"


def test_greedy_allocation_sums_to_k_and_projection_is_exact_in_span(sphere3):
    x = sphere3.vertices
    fb = fragment_basis(sphere3, 60, 4, width=0.4, margin=0.0)
    assert fb.allocation().sum() == 60 == fb.k
    assert all(fb.allocation(j).sum() == j for j in (1, 17, 59))
    rows = fb.part_table(x)
    assert sum(r["k"] for r in rows) == 60
    assert sum(r["error_share"] for r in rows) == pytest.approx(1.0)
    coeffs = np.random.default_rng(3).standard_normal((60, 3))
    signal = fb.functions @ coeffs
    assert fb.error(signal) <= 1e-20 * fb.error(x)
    assert fb.error(signal, areas=voronoi_areas(sphere3) * 1.1) <= 1e-20 * fb.error(x)
    again = fragment_basis(sphere3, 60, 4, width=0.4, margin=0.0)
    np.testing.assert_array_equal(again.part_of, fb.part_of)  # deterministic


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
def test_no_seams(sphere3, barbell):
    for mesh in (sphere3, barbell):
        x = mesh.vertices
        a = voronoi_areas(mesh)
        fb = fragment_basis(mesh, 60, 4, width=0.4, margin=0.0)
        err2 = ((x - fb.reconstruct(x)) ** 2).sum(axis=1)
        blend = fb.chi.max(axis=1) < 1.0
        assert 0.1 < blend.mean() < 0.9
        mean_blend = a[blend] @ err2[blend] / a[blend].sum()
        mean_rest = a[~blend] @ err2[~blend] / a[~blend].sum()
        assert mean_blend <= 1.5 * mean_rest


def test_band_gradient_matches_finite_differences(sphere2):
    x = sphere2.vertices
    for family, theta in families(sphere2):
        basis = solve_eigenbasis(*family.operators(theta), 2 * K)
        u, _ = np.linalg.qr(basis.eigenvectors)
        model = ReducedScore(family, u, x, K, "frobenius", band=2)
        value, grad = model(theta)
        expected = np.mean([ReducedScore(family, u, x, kk)(theta)[0] for kk in range(18, 23)])
        assert value == pytest.approx(expected, rel=1e-12)
        fd = central_differences(lambda t, mdl=model: mdl(t)[0], theta)
        assert np.linalg.norm(grad - fd) <= 1e-6 * np.linalg.norm(fd)


def test_fragments_alpha_search_budget(sphere3):
    """The per-part α search's budget (alpha_grid, alpha_sweeps): the defaults (6, 1) are the
    search as before; (3, 0) — config/benchmark.yaml's — makes 33 local solves instead of 53
    on the 642-vertex sphere at k = 60 with 4 parts, for an area error 7.9 % higher (measured
    17 Dec 2026; the test allows 10 %)."""
    def fit(**budget):
        basis = build_basis(sphere3, "fragments", 60, params={"parts": 4, **budget})
        return basis.info["fit_solves"], score(sphere3, basis, 60, projection="area-optimal",
                                                measure="area")

    default, spelt, cheap = fit(), fit(alpha_grid=6, alpha_sweeps=1), fit(alpha_grid=3,
                                                                          alpha_sweeps=0)
    assert default == spelt and default[0] == 53
    assert cheap[0] == 33
    assert default[1] < cheap[1] <= 1.10 * default[1]
