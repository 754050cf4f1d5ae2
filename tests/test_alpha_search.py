"""The α search: both engines find the minimum of the exact error curve with few solves, α*
is an exact sample, and the returned basis is the winning solve itself (never solved twice)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from shaperep import registry
from shaperep.harness.regression import SEARCHED_ERROR_RTOL
from shaperep.spectral.alpha import ANCHORS, DEFAULT_XTOL, MAX_REFINE, search_alpha
from shaperep.spectral.eigen import solve_eigenbasis
from shaperep.spectral.projection import Projector
from shaperep.spectral.reduced import ReducedModel


class CountingSolve:
    """``solve`` for the search that counts its calls (every call is a full eigen solve)."""

    def __init__(self, solver: str | None = None):
        self.calls, self.solver = 0, solver

    def __call__(self, stiffness, mass, k):
        self.calls += 1
        return solve_eigenbasis(stiffness, mass, k, self.solver)


def _build(mesh, name="interpolated", **params):
    method = registry.get(name)
    return lambda alpha: method.build(mesh, **{**params, "alpha": alpha})


def _exact_error(mesh, build, k, alpha, projection="metric", measure="area"):
    basis = solve_eigenbasis(*build(alpha), k, "arpack")
    return Projector(mesh, basis, projection).error(k, measure)


def test_exact_engine_on_a_small_mesh(sphere2):
    """162 vertices (dense): grid + Brent; α* within the tolerance of a fine exact grid."""
    solve = CountingSolve()
    build = _build(sphere2)
    found = search_alpha(sphere2, build, 15, projection="metric", measure="area", solve=solve,
                         xtol=5e-3)
    assert found.engine == "exact"
    assert solve.calls == found.n_solves == len(found.samples)
    assert found.mse == min(s.mse for s in found.samples)
    grid = np.linspace(0, 1, 101)
    reference = [_exact_error(sphere2, build, 15, a) for a in grid]
    # the search's minimum is within 0.1 % of the fine grid's (it is a local search on a
    # curve that may have several shallow minima)
    assert found.mse <= min(reference) * 1.001
    assert found.basis.k == 15
    assert Projector(sphere2, found.basis).error(15, "area") == pytest.approx(found.mse,
                                                                              rel=1e-12)


@pytest.fixture(scope="module")
def sphere4():
    from shaperep.geometry.sources import load_mesh

    return load_mesh("procedural:bumpy-sphere:4")  # 2562 vertices


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
def test_subspace_engine_few_solves_and_the_winner_is_returned(sphere4):
    k = 40
    solve = CountingSolve()
    build = _build(sphere4)
    found = search_alpha(sphere4, build, k, projection="metric", measure="area", solve=solve)
    assert found.engine == "subspace"
    assert solve.calls == found.n_solves <= len(ANCHORS) + MAX_REFINE
    assert found.n_approx >= 10
    exact = [s for s in found.samples if s.stage != "approx"]
    assert found.mse == min(s.mse for s in exact)
    assert any(s.alpha == found.alpha for s in exact)
    # the basis handed back is the winning exact solve (k columns), with its exact error
    assert found.basis.k == k
    assert Projector(sphere4, found.basis).error(k, "area") == pytest.approx(found.mse,
                                                                             rel=1e-12)
    # and that error is what the baseline solver gives at α*
    assert _exact_error(sphere4, build, k, found.alpha) == pytest.approx(found.mse, rel=1e-7)
    # approximate samples follow the exact curve (Rayleigh–Ritz in one basis of k + margin):
    # within 25 % anywhere on the curve (docs/performance.md measures 0.2–1.5 % near anchors)
    probe = next(s for s in found.samples if s.stage == "approx")
    assert probe.mse == pytest.approx(_exact_error(sphere4, build, k, probe.alpha), rel=0.25)


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
def test_subspace_alpha_matches_a_dense_exact_search(sphere4):
    """α* of the subspace search against the best of 41 exact solves on [0, 1]."""
    k = 40
    build = _build(sphere4)
    found = search_alpha(sphere4, build, k, projection="metric", measure="area",
                         solve=CountingSolve())
    grid = np.linspace(0, 1, 41)
    reference = [_exact_error(sphere4, build, k, a) for a in grid]
    # never worse than the 0.025-spaced exact grid by more than 0.5 % (its error between
    # grid points); usually better, because it refines near the minimum
    assert found.mse <= min(reference) * 1.005


@pytest.fixture(scope="module")
def rr_bases(sphere4):
    method = registry.get("interpolated")
    return {a: solve_eigenbasis(*method.build(sphere4, alpha=a), 40, "arpack")
            for a in (0.2, 0.25, 0.3)}


@pytest.mark.parametrize("projection", ["metric", "area-optimal", "unit-columns"])
@pytest.mark.parametrize("measure", ["area", "frobenius", "relative-area"])
def test_reduced_model_matches_exact_scores(sphere4, rr_bases, projection, measure):
    """Reduced-coordinate error: exact at the anchors (round-off), close in between (RR in the
    union of the two anchor bases; measured 5e-5…6e-4, asserted 2e-3)."""
    k, method = 40, registry.get("interpolated")
    u, _ = np.linalg.qr(np.hstack([rr_bases[0.2].eigenvectors, rr_bases[0.3].eigenvectors]))
    stiffness = method.build(sphere4, alpha=0.0)[0]
    model = ReducedModel(sphere4, u, k, projection, measure, stiffness)
    for alpha, rel in ((0.2, 1e-10), (0.25, 2e-3), (0.3, 1e-10)):
        mass = method.build(sphere4, alpha=alpha)[1].diagonal()
        exact = Projector(sphere4, rr_bases[alpha], projection).error(k, measure)
        assert model.error(mass) == pytest.approx(exact, rel=rel)


def test_reduced_model_with_alpha_dependent_stiffness(sphere4):
    """equi-affine: the stiffness changes with α; projected per sample, exact at the anchor."""
    k, method = 20, registry.get("equi-affine")
    stiffness, mass = method.build(sphere4, alpha=0.4)
    basis = solve_eigenbasis(stiffness, mass, k, "arpack")
    model = ReducedModel(sphere4, np.linalg.qr(basis.eigenvectors)[0], k, "metric", "area")
    value = model.error(sp.csr_matrix(mass).diagonal(), sp.csr_matrix(stiffness))
    assert value == pytest.approx(Projector(sphere4, basis).error(k, "area"), rel=1e-8)


def test_reduced_gram_by_syrk_equals_the_dense_product(sphere4):
    """Uᵀ diag(d) U from one SYRK (both triangles filled) equals the dense product to round-off,
    and its upper triangle is what eigh reads."""
    rng = np.random.default_rng(2)
    u = np.linalg.qr(rng.standard_normal((sphere4.n_vertices, 12)))[0]
    model = ReducedModel(sphere4, u, 5, "metric", "area")
    d = rng.random(sphere4.n_vertices) + 0.5
    dense = u.T @ (d[:, None] * u)
    np.testing.assert_allclose(model._gram(d), dense, rtol=0, atol=1e-13 * np.abs(dense).max())
    np.testing.assert_allclose(np.triu(model._gram_upper(d)), np.triu(dense), rtol=0,
                               atol=1e-13 * np.abs(dense).max())


# ---------------------------------------------------------------- the search's budget knobs
# (config alpha_search.anchors / .refines; docs/benchmark.md, "Cost of the whole benchmark")


def test_default_budget_is_the_five_anchor_search(sphere3):
    """The defaults (anchors 5, refines 5): on the 642-vertex sphere at k = 30 the exact solves,
    α* and its error recorded from the search with the pattern-search refine stage (18 Dec
    2026), and the same samples with the knobs spelt out."""
    build = _build(sphere3)
    found = search_alpha(sphere3, build, 30, projection="metric", measure="area",
                         solve=CountingSolve())
    spelt = search_alpha(sphere3, build, 30, projection="metric", measure="area",
                         solve=CountingSolve(), anchors=len(ANCHORS), refines=MAX_REFINE)
    assert found.engine == "subspace" and found.samples == spelt.samples
    exact = [(s.alpha, s.stage) for s in found.samples if s.stage != "approx"]
    assert [a for a, stage in exact if stage == "grid"] == list(ANCHORS)
    # the approximate minimiser, the neighbour below (better), the next one below (worse)
    assert [stage for _, stage in exact] == ["grid"] * 5 + ["refine"] * 3
    assert found.n_approx == 13  # 8 on the bracket's grid, 5 by Brent
    # α* is one lattice step from a Brent iterate on the reduced model's curve: the BLAS
    # kernel's round-off moves that iterate within the search's resolution
    # (OPENBLAS_CORETYPE=Sandybridge moved it by 1.6e-5 before the pattern search), so the
    # recorded values hold to the search's xtol/2 and the golden policy's error tolerance there
    assert found.alpha == pytest.approx(0.472077564912, abs=DEFAULT_XTOL / 2)
    assert found.mse == pytest.approx(0.003863166528, rel=SEARCHED_ERROR_RTOL)


def test_refine_stage_ends_on_a_discrete_local_minimum(sphere3):
    """The refine stage's solves lie on the lattice α₁ + j·xtol/2 (α₁ its first solve), and α*
    has both lattice neighbours solved exactly, neither lower: a local minimum of the exact
    curve at that spacing (the budget was not reached)."""
    build = _build(sphere3)
    found = search_alpha(sphere3, build, 30, projection="metric", measure="area",
                         solve=CountingSolve())
    refine = [s for s in found.samples if s.stage == "refine"]
    assert len(refine) < MAX_REFINE
    step = DEFAULT_XTOL / 2
    offsets = [(s.alpha - refine[0].alpha) / step for s in refine]
    np.testing.assert_allclose(offsets, np.round(offsets), atol=1e-8)
    exact = {round(s.alpha, 9): s.mse for s in found.samples if s.stage != "approx"}
    for neighbour in (found.alpha - step, found.alpha + step):
        assert exact[round(neighbour, 9)] >= found.mse


def test_bracket_takes_the_side_of_the_lower_neighbour(sphere3):
    """equi-affine on the 642-vertex sphere at k = 30: the best anchor is ¼, its lower
    neighbour 0, and that interval's approximate samples dip below the anchor, so the other
    interval [¼, ½] gets no subspace and no samples. It held no better α: the exact errors on
    its grid are all above α*'s. (interpolated at k = 30, whose first interval has no such dip,
    takes both: 8 grid samples in test_default_budget_is_the_five_anchor_search.)"""
    k, build = 30, _build(sphere3, "equi-affine")
    found = search_alpha(sphere3, build, k, projection="metric", measure="area",
                         solve=CountingSolve())
    grid = {s.alpha: s.mse for s in found.samples if s.stage == "grid"}
    assert min(grid, key=grid.get) == 0.25 and grid[0.0] < grid[0.5]
    bracket = [s for s in found.samples if s.stage == "approx"][:4]
    assert [s.alpha for s in bracket] == pytest.approx([0.05, 0.1, 0.15, 0.2])
    assert min(s.mse for s in bracket) < grid[0.25]
    assert all(s.alpha < 0.25 for s in found.samples if s.stage == "approx")
    skipped = [Projector(sphere3, solve_eigenbasis(*build(a), k)).error(k, "area")
               for a in (0.3, 0.35, 0.4, 0.45)]
    assert min(skipped) > found.mse


def test_refines_bound_the_refine_stage(sphere3):
    """refines = 2: the approximate minimiser and one neighbour, however the curve goes on."""
    build = _build(sphere3)
    solve = CountingSolve()
    found = search_alpha(sphere3, build, 30, projection="metric", measure="area", solve=solve,
                         refines=2)
    assert solve.calls == len(ANCHORS) + 2
    assert [s.stage for s in found.samples if s.stage != "approx"][-2:] == ["refine"] * 2
    assert found.mse == min(s.mse for s in found.samples if s.stage != "approx")


def test_reduced_budget_three_anchors_one_refine(sphere3):
    """anchors 3, refines 1 (config/benchmark.yaml): 4 exact solves instead of 6–8; α* within
    0.01 of the full search's and its error within 0.1 % (measured: +0.0045 in α, +0.044 %)."""
    build = _build(sphere3)
    full = search_alpha(sphere3, build, 30, projection="metric", measure="area",
                        solve=CountingSolve())
    solve = CountingSolve()
    cheap = search_alpha(sphere3, build, 30, projection="metric", measure="area", solve=solve,
                         anchors=3, refines=1)
    assert solve.calls == cheap.n_solves == 4
    assert [s.alpha for s in cheap.samples if s.stage == "grid"] == [0.0, 0.5, 1.0]
    assert cheap.mse == min(s.mse for s in cheap.samples if s.stage != "approx")
    assert abs(cheap.alpha - full.alpha) < 0.01
    assert full.mse <= cheap.mse <= full.mse * 1.001


def test_budget_knobs_are_checked():
    from shaperep.errors import OptionError
    from shaperep.harness.request import RunRequest
    from shaperep.spectral.alpha import anchor_grid

    assert anchor_grid(5) == ANCHORS and anchor_grid(3) == (0.0, 0.5, 1.0)
    request = RunRequest.create("procedural:bumpy-sphere:2", "interpolated", 10, alpha="auto",
                                anchors=3, refines=1)
    assert (request.method.anchors, request.method.refines) == (3, 1)
    assert RunRequest.from_dict(request.to_dict()) == request
    defaults = RunRequest.create("procedural:bumpy-sphere:2", "interpolated", 10).method
    assert (defaults.anchors, defaults.refines) == (len(ANCHORS), MAX_REFINE)
    for bad in ({"anchors": 2}, {"refines": 0}, {"anchors": 3.5}):
        with pytest.raises(OptionError, match=r"anchors|refines"):
            RunRequest.create("procedural:bumpy-sphere:2", "interpolated", 10, **bad)
