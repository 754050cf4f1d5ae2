"""Contract tests over every registered method: the operator's promises, the basis, and each
method's declared properties (:class:`shaperep.method.Property`), checked against the maths.

No method is named here: the parametrisation is the registry, and what is checked for a
method follows from what it declares.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from conftest import full_tier_except
from shapes import folded_pair

from shaperep import registry
from shaperep.errors import MethodError
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.procedural import icosphere
from shaperep.harness.invariance import equi_affine_map, spectrum_change
from shaperep.method import PROPERTY_KINDS
from shaperep.spectral.eigen import solve_eigenbasis
from shaperep.spectral.projection import Projector

NAMES = registry.names()
#: methods with an operator (the operator contracts); fitted methods (``fit``) get their own
OPERATORS = [name for name in NAMES if registry.get(name).operator is not None]
FITTED = [name for name in NAMES if registry.get(name).fitted]
PROPERTIES = [(name, p) for name in NAMES for p in registry.get(name).properties]


def _ids(cases):
    return [f"{name}:{p.describe()}" for name, p in cases]


def _example(name: str, **override) -> dict:
    return {**registry.get(name).example, **override}


def _rel(a, b) -> float:
    a, b = sp.csr_matrix(a), sp.csr_matrix(b)
    return abs(a - b).max() / abs(b).max()


def _basis(name: str, mesh: Mesh, k: int, **params):
    return solve_eigenbasis(*registry.get(name).build(mesh, **params), k)


@pytest.mark.parametrize("name", NAMES)
def test_declarations_are_complete(name):
    method = registry.get(name)
    assert method.description and "\n" not in method.description
    assert method.display_label and method.display_colour
    assert all(p.kind in PROPERTY_KINDS for p in method.properties)
    assert method.as_dict()["name"] == name


@pytest.mark.parametrize("name", OPERATORS)
def test_stiffness_is_symmetric_psd_and_mass_spd(name, sphere2):
    """Dense spectra of the 162-vertex sphere: S ⪰ 0 and M ≻ 0 (not just symmetry)."""
    stiffness, mass = registry.get(name).build(sphere2, **_example(name))
    n = sphere2.n_vertices
    assert stiffness.shape == mass.shape == (n, n)
    assert np.isfinite(stiffness.data).all() and np.isfinite(mass.data).all()
    assert abs(stiffness - stiffness.T).max() <= 1e-12 * abs(stiffness).max()
    assert abs(mass - mass.T).max() <= 1e-12 * abs(mass).max()
    s_eig = np.linalg.eigvalsh(stiffness.toarray())
    # round-off of a dense symmetric eigensolver: a few ulps of the largest eigenvalue
    assert s_eig.min() >= -1e-10 * s_eig.max()
    assert np.linalg.eigvalsh(mass.toarray()).min() > 0


@pytest.mark.parametrize("name", OPERATORS)
def test_sparse_basis_is_mass_orthonormal_ascending_and_accurate(name, sphere3):
    """642 vertices: the sparse (default) solver path."""
    stiffness, mass = registry.get(name).build(sphere3, **_example(name))
    basis = solve_eigenbasis(stiffness, mass, 40)
    assert basis.solver != "dense"
    gram = basis.eigenvectors.T @ (mass @ basis.eigenvectors)
    assert np.abs(gram - np.eye(40)).max() < 1e-10
    assert np.all(np.diff(basis.eigenvalues) >= -1e-12 * basis.eigenvalues[-1])
    assert abs(basis.eigenvalues[0]) < 1e-8 * basis.eigenvalues[-1]  # the constant null mode
    assert basis.residual < 1e-8


@pytest.mark.parametrize("name", OPERATORS)
def test_full_basis_reconstructs_exactly(name, sphere2):
    """k = n: every projection reproduces the coordinates (error at round-off)."""
    n = sphere2.n_vertices
    basis = _basis(name, sphere2, n, **_example(name))
    for projection in ("metric", "area-optimal"):
        error = Projector(sphere2, basis, projection).error(n, "area")
        assert error < 1e-20 * sphere2.total_area() ** 2


@pytest.mark.parametrize("name", OPERATORS)
def test_rigid_motion_leaves_the_score_unchanged(name, sphere3):
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moved = sphere3.with_vertices(sphere3.vertices @ q.T + np.array([5.0, -2.0, 1.0]))
    a, b = _basis(name, sphere3, 30, **_example(name)), _basis(name, moved, 30, **_example(name))
    np.testing.assert_allclose(b.eigenvalues[1:], a.eigenvalues[1:], rtol=1e-8)
    for projection in ("metric", "area-optimal"):
        ea = Projector(sphere3, a, projection).error(30, "area")
        eb = Projector(moved, b, projection).error(30, "area")
        assert eb == pytest.approx(ea, rel=1e-6)


@pytest.mark.parametrize("beta", [1e-12, 1e-6, 1e6, 1e12])
@pytest.mark.parametrize("name", OPERATORS)
def test_area_scores_follow_the_beta4_law(name, beta, sphere3):
    """Every operator is scale-equivariant, so the span of the basis does not depend on the
    units: ∫|S−Ŝ|² da scales exactly as β⁴ (sparse path, 642 vertices) from 1e-12 to 1e12."""
    scaled = sphere3.with_vertices(sphere3.vertices * beta)
    a, b = _basis(name, sphere3, 30, **_example(name)), _basis(name, scaled, 30, **_example(name))
    assert b.solver == a.solver != "dense"
    ea = Projector(sphere3, a, "metric").error(30, "area")
    eb = Projector(scaled, b, "metric").error(30, "area")
    assert eb / ea == pytest.approx(beta**4, rel=1e-7)


# --------------------------------------------------------------------------- fitted methods


def _fitted(name: str, mesh: Mesh, k: int = 30):
    import shaperep

    return shaperep.build_basis(mesh, name, k, params=registry.get(name).example)


@pytest.mark.parametrize("name", FITTED)
def test_fitted_basis_is_orthonormal_counted_and_never_worse_than_its_start(name, sphere3):
    """A fit returns k functions orthonormal in its mass, reports n_params (≥ 0: a basis
    built from the shape without a fitted parameter, such as ofp, counts 0) and its exact
    solves, and (when there is an operator before fitting) scores no worse than it."""
    basis = _fitted(name, sphere3)
    assert basis.eigenvectors.shape == (sphere3.n_vertices, 30)
    gram = basis.eigenvectors.T @ (basis.mass @ basis.eigenvectors)
    assert np.abs(gram - np.eye(30)).max() < 1e-10
    assert isinstance(basis.info["n_params"], int) and basis.info["n_params"] >= 0
    assert basis.info["fit_solves"] >= 1
    fitted = Projector(sphere3, basis, "area-optimal").error(30, "area")
    if registry.get(name).operator is not None:
        start = _basis(name, sphere3, 30, **_example(name))
        assert fitted <= Projector(sphere3, start, "area-optimal").error(30, "area") * (1 + 1e-9)


@pytest.mark.parametrize("name", full_tier_except(FITTED, keep={"hamiltonian"}))
def test_fitted_score_is_rigid_and_scale_equivariant(name):
    """The fit sees the shape, not its pose or units. Its cost is intrinsic and the objective
    rotation-, translation- and (×β⁴) scale-equivariant, but the optimiser's path is not
    stable to round-off: the score at k has steep steps where λ_k and λ_{k+1} cross, so a
    rigid motion or a change of units (round-off of 1e-16 in the operator) can end the
    trust-region path at a different point. Measured on the noisy 642-vertex sphere with
    the examples' 3 solves: spreads up to 17 % (tuned-conformal), so the law is checked to
    30 %, which a fit that used the raw coordinates (pose or units) would break by orders."""
    import shaperep

    mesh = shaperep.load_mesh("procedural:bumpy-sphere:3:0.05")
    rng = np.random.default_rng(5)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    base = Projector(mesh, _fitted(name, mesh), "area-optimal").error(30, "area")
    for beta, rotation in ((1.0, q), (1e3, np.eye(3)), (1e-3, q)):
        moved = mesh.with_vertices(beta * mesh.vertices @ rotation.T + 2.0 * beta)
        error = Projector(moved, _fitted(name, moved), "area-optimal").error(30, "area")
        assert error / beta**4 == pytest.approx(base, rel=0.3)


# --------------------------------------------------------------------------- declared properties


def _check_equals(name, prop, mesh):
    s, m = registry.get(name).build(mesh, **prop.params)
    s_other, m_other = registry.get(prop.other).build(mesh)
    assert _rel(s, s_other) < 1e-12 and _rel(m, m_other) < 1e-12


def _check_scale_invariant(name, prop, mesh):
    params = _example(name, **prop.params)
    for beta in (3.7, 1e-3):
        scaled = mesh.with_vertices(mesh.vertices * beta)
        a, b = _basis(name, mesh, 30, **params), _basis(name, scaled, 30, **params)
        assert spectrum_change(a.eigenvalues, b.eigenvalues) < 1e-8
        ea = Projector(mesh, a).error(30, "relative-area")
        eb = Projector(scaled, b).error(30, "relative-area")
        assert eb == pytest.approx(ea, rel=1e-8)


def _check_intrinsic(name, prop, _mesh):
    sheet, folded = folded_pair()
    params = _example(name, **prop.params)
    s, m = registry.get(name).build(sheet, **params)
    s_f, m_f = registry.get(name).build(folded, **params)
    # an exact isometry: operators agree to round-off of the edge lengths
    assert _rel(s_f, s) < 1e-10 and _rel(m_f, m) < 1e-10


def _affine_change(name, params, level):
    v, f = icosphere(level)  # convex: where the equi-affine metric is defined without |II|
    sphere = Mesh(v, f)
    mapped = sphere.with_vertices(v @ equi_affine_map().T)
    a, b = _basis(name, sphere, 20, **params), _basis(name, mapped, 20, **params)
    return spectrum_change(a.eigenvalues, b.eigenvalues)


def _check_affine_invariant(name, prop, _mesh):
    params = _example(name, **prop.params)
    coarse, fine = _affine_change(name, params, 2), _affine_change(name, params, 3)
    # invariance holds for the continuous metric; the discrete spectrum converges to it:
    # measured 4.1 % → 0.9 % → 0.27 % over levels 2, 3, 4 (O(h²)), against 37 % for lbo
    assert fine < 0.02
    assert coarse / fine > 2.5


CHECKS = {"equals": _check_equals, "scale-invariant": _check_scale_invariant,
          "intrinsic": _check_intrinsic, "affine-invariant": _check_affine_invariant}


def test_every_property_kind_has_a_check():
    assert set(CHECKS) == set(PROPERTY_KINDS)


@pytest.mark.parametrize(("name", "prop"), PROPERTIES, ids=_ids(PROPERTIES))
def test_declared_property_holds(name, prop, sphere3):
    CHECKS[prop.kind](name, prop, sphere3)


def _lbo_like(mesh):
    """The regular metric: eigenvalues scale as β⁻² and a shear changes the spectrum by ≈ 37 %
    (neither scale- nor affine-invariant)."""
    from shaperep.geometry.operators import cotan_stiffness, mass_matrix

    return cotan_stiffness(mesh), mass_matrix(mesh)


def _embedding_weighted(mesh):
    """A mass weighted by the x coordinate: folding the sheet moves x, not the edge lengths
    (not intrinsic)."""
    from shaperep.geometry.operators import conformal_mass, cotan_stiffness

    x = mesh.vertices[:, 0] / mesh.bbox_diagonal()
    return cotan_stiffness(mesh), conformal_mass(mesh, vertex_weights=1.0 + 4.0 * x**2)


#: For each checkable kind, an operator that provably lacks it (independent of what the
#: registry holds, so a new plug-in never changes which method this test picks).
LACKING = {"scale-invariant": _lbo_like, "intrinsic": _embedding_weighted,
           "affine-invariant": _lbo_like}


@pytest.mark.parametrize("kind", sorted(LACKING))
def test_property_checks_can_fail(kind, sphere3, monkeypatch):
    """Each check rejects an operator that lacks the property (the checks are not vacuous)."""
    from shaperep.method import Method, Property

    lacking = Method(name="lacks-it", description="a counter-example", operator=LACKING[kind])
    known = registry.get
    monkeypatch.setattr(registry, "get", lambda n: lacking if n == "lacks-it" else known(n))
    with pytest.raises(AssertionError):
        CHECKS[kind]("lacks-it", Property(kind), sphere3)


def test_every_checkable_kind_has_a_counter_example():
    assert set(LACKING) == set(CHECKS) - {"equals"}


def test_unknown_method_lists_known_ones():
    with pytest.raises(MethodError, match=r"known: .*lbo"):
        registry.get("no-such-metric")


@pytest.mark.parametrize("name", [n for n in NAMES if registry.get(n).has_alpha])
@pytest.mark.parametrize("bad", [{"alpha": 1.5}, {"alpha": -0.1}, {"nope": 1}])
def test_bad_parameters_are_clear_errors(name, bad, sphere2):
    with pytest.raises(MethodError):
        registry.get(name).build(sphere2, **bad)
