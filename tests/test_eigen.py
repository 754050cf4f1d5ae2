"""Eigen solvers against the truth (dense LAPACK, ``scipy.linalg.eigh``), the scaled solve,
and the checks every basis passes. (ARPACK is the benchmark's baseline, never the truth: it
drops copies of repeated eigenvalues; tests/test_degenerate.py is the degenerate suite.)"""

import numpy as np
import pytest
import scipy.sparse as sp

from shaperep import registry
from shaperep.errors import NumericalError, ShapeRepError
from shaperep.geometry.sources import load_mesh
from shaperep.spectral import checks, eigen
from shaperep.spectral.engine.reference import largest_entry_signs
from shaperep.spectral.projection import Projector


@pytest.fixture(scope="module")
def sphere():
    return load_mesh("procedural:bumpy-sphere:4")  # 2562 vertices


@pytest.fixture(scope="module")
def problem(sphere):
    return registry.get("interpolated").build(sphere, alpha=0.5)


@pytest.fixture(scope="module")
def baseline(problem):
    """The truth: dense LAPACK's first 80 pairs (2562 unknowns: a few seconds)."""
    import scipy.linalg

    stiffness, mass = problem
    lam, phi = scipy.linalg.eigh(stiffness.toarray(), mass.toarray(), subset_by_index=[0, 79])
    return checks.finalise(stiffness, mass, lam, phi, "dense", 0.0)


def _same_subspace(a, b, mass, k) -> float:
    """Smallest singular value of Φ_aᵀ M Φ_b over the first k columns: 1 for equal spans."""
    return float(np.linalg.svd(a.eigenvectors[:, :k].T @ (mass @ b.eigenvectors[:, :k]),
                               compute_uv=False).min())


def test_default_solver_matches_the_baseline(problem, baseline):
    fast = eigen.solve_eigenbasis(*problem, 80)
    assert fast.solver == eigen.DEFAULT_SOLVER != "arpack"
    np.testing.assert_allclose(fast.eigenvalues[1:], baseline.eigenvalues[1:], rtol=1e-9)
    assert _same_subspace(fast, baseline, problem[1], 79) > 1 - 1e-6


def test_fast_and_baseline_give_the_same_score(sphere, problem):
    k = 60
    values = [Projector(sphere, eigen.solve_eigenbasis(*problem, k, solver)).error(k, "area")
              for solver in ("arpack", "ldlt")]
    assert values[0] > 0
    assert values[1] == pytest.approx(values[0], rel=1e-7)


@pytest.mark.parametrize("solver", ["arpack", "ldlt"])
def test_non_diagonal_mass_matches_the_truth(sphere, solver):
    stiffness, mass = registry.get("lbo").build(sphere, mass="full")
    fast = eigen.solve_eigenbasis(stiffness, mass, 10, solver=solver)
    ref = eigen.solve_eigenbasis(stiffness, mass, 10, solver="dense")
    np.testing.assert_allclose(fast.eigenvalues[1:], ref.eigenvalues[1:], rtol=1e-10)
    gram = fast.eigenvectors.T @ (mass @ fast.eigenvectors)
    assert np.abs(gram - np.eye(10)).max() < 1e-10


@pytest.mark.parametrize("threads", [1, 2])
def test_ldlt_workers_give_the_same_basis(problem, baseline, threads):
    """The default engine with one or two worker processes: the baseline's eigenvalues and
    subspace (the plan does not depend on the number of workers)."""
    fast = eigen.solve_eigenbasis(*problem, 80, solver="ldlt", threads=threads)
    np.testing.assert_allclose(fast.eigenvalues[1:], baseline.eigenvalues[1:], rtol=1e-9)
    assert _same_subspace(fast, baseline, problem[1], 79) > 1 - 1e-6


