"""Orthogonalized Fourier polynomials (shaperep.spectral.ofp, methods/ofp.py): the authors'
generator order, Gram–Schmidt in the mass with the drop threshold, and the fit at equal k."""

from __future__ import annotations

import numpy as np
import pytest

import shaperep
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.operators import cotan_stiffness, mass_matrix
from shaperep.geometry.procedural import icosphere
from shaperep.spectral.eigen import solve_eigenbasis
from shaperep.spectral.ofp import generator_indices, orthogonalize, product_count, smallest_K
from shaperep.spectral.projection import Projector


def test_generators_follow_the_authors_order():
    assert generator_indices(3) == [(0, 0), (0, 1), (0, 2), (0, 3), (1, 1), (1, 2), (1, 3),
                                    (2, 2), (2, 3), (3, 3)]
    assert [product_count(K) for K in (0, 1, 9, 31)] == [1, 3, 55, 528]
    assert smallest_K(50) == 9 and smallest_K(55) == 9 and smallest_K(56) == 10


@pytest.fixture(scope="module")
def bumpy():
    mesh = shaperep.load_mesh("procedural:bumpy-sphere:3:0.05")
    s, m = cotan_stiffness(mesh), mass_matrix(mesh, "voronoi")
    return mesh, m, solve_eigenbasis(s, m, 10, "dense")


def test_basis_is_orthonormal_and_spans_its_generators_in_order(bumpy):
    mesh, mass, lbo = bumpy
    phi = lbo.eigenvectors  # K = 9
    basis = orthogonalize(phi, mass, None, threshold=1e-9)
    q = basis.functions
    assert q.shape == (mesh.n_vertices, 55) and basis.dropped == 0  # nothing near-dependent
    assert np.abs(q.T @ (mass @ q) - np.eye(55)).max() < 1e-12
    # prefix-ordered: the first m functions span the first m generators, for every m
    for m in (10, 11, 30, 55):
        i, j = basis.indices[m - 1]
        g = phi[:, j] if i == 0 else phi[:, i] * phi[:, j]
        rest = g - q[:, :m] @ (q[:, :m].T @ (mass @ g))
        assert np.sqrt(rest @ (mass @ rest) / (g @ (mass @ g))) < 1e-12
    # the eigenfunctions come first: span{q_1..q_10} = span{φ_0..φ_9} (projector distance)
    p_q, p_phi = q[:, :10] @ q[:, :10].T, phi @ phi.T
    assert np.abs((p_q - p_phi) @ (mass @ phi)).max() < 1e-10


def test_products_in_the_span_are_dropped():
    """On the round sphere, products of spherical harmonics of degrees ≤ 2 span exactly the
    harmonics of degree ≤ 4: with K = 8 (degrees 1 and 2) the 45 generators leave
    (4 + 1)² = 25 functions, and the 6 products of degree-1 functions (in span{1, Y_2}) are
    among the 20 dropped. On this icosphere the discrete products in that span leave
    remainders up to ≈ 3e-2 (which ones, with the rotation LAPACK picks inside the 3- and
    5-fold eigenvalues, depends on the BLAS kernel: 26 survive the authors' 1e-2 under
    OpenBLAS's Sandybridge kernel, 25 under Haswell and Zen), the 25 others keep more than
    0.3: the threshold here is 0.1, between the two."""
    mesh = Mesh(*icosphere(3))
    s, m = cotan_stiffness(mesh), mass_matrix(mesh, "voronoi")
    phi = solve_eigenbasis(s, m, 9, "dense").eigenvectors
    basis = orthogonalize(phi, m, None, threshold=0.1)
    assert len(basis.indices) == 25 and basis.dropped == 20
    dropped = set(generator_indices(8)) - set(basis.indices)
    assert {(a, b) for a in (1, 2, 3) for b in (1, 2, 3) if a <= b} <= dropped


def test_a_pass_for_k_is_the_full_pass_cut_at_k_or_none_when_k_is_too_many():
    """With k given, Gram–Schmidt stops at k kept functions, or gives up (None) once more
    generators were dropped than k leaves room for: at k = the survivors' count it is the
    full pass's first k functions bit for bit, one more is None; it works in blocks smaller
    than the generators too (M q of a block's kept functions kept as rows)."""
    mesh = Mesh(*icosphere(3))
    s, m = cotan_stiffness(mesh), mass_matrix(mesh, "voronoi")
    phi = solve_eigenbasis(s, m, 9, "dense").eigenvectors
    for block in (64, 7):
        full = orthogonalize(phi, m, None, block=block)
        survivors = len(full.indices)  # of 45 (25 or 26 by BLAS kernel: the test above)
        for k in (10, survivors):
            cut = orthogonalize(phi, m, k, block=block)
            assert cut is not None and cut.indices == full.indices[:k]
            np.testing.assert_array_equal(cut.functions, full.functions[:, :k])
        assert orthogonalize(phi, m, survivors + 1, block=block) is None
    assert np.abs(full.functions.T @ (m @ full.functions) - np.eye(survivors)).max() < 1e-12


def test_method_fits_k_functions_with_the_smallest_K(bumpy):
    mesh = bumpy[0]
    basis = shaperep.build_basis(mesh, "ofp", 30)
    fit = basis.info["fit"]
    assert basis.eigenvectors.shape == (mesh.n_vertices, 30)
    assert basis.info["n_params"] == 0 and fit["K"] == smallest_K(30) == 7
    assert fit["dropped"] == 0 and len(fit["generators"]) == 30
    # eigenvalues hold the Dirichlet energies qᵀWq of the functions (≥ 0, first one 0)
    energy = np.einsum("ij,ij->j", basis.eigenvectors,
                       cotan_stiffness(mesh) @ basis.eigenvectors)
    np.testing.assert_allclose(basis.eigenvalues, energy, rtol=1e-12, atol=1e-12)
    # measured: OFP at k = 30 has 0.00852 area error against the LBO's 0.01367
    ofp = Projector(mesh, basis, "area-optimal").error(30, "area")
    lbo = Projector(mesh, shaperep.build_basis(mesh, "lbo", 30), "area-optimal").error(30, "area")
    assert ofp == pytest.approx(0.008524, rel=1e-3) and lbo == pytest.approx(0.013666, rel=1e-3)


def test_the_methods_default_threshold_is_the_cores():
    from shaperep import registry
    from shaperep.spectral.ofp import THRESHOLD

    assert registry.get("ofp").parameter("threshold").default == THRESHOLD
