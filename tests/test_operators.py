"""Operators: sign conventions, Voronoi split, and the anisotropic assembly identities."""

import numpy as np
import pytest
import scipy.sparse as sp

from shaperep.geometry import operators as ops


def _max_rel(a, b) -> float:
    a, b = sp.csr_matrix(a), sp.csr_matrix(b)
    return abs(a - b).max() / abs(b).max()


def test_cotan_is_symmetric_psd_with_zero_row_sums(sphere3):
    w = ops.cotan_stiffness(sphere3)
    assert abs(w - w.T).max() == 0.0
    assert np.abs(np.asarray(w.sum(axis=1))).max() < 1e-12
    # PSD: the smallest eigenvalue of a small dense copy is ≈ 0 from above
    assert np.linalg.eigvalsh(w.toarray()).min() > -1e-10


def test_voronoi_corner_split_sums_to_libigl_voronoi_mass(sphere3, barbell):
    for mesh in (sphere3, barbell):
        summed = ops.lump_to_vertices(mesh, ops.voronoi_corner_areas(mesh))
        np.testing.assert_allclose(summed, ops.voronoi_areas(mesh), rtol=1e-12)
        np.testing.assert_allclose(ops.voronoi_corner_areas(mesh).sum(axis=1),
                                   mesh.face_areas(), rtol=1e-12)


def test_anisotropic_identity_metric_equals_cotan_and_voronoi(sphere3):
    identity = np.broadcast_to(np.eye(2), (sphere3.n_faces, 2, 2))
    stiffness, mass = ops.anisotropic_operator(sphere3, identity)
    assert _max_rel(stiffness, ops.cotan_stiffness(sphere3)) < 1e-12
    np.testing.assert_allclose(mass.diagonal(), ops.voronoi_areas(sphere3), rtol=1e-12)


def test_anisotropic_conformal_metric_keeps_stiffness_and_scales_mass(sphere3):
    rho = np.random.default_rng(1).uniform(0.2, 5.0, sphere3.n_faces)
    stiffness, mass = ops.anisotropic_operator(sphere3, rho[:, None, None] * np.eye(2))
    assert _max_rel(stiffness, ops.cotan_stiffness(sphere3)) < 1e-12
    expected = ops.conformal_mass(sphere3, face_weights=rho)
    np.testing.assert_allclose(mass.diagonal(), expected.diagonal(), rtol=1e-12)


def test_anisotropic_stretch_along_an_axis_matches_rescaled_coordinates():
    """G = diag(s², 1) in a global frame equals the Euclidean cotan of the mesh stretched by s.

    On a flat grid in the xy plane every face frame is (x, y) up to a rotation about z, so we
    express G in each face frame: Rᵀ diag(s², 1) R.
    """
    from shaperep.geometry.mesh import Mesh

    x, y = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0, 1, 6))
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    idx = np.arange(x.size).reshape(x.shape)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    f = np.vstack([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
    flat = Mesh(v, f)
    s = 2.5
    frames = ops.face_frames(flat)  # (m, 3, 2)
    global_metric = np.diag([s**2, 1.0, 0.0])
    g = np.einsum("mai,ab,mbj->mij", frames, global_metric, frames)
    stiffness, mass = ops.anisotropic_operator(flat, g, frames)
    stretched = Mesh(v * np.array([s, 1.0, 1.0]), f)
    assert _max_rel(stiffness, ops.cotan_stiffness(stretched)) < 1e-12
    np.testing.assert_allclose(mass.diagonal().sum(), stretched.total_area(), rtol=1e-12)


def test_graph_laplacian_variants(sphere3):
    for variant in ops.GRAPH_VARIANTS:
        s, m = ops.graph_laplacian(sphere3, variant)
        assert abs(s - s.T).max() < 1e-15
        assert m.diagonal().min() > 0
    s, m = ops.graph_laplacian(sphere3, "random-walk")
    np.testing.assert_allclose(m.diagonal(), np.asarray(s.diagonal()))


def test_anisotropic_rejects_non_spd_metric(sphere3):
    bad = np.broadcast_to(np.diag([1.0, -1.0]), (sphere3.n_faces, 2, 2))
    with pytest.raises(Exception, match="positive definite"):
        ops.anisotropic_operator(sphere3, bad)


def test_full_conformal_mass_integrates_the_weight(sphere3):
    """1ᵀ M_full 1 = Σ_f w_f a_f, and the full mass is SPD."""
    w = np.random.default_rng(2).uniform(0.5, 2.0, sphere3.n_faces)
    full = ops.conformal_mass(sphere3, face_weights=w, kind="full")
    assert full.sum() == pytest.approx(float(w @ sphere3.face_areas()), rel=1e-12)
    assert np.linalg.eigvalsh(full.toarray()).min() > 0
    lumped = ops.conformal_mass(sphere3, face_weights=w)
    assert lumped.sum() == pytest.approx(full.sum(), rel=1e-12)