@pytest.mark.parametrize("scale", [1e-150, 1e-40, 1e40, 1e150])
def test_badly_scaled_problems_are_solved_and_mapped_back_exactly(problem, scale):
    """S and M scaled by 1/scale and scale: λ scales by 1/scale², Φ by 1/√scale, exactly
    (the solver works on a copy scaled by powers of four)."""
    stiffness, mass = problem
    ref = eigen.solve_eigenbasis(stiffness, mass, 20)
    scaled = eigen.solve_eigenbasis(stiffness / scale, mass * scale, 20)
    np.testing.assert_allclose(scaled.eigenvalues[1:] * scale**2, ref.eigenvalues[1:],
                               rtol=1e-9)
    gram = scaled.eigenvectors.T @ ((mass * scale) @ scaled.eigenvectors)
    assert np.abs(gram - np.eye(20)).max() < 1e-10


def test_unknown_solver_is_an_error_even_on_a_small_problem(sphere2):
    stiffness, mass = registry.get("lbo").build(sphere2)
    with pytest.raises(ShapeRepError, match="unknown eigen solver 'fastest'"):
        eigen.solve_eigenbasis(stiffness, mass, 5, solver="fastest")


def test_indefinite_mass_is_refused():
    n = 10
    with pytest.raises(NumericalError, match="not positive definite"):
        eigen.solve_eigenbasis(sp.identity(n, format="csr"),
                               sp.diags(np.r_[np.ones(n - 1), -1.0]).tocsr(), 3)


def test_non_finite_operator_is_refused():
    stiffness = sp.diags([1.0, np.inf, 2.0]).tocsr()
    with pytest.raises(NumericalError, match="non-finite"):
        eigen.solve_eigenbasis(stiffness, sp.identity(3, format="csr"), 2)


def test_largest_entry_signs_match_the_argmax_rule_including_ties():
    """The fast sign rule is exactly sign(φ[argmax |φ|, j]) (first occurrence on ties, 0 for a
    zero column), on small integer matrices where ties and zero columns are frequent."""
    rng = np.random.default_rng(0)
    for _ in range(500):
        phi = rng.integers(-3, 4, size=(int(rng.integers(1, 9)), int(rng.integers(1, 6))))
        phi = phi.astype(float)
        rows = np.argmax(np.abs(phi), axis=0)
        expected = np.sign(phi[rows, np.arange(phi.shape[1])])
        np.testing.assert_array_equal(largest_entry_signs(phi), expected)


def test_times_mass_of_a_diagonal_mass_equals_the_sparse_product_bitwise():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((50, 7))
    diagonal = sp.diags(rng.random(50) + 0.1).tocsr()
    np.testing.assert_array_equal(checks.times_mass(diagonal, x), diagonal @ x)
    full = diagonal + sp.eye(50, k=1) * 0.01
    full = (full + full.T).tocsr()
    np.testing.assert_array_equal(checks.times_mass(full, x), full @ x)


def test_diagonal_of_reads_a_csr_diagonal_and_refuses_anything_else():
    """The CSR fast path and the general one agree: a diagonal in CSR, COO or with an
    explicit zero is read; one entry per row off the diagonal, or a row with two, is not."""
    from shaperep.spectral.basis import diagonal_of

    d = np.array([1.0, 0.0, 3.0])
    for matrix in (sp.diags(d).tocsr(), sp.coo_matrix(np.diag(d)),
                   sp.csr_matrix((d, np.arange(3), np.arange(4)), shape=(3, 3))):
        np.testing.assert_array_equal(diagonal_of(matrix), d)
    permutation = sp.csr_matrix((np.ones(3), [1, 0, 2], np.arange(4)), shape=(3, 3))
    assert diagonal_of(permutation) is None
    two_in_a_row = sp.csr_matrix(np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 2.0]]))
    assert two_in_a_row.nnz == 3 and diagonal_of(two_in_a_row) is None


