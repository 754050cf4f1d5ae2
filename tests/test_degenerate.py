"""The degenerate suite: every named engine against dense LAPACK on problems with exact
eigenvalue clusters, each on several round-off variants of itself.

Truth is ``scipy.linalg.eigh`` (dense LAPACK). Shapes: plain icospheres (icosahedral symmetry:
clusters of multiplicity 3, 4 and 5; built in code), the symmetric barbell, the bumped sphere's
graph Laplacian (all three variants: the bumps do not change the connectivity, so its clusters
are exact), the collection's torus (mirror), and every registered operator method. k values cut
clusters and end them. Round-off is a test input — the vertex order permuted, the entries
perturbed at 1e-15 relative, the problem scaled — so a result that depends on the last bits
(the BLAS kernel's rounding: OpenBLAS Haswell and Sandybridge kernels round differently) cannot
land: before the deflated bands, the default engine failed on the first case here under the
Haswell kernel and passed under Sandybridge.

Asserted: eigenvalues to 1e-8 relative to λ_k; subspaces equal by principal angles where k ends
a cluster; the certificate's counts and its cut-cluster flag equal what the dense spectrum says.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp
from conftest import full_tier_except

from shaperep import registry
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh
from shaperep.spectral.eigen import solve_eigenbasis
from shaperep.spectral.engine.certificate import CLUSTER_RTOL

ENGINES = ["ldlt", "arpack"]
VARIANTS = ["as-is", "permuted", "perturbed", "scaled"]
SCALE = (3.7, 0.3)  # S × 3.7, M × 0.3: eigenvalues × 3.7 / 0.3


def _variant(stiffness, mass, variant: str, seed: int = 0):
    """(S', M', perm, factor): the round-off variant, the permutation of its unknowns (None:
    identity) and the factor its eigenvalues carry."""
    s, m = sp.csr_matrix(stiffness), sp.csr_matrix(mass)
    if variant == "permuted":
        perm = np.random.default_rng(seed).permutation(s.shape[0])
        return s[perm][:, perm], m[perm][:, perm], perm, 1.0
    if variant == "perturbed":
        rng = np.random.default_rng(seed)
        noisy = s.copy()
        noisy.data = noisy.data * (1 + 1e-15 * rng.standard_normal(noisy.nnz))
        noisy = ((noisy + noisy.T) * 0.5).tocsr()
        m2 = m.copy()
        m2.data = m2.data * (1 + 1e-15 * rng.standard_normal(m2.nnz))
        return noisy, ((m2 + m2.T) * 0.5).tocsr(), None, 1.0
    if variant == "scaled":
        return s * SCALE[0], m * SCALE[1], None, SCALE[0] / SCALE[1]
    return s, m, None, 1.0


def _truth(stiffness, mass, count: int) -> tuple[np.ndarray, np.ndarray]:
    return scipy.linalg.eigh(sp.csr_matrix(stiffness).toarray(),
                             sp.csr_matrix(mass).toarray(), subset_by_index=[0, count - 1])


def _clusters(lam: np.ndarray, k: int) -> tuple[int, int]:
    """(start, end) of λ_k's cluster in the true spectrum lam (≥ k + 1 values)."""
    delta = CLUSTER_RTOL * max(abs(lam[k - 1]), 1e-300) * 4
    start = k - 1
    while start > 0 and lam[start] - lam[start - 1] <= delta:
        start -= 1
    end = k
    while end < len(lam) and lam[end] - lam[end - 1] <= delta:
        end += 1
    return start, end


def _check(stiffness, mass, k: int, engine: str, truth) -> None:
    lam_true, phi_true = truth
    start, end = _clusters(lam_true, k)
    basis = solve_eigenbasis(stiffness, mass, k, engine)
    scale = abs(lam_true[k - 1])
    np.testing.assert_allclose(basis.eigenvalues, lam_true[:k], rtol=0, atol=1e-8 * scale)
    cert = basis.info["certificate"]
    assert cert["k_cluster_start"] == start
    assert cert["k_cluster_end"] == end
    assert cert["cluster_cut"] == (end > k)
    if end == k:  # k ends a cluster: the first-k subspace is unique
        overlap = phi_true[:, :k].T @ (sp.csr_matrix(mass) @ basis.eigenvectors)
        cosines = np.linalg.svd(overlap, compute_uv=False)
        assert cosines.min() > 1 - 1e-8  # every principal angle ≤ ~1e-4 rad


