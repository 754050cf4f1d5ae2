"""Contract tests run over every discovered method, and the identities between methods."""

import numpy as np
import pytest
import scipy.sparse as sp

import methods
from shaperep.eigen import solve_eigenbasis
from shaperep.errors import MethodError
from shaperep.mesh import Mesh
from shaperep.procedural import icosphere

ALL = sorted(methods.registry())


def _rel(a, b) -> float:
    a, b = sp.csr_matrix(a), sp.csr_matrix(b)
    return abs(a - b).max() / abs(b).max()


def test_registry_has_the_five_paper_methods():
    assert {"graph-laplacian", "lbo", "scale-invariant", "interpolated",
            "equi-affine"} <= set(ALL)


@pytest.mark.parametrize("name", ALL)
def test_operator_contract(name, sphere3):
    """Every method: symmetric PSD stiffness, positive diagonal mass, right shapes."""
    method = methods.get(name)
    assert method.description and "\n" not in method.description
    stiffness, mass = method.build(sphere3)
    n = sphere3.n_vertices
    assert stiffness.shape == mass.shape == (n, n)
    assert abs(stiffness - stiffness.T).max() <= 1e-12 * abs(stiffness).max()
    assert mass.diagonal().min() > 0
    assert np.isfinite(stiffness.data).all() and np.isfinite(mass.data).all()


@pytest.mark.parametrize("name", ALL)
def test_basis_is_mass_orthonormal_and_ascending(name, sphere3):
    stiffness, mass = methods.get(name).build(sphere3)
    basis = solve_eigenbasis(stiffness, mass, 40)
    gram = basis.eigenvectors.T @ (mass @ basis.eigenvectors)
    assert np.abs(gram - np.eye(40)).max() < 1e-10
    assert np.all(np.diff(basis.eigenvalues) >= -1e-12 * basis.eigenvalues[-1])
    assert abs(basis.eigenvalues[0]) < 1e-8 * basis.eigenvalues[-1]  # constant null mode
    assert basis.residual < 1e-8


def test_interpolated_endpoints_are_lbo_and_scale_invariant(sphere3):
    interp = methods.get("interpolated")
    s0, m0 = interp.build(sphere3, alpha=0.0)
    s_lbo, m_lbo = methods.get("lbo").build(sphere3)
    assert _rel(s0, s_lbo) == 0.0 and _rel(m0, m_lbo) < 1e-15
    s1, m1 = interp.build(sphere3, alpha=1.0)
    s_si, m_si = methods.get("scale-invariant").build(sphere3)
    assert _rel(s1, s_si) == 0.0 and _rel(m1, m_si) < 1e-15


@pytest.mark.parametrize("name", ["equi-affine", "curvedness"])
def test_alpha_zero_is_lbo(name, sphere3):
    s0, m0 = methods.get(name).build(sphere3, alpha=0.0)
    s_lbo, m_lbo = methods.get("lbo").build(sphere3)
    assert _rel(s0, s_lbo) < 1e-12 and _rel(m0, m_lbo) < 1e-12


def test_equi_affine_area_element_is_k_to_the_quarter_on_a_sphere():
    """On a sphere of radius r, κ1 = κ2 = 1/r: G = (1/r)^(1/2) I, area element |K|^(1/4) da."""
    r = 3.0
    v, f = icosphere(3)
    sphere = Mesh(v * r, f)
    _, mass = methods.get("equi-affine").build(sphere, alpha=1.0)
    _, m_lbo = methods.get("lbo").build(sphere)
    ratio = mass.diagonal() / m_lbo.diagonal()
    np.testing.assert_allclose(ratio, r**-0.5, rtol=0.03)


@pytest.mark.parametrize("bad", [{"alpha": 1.5}, {"alpha": -0.1}, {"eps": -1}, {"nope": 1}])
def test_bad_parameters_are_clear_errors(bad, sphere2):
    with pytest.raises(MethodError):
        methods.get("interpolated").build(sphere2, **bad)


def test_unknown_method_lists_known_ones():
    with pytest.raises(MethodError, match=r"known: .*lbo"):
        methods.get("no-such-metric")