@pytest.mark.parametrize("method", [n for n in registry.names() if not registry.get(n).fitted])
@pytest.mark.parametrize("spec", ["procedural:bumpy-sphere:2", "procedural:bumpy-sphere:3"])
def test_k1_is_the_mass_weighted_centroid_and_k2_is_answered(spec, method):
    """k = 1 is valid: the null pair is the constant, so the metric reconstruction is the
    M-weighted centroid and its error Σ m_i |x_i − x̄|² (exact case, 1e-10); k = 2 is solved
    and certified. (Both were refused: the null pair's residual was measured relative to the
    returned eigenvalues, all ≈ 0 when k = 1.)"""
    mesh = load_mesh(spec)
    plugin = registry.get(method)
    stiffness, mass = plugin.build(mesh, **plugin.resolve(plugin.example))
    one = eigen.solve_eigenbasis(stiffness, mass, 1)
    m = sp.csr_matrix(mass)
    x = mesh.vertices
    centroid = (m @ x).sum(0) / m.sum()
    expected = float(np.einsum("ij,ij->", x - centroid, m @ (x - centroid)))
    residual = one.eigenvectors @ (one.eigenvectors.T @ (m @ x)) - x
    got = float(np.einsum("ij,ij->", residual, m @ residual))
    assert got == pytest.approx(expected, rel=1e-10)
    two = eigen.solve_eigenbasis(stiffness, mass, 2)
    assert two.info["certificate"]["count_above"] >= 2 and two.eigenvalues[1] > 0


# ---------------------------------------------------------------- the band-by-band check


def _gram_deviation(mass, phi) -> float:
    return float(np.abs(phi.T @ (mass @ phi) - np.eye(phi.shape[1])).max())


def test_banded_check_bounds_a_far_block_inner_product(problem, baseline):
    """A first vector contaminated by 1e-9 of the last (bands 0 and 2: no block of them is
    formed) is caught by the residual/gap bound: the bound is ≥ the true deviation."""
    stiffness, mass = problem
    lam, phi = baseline.eigenvalues[:60], baseline.eigenvectors[:, :60].copy()
    phi[:, 0] += 1e-9 * phi[:, 59]
    bands = (20, 20, 20)
    columns = checks.column_pass(stiffness, mass, lam, phi, bands=bands)
    true = _gram_deviation(mass, phi)
    assert true >= 0.9e-9
    bound = checks.banded_orthonormality(lam, bands, columns.rho, columns.grams)
    assert bound is not None and true <= bound <= 1e3 * true


def test_column_pass_over_bands_gives_the_gram_matrix_blocks(problem, baseline):
    """The pass's band blocks are the whole Gram matrix's diagonal blocks and the blocks just
    above them (to round-off), with bands of unequal sizes; its residuals are the chunked
    pass's bit for bit (the same products per column)."""
    stiffness, mass = problem
    lam, phi = baseline.eigenvalues, baseline.eigenvectors
    bands = (17, 23, 19, 21)
    columns = checks.column_pass(stiffness, mass, lam, phi, bands=bands)
    gram = phi.T @ (mass @ phi)
    edges = np.cumsum((0, *bands))
    for b, (own, cross) in enumerate(columns.grams):
        here = slice(edges[b], edges[b + 1])
        after = slice(edges[b + 1], edges[min(b + 2, len(bands))])
        np.testing.assert_allclose(own, gram[here, here], rtol=0, atol=1e-14)
        assert cross.shape == (bands[b], after.stop - after.start)
        np.testing.assert_allclose(cross, gram[here, after], rtol=0, atol=1e-14)
    chunked = checks.column_pass(stiffness, mass, lam, phi)
    np.testing.assert_array_equal(columns.relative, chunked.relative)
    np.testing.assert_allclose(columns.rho, chunked.rho, rtol=1e-12)
    flipped = phi * np.where(np.arange(len(lam)) % 3 == 0, -1.0, 1.0)  # a third flipped
    expected = largest_entry_signs(flipped)
    assert (expected < 0).sum() == len(range(0, len(lam), 3))
    for blocks in (bands, None):
        got = checks.column_pass(stiffness, mass, lam, flipped, bands=blocks).signs
        np.testing.assert_array_equal(got, expected)