def _problem(spec: str, method: str, params: dict | None = None):
    mesh = load_mesh(spec)
    plugin = registry.get(method)
    return plugin.build(mesh, **plugin.resolve({**plugin.example, **(params or {})}))


@pytest.fixture(scope="module")
def sphere3_lbo():
    s, m = _problem("procedural:sphere:3", "lbo")
    return s, m, _truth(s, m, 60)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("k", [20, 21, 25, 36])  # 20 cuts the 5-fold cluster 17–21; 21 ends it
def test_plain_icosphere_lbo(sphere3_lbo, engine, variant, k):
    s, m, (lam, phi) = sphere3_lbo
    s2, m2, perm, factor = _variant(s, m, variant)
    phi2 = phi[perm] if perm is not None else phi / np.sqrt(SCALE[1]) ** (variant == "scaled")
    _check(s2, m2, k, engine, (lam * factor, phi2))


@pytest.fixture(scope="module", params=["combinatorial", "random-walk", "symmetric"])
def bumped_graph(request):
    s, m = _problem("procedural:bumpy-sphere:3", "graph-laplacian",
                    {"variant": request.param})
    return s, m, _truth(s, m, 70)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("k", [20, 31, 33, 60])  # 31 cuts the 5-fold cluster 29–33
def test_bumped_sphere_graph_laplacian_default_engine(bumped_graph, variant, k):
    """The issue's failing case (random-walk, k = 31) and its neighbours, default engine."""
    s, m, (lam, phi) = bumped_graph
    s2, m2, perm, factor = _variant(s, m, variant, seed=k)
    phi2 = phi[perm] if perm is not None else phi / np.sqrt(SCALE[1]) ** (variant == "scaled")
    _check(s2, m2, k, "ldlt", (lam * factor, phi2))


@pytest.mark.parametrize("k", [31, 33])
def test_bumped_sphere_graph_laplacian_arpack(bumped_graph, k):
    s, m, truth = bumped_graph
    _check(s, m, k, "arpack", truth)


OPERATOR_METHODS = [name for name in registry.names() if not registry.get(name).fitted]


@pytest.mark.parametrize("method", full_tier_except(OPERATOR_METHODS,
                                                    keep={"lbo", "graph-laplacian"}))
@pytest.mark.parametrize("engine", ENGINES)
def test_every_operator_method_on_the_plain_icosphere(method, engine):
    """Every registered operator method at a k that cuts a cluster and one that ends it (the
    k values are read off the true spectrum: the metrics differ)."""
    s, m = _problem("procedural:sphere:3", method)
    lam, phi = _truth(s, m, 60)
    ends = [k for k in range(10, 50) if _clusters(lam, k)[1] == k]
    cuts = [k for k in range(10, 50) if _clusters(lam, k)[1] > k]
    for k in ([ends[0]] if ends else []) + ([cuts[0]] if cuts else []):
        _check(s, m, k, engine, (lam, phi))


@pytest.fixture(scope="module")
def sphere4_lbo():
    s, m = _problem("procedural:sphere:4", "lbo")
    return s, m, _truth(s, m, 60)


@pytest.mark.slow
@pytest.mark.parametrize("k", [24, 25, 49, 50])
def test_plain_icosphere_level4_lbo(sphere4_lbo, k):
    s, m, truth = sphere4_lbo
    for engine in ENGINES:
        _check(s, m, k, engine, truth)


@pytest.mark.parametrize("k", [12, 30, 50])
def test_barbell(k):
    s, m = _problem("procedural:barbell:1", "lbo")
    truth = _truth(s, m, 60)
    for engine in ENGINES:
        _check(s, m, k, engine, truth)


@pytest.fixture(scope="module")
def torus_lbo(mirror):
    path = mirror / "collection" / "torus.obj"
    if not path.exists():
        pytest.skip("collection torus not in the mirror")
    mesh: Mesh = load_mesh(str(path))
    plugin = registry.get("lbo")
    s, m = plugin.build(mesh, **plugin.resolve({}))
    return s, m, _truth(s, m, 60)


@pytest.mark.slow
@pytest.mark.mirror
@pytest.mark.parametrize("k", [20, 21, 40])
def test_collection_torus(torus_lbo, k):
    s, m, truth = torus_lbo
    for engine in ENGINES:
        _check(s, m, k, engine, truth)
