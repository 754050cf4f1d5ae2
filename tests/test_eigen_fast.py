"""The fast engine (band-by-band shift-invert) against the ARPACK/SuperLU baseline."""

import numpy as np
import pytest
import scipy.sparse as sp

import methods
from shaperep import eigen
from shaperep.fast_eigen import sliced_eigsh
from shaperep.mesh import load_mesh
from shaperep.pipeline import build_basis, scores


@pytest.fixture(scope="module")
def sphere():
    return load_mesh("procedural:bumpy-sphere:4")  # 2562 vertices


@pytest.fixture(scope="module")
def problem(sphere):
    method = methods.get("interpolated")
    stiffness, mass = method.build(sphere, **method.resolve({"alpha": 0.5}))
    return sp.csr_matrix(stiffness), sp.csr_matrix(mass)


@pytest.fixture(scope="module")
def baseline(problem):
    return eigen.solve_eigenbasis(*problem, 80, solver="arpack")


def test_default_solver_is_the_fast_engine():
    assert eigen.DEFAULT_SOLVER == "sliced"
    assert "arpack" in eigen.SOLVERS


@pytest.mark.parametrize("band", [12, 30, 80])
def test_bands_match_baseline_eigenvalues(problem, baseline, band):
    stiffness, mass = problem
    lam, phi = sliced_eigsh(stiffness, mass.diagonal(), 80, eigen.default_shift(stiffness, mass),
                            band=band)
    fast = eigen.finalise(stiffness, mass, lam, phi, "sliced", 0.0)
    ref = baseline.eigenvalues
    assert fast.k == 80
    assert abs(fast.eigenvalues[0]) < 1e-8 * ref[-1]  # the constant mode
    np.testing.assert_allclose(fast.eigenvalues[1:], ref[1:], rtol=1e-9, atol=0)
    assert fast.residual < 1e-8
    # same invariant subspace: |Φ_fastᵀ M Φ_ref| is orthogonal up to round-off
    overlap = fast.eigenvectors.T @ (mass @ baseline.eigenvectors)
    s = np.linalg.svd(overlap[:79, :79], compute_uv=False)
    assert s.min() > 1 - 1e-6


def test_default_path_reports_solver_and_matches(problem, baseline):
    fast = eigen.solve_eigenbasis(*problem, 80)
    assert fast.solver == "sliced"
    np.testing.assert_allclose(fast.eigenvalues[1:], baseline.eigenvalues[1:], rtol=1e-9)


def test_fast_and_baseline_give_the_same_mse(sphere):
    k = 60
    values = []
    for solver in ("arpack", "sliced"):
        basis = build_basis(sphere, "interpolated", k, {"alpha": 0.3}, solver)
        values.append(scores(sphere, basis, [k], "metric", "area")[k])
    assert values[0] > 0
    assert values[1] == pytest.approx(values[0], rel=1e-7)


def test_non_diagonal_mass_falls_back_to_baseline(sphere):
    method = methods.get("lbo")
    stiffness, mass = method.build(sphere, **method.resolve({"mass": "full"}))
    fast = eigen.solve_eigenbasis(stiffness, mass, 10, solver="sliced")
    ref = eigen.solve_eigenbasis(stiffness, mass, 10, solver="arpack")
    np.testing.assert_allclose(fast.eigenvalues[1:], ref.eigenvalues[1:], rtol=1e-10)


def test_subspace_alpha_search_few_solves_and_exact_winner(sphere):
    from shaperep.alpha_fast import search_alpha_subspace

    k = 40
    found = search_alpha_subspace(sphere, "interpolated", k)
    stages = [s.stage for s in found.samples]
    exact = [s for s in found.samples if s.stage != "approx"]
    assert 3 <= len(exact) <= 8
    assert stages.count("approx") >= 10
    assert found.mse == min(s.mse for s in exact)
    # the winner's error is exact: recompute it with the baseline solver
    basis = build_basis(sphere, "interpolated", k, {"alpha": found.alpha}, "arpack")
    assert scores(sphere, basis, [k], "metric", "area")[k] == pytest.approx(found.mse, rel=1e-7)
    # approximate samples follow the exact curve (Rayleigh–Ritz in one basis of k + margin)
    probe = next(s for s in found.samples if s.stage == "approx")
    basis = build_basis(sphere, "interpolated", k, {"alpha": probe.alpha}, "arpack")
    assert probe.mse == pytest.approx(scores(sphere, basis, [k], "metric", "area")[k], rel=0.25)


@pytest.fixture(scope="module")
def rr_bases(sphere):
    return {a: build_basis(sphere, "interpolated", 40, {"alpha": a}, "arpack")
            for a in (0.2, 0.25, 0.3)}


@pytest.mark.parametrize("projection", ["metric", "area-optimal", "unit-columns"])
@pytest.mark.parametrize("measure", ["area", "frobenius", "relative-area"])
def test_reduced_model_matches_exact_scores(sphere, rr_bases, projection, measure):
    """Reduced-coordinate error: exact at the anchors, close in between (interpolated)."""
    from shaperep.alpha_fast import ReducedModel

    k, method = 40, methods.get("interpolated")
    bases = rr_bases
    u, _ = np.linalg.qr(np.hstack([bases[0.2].eigenvectors, bases[0.3].eigenvectors]))
    stiffness = method.build(sphere, **method.resolve({"alpha": 0.0}))[0]
    model = ReducedModel(sphere, u, k, projection, measure, stiffness)
    for alpha, rel in ((0.2, 1e-10), (0.25, 2e-3), (0.3, 1e-10)):
        mass = method.build(sphere, **method.resolve({"alpha": alpha}))[1].diagonal()
        exact = scores(sphere, bases[alpha], [k], projection, measure)[k]
        assert model.error(mass) == pytest.approx(exact, rel=rel)


def test_reduced_model_with_alpha_dependent_stiffness(sphere):
    """equi-affine: the stiffness changes with α; projected per sample, exact at the anchor."""
    from shaperep.alpha_fast import ReducedModel

    k, method = 20, methods.get("equi-affine")
    basis = build_basis(sphere, "equi-affine", k, {"alpha": 0.4}, "arpack")
    stiffness, mass = method.build(sphere, **method.resolve({"alpha": 0.4}))
    model = ReducedModel(sphere, np.linalg.qr(basis.eigenvectors)[0], k, "metric", "area")
    value = model.error(sp.csr_matrix(mass).diagonal(), sp.csr_matrix(stiffness))
    assert value == pytest.approx(scores(sphere, basis, [k], "metric", "area")[k], rel=1e-8)