def test_banded_check_falls_back_to_the_gram_matrix(problem, baseline):
    """Beyond what the bound can vouch for (1e-7 of a far vector), finalise forms the whole
    Gram matrix and re-orthonormalises: the basis it returns is orthonormal."""
    stiffness, mass = problem
    lam, phi = baseline.eigenvalues[:60], baseline.eigenvectors[:, :60].copy()
    phi[:, 0] += 1e-7 * phi[:, 59]
    checked = checks.finalise(stiffness, mass, lam, phi, "ldlt", 0.0, blocks=(20, 20, 20))
    assert checked.info["orthonormality_by"] == "gram"
    assert _gram_deviation(mass, checked.eigenvectors) <= 1e-12


def test_engine_basis_is_checked_band_by_band(problem):
    """The ldlt engine's basis is checked by bands, and what it reports bounds the truth."""
    stiffness, mass = problem
    basis = eigen.solve_eigenbasis(stiffness, mass, 80, solver="ldlt", threads=1)
    assert basis.info["engine"]["orthonormality_by"] == "bands"
    true = _gram_deviation(basis.mass, basis.eigenvectors)
    assert true <= basis.info["certificate"]["orthonormality"] <= checks.ORTHONORMALITY_TOL


@pytest.mark.parametrize("threads", [2, 3])
def test_checks_in_threads_give_the_serial_values_bit_for_bit(problem, baseline, threads):
    """The checks' column blocks (chunks, or bands) computed in threads: the residuals, ρ, the
    band Gram blocks, the orthonormality bound and the signed basis are the serial ones
    exactly (fixed blocks, results assembled in order), so a job's numbers do not depend on
    its thread budget."""
    stiffness, mass = problem
    lam, phi = baseline.eigenvalues, baseline.eigenvectors
    assert len(lam) > 2 * checks.CHUNK  # several chunks per thread
    blocks = (20, 20, 20, 20)
    for bands in (None, blocks):
        serial = checks.column_pass(stiffness, mass, lam, phi, bands=bands)
        threaded = checks.column_pass(stiffness, mass, lam, phi, threads=threads, bands=bands)
        np.testing.assert_array_equal(threaded.relative, serial.relative)
        np.testing.assert_array_equal(threaded.rho, serial.rho)
    for (own, cross), (own1, cross1) in zip(threaded.grams, serial.grams, strict=True):
        np.testing.assert_array_equal(own, own1)
        np.testing.assert_array_equal(cross, cross1)
    bound = checks.banded_orthonormality(lam, blocks, threaded.rho, threaded.grams)
    assert bound is not None and bound == checks.banded_orthonormality(
        lam, blocks, serial.rho, serial.grams)
    one = checks.finalise(stiffness, mass, lam, phi.copy(), "ldlt", 0.0, blocks)
    many = checks.finalise(stiffness, mass, lam, phi.copy(), "ldlt", 0.0, blocks,
                           threads=threads)
    assert many.residual == one.residual and many.info == one.info
    np.testing.assert_array_equal(many.eigenvectors, one.eigenvectors)


@pytest.mark.parametrize("n", [1, 2, 3, 40, 257])
def test_dense_inertia_counts_the_negative_eigenvalues_with_2x2_pivots(n):
    """The dense certificate's count (LAPACK dsytrf's D, 1×1 and 2×2 blocks) equals the
    number of negative eigenvalues from eigvalsh — on random symmetric matrices and on ones
    whose zero diagonal forces Bunch–Kaufman's 2×2 pivots."""
    from shaperep.spectral.engine.certificate import dense_inertia

    rng = np.random.default_rng(n)
    for trial in range(12):
        a = rng.normal(size=(n, n))
        a = a + a.T
        if trial % 2:  # zero diagonal: every pivot a 2×2 block where n > 1
            np.fill_diagonal(a, 0.0)
        exact = int(np.sum(np.linalg.eigvalsh(a) < 0))
        assert dense_inertia(a) == exact
