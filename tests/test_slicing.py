"""The inertia-verified slicing engine (shaperep.spectral.engine) against the ARPACK baseline.

Small procedural meshes (642 / 2562 vertices) so the file runs in well under a minute; the
horse runs too when the mesh mirror is available. No timing assertions.
"""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import REPO

from shaperep import registry
from shaperep.errors import NumericalError
from shaperep.geometry.sources import load_mesh
from shaperep.spectral.checks import relative_residuals
from shaperep.spectral.engine import factor as fx
from shaperep.spectral.engine import merge, slicing
from shaperep.spectral.engine.bands import BandSolver, SlicingError
from shaperep.spectral.engine.pardiso import load_pardiso
from shaperep.spectral.engine.pool import Pool
from shaperep.spectral.engine.reference import default_shift, start_vector
from shaperep.spectral.engine.slicing import eigsh_sliced


def build(mesh_name: str, alpha: float = 0.5, **extra) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    s, m = registry.get("interpolated").build(load_mesh(mesh_name), alpha=alpha, **extra)
    return sp.csr_matrix(s), sp.csr_matrix(m)


@pytest.fixture(scope="module")
def sphere4():
    return build("procedural:bumpy-sphere:4")  # 2562 vertices


@pytest.fixture(scope="module")
def sphere3():
    return build("procedural:bumpy-sphere:3")  # 642 vertices


def baseline(stiffness, mass, k):
    lam, phi = spla.eigsh(sp.csc_matrix(stiffness), k, M=sp.csc_matrix(mass),
                          sigma=default_shift(stiffness, mass), which="LM",
                          v0=start_vector(stiffness.shape[0]), tol=1e-12)
    order = np.argsort(lam)
    return lam[order], phi[:, order]


def assert_agrees(result, stiffness, mass, ref_lam, ref_phi, rtol=1e-8):
    k = len(result.eigenvalues)
    lam, phi = result.eigenvalues, result.eigenvectors
    assert lam.shape == (k,) and phi.shape == (stiffness.shape[0], k)
    assert np.all(np.diff(lam) >= 0)
    assert abs(lam[0] - ref_lam[0]) <= 1e-8 * ref_lam[k - 1]  # λ₁ ≈ 0: absolute
    np.testing.assert_allclose(lam[1:], ref_lam[1:k], rtol=rtol, atol=0)
    assert relative_residuals(stiffness, mass, lam, phi).max() <= 1e-8
    gram = phi.T @ (mass @ phi)
    assert np.abs(gram - np.eye(k)).max() < 1e-8
    # same invariant subspace: ours lies in the reference's (which has a few extra pairs)
    sv = np.linalg.svd(phi.T @ (mass @ ref_phi), compute_uv=False)
    assert sv.min() > 1 - 1e-8


@pytest.fixture(scope="module")
def sphere4_ref(sphere4):
    return baseline(*sphere4, 96)


@pytest.mark.parametrize(("workers", "backend"), [(1, "auto"), (2, "auto"), (2, "pardiso")])
def test_matches_baseline(sphere4, sphere4_ref, workers, backend):
    if backend == "pardiso" and not fx.pardiso_available():
        pytest.skip("MKL PARDISO not installed")
    stiffness, mass = sphere4
    result = eigsh_sliced(stiffness, mass.diagonal(), 90, workers=workers, backend=backend)
    assert_agrees(result, stiffness, mass, *sphere4_ref)
    stats = result.stats
    assert stats["bands"] >= 2 and stats["backend"] in fx.BACKENDS
    counts = stats["counts"]
    shifts = sorted(counts)
    assert counts[shifts[0]] == 0 and max(counts.values()) >= 90
    for lo, hi, m in stats["intervals"]:
        assert m == counts[hi] - counts[lo] and int(np.sum((sphere4_ref[0] >= lo)
                                                           & (sphere4_ref[0] < hi))) <= m


def test_workers_do_not_change_the_result(sphere4):
    stiffness, mass = sphere4
    one = eigsh_sliced(stiffness, mass, 90, workers=1)
    two = eigsh_sliced(stiffness, mass, 90, workers=2)
    assert one.stats["shifts"] == two.stats["shifts"]
    np.testing.assert_allclose(one.eigenvalues, two.eigenvalues, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(one.eigenvectors, two.eigenvectors, rtol=0, atol=1e-12)
    again = eigsh_sliced(stiffness, mass, 90, workers=2)
    assert np.array_equal(again.eigenvalues, two.eigenvalues)


@pytest.mark.parametrize("backend", fx.BACKENDS)
def test_inertia_counts_equal_dense_counts(sphere3, backend):
    if backend == "pardiso" and not fx.pardiso_available():
        pytest.skip("MKL PARDISO not installed")
    if backend == "qdldl" and not fx.qdldl_available():
        pytest.skip("qdldl not installed")
    stiffness, mass = sphere3
    dense = scipy.linalg.eigh(stiffness.toarray(), mass.toarray(), eigvals_only=True)
    pencil = fx.Pencil.build(stiffness, mass)
    factor = fx.make_factor(pencil, fx.make_ordering(pencil, backend))
    for index in (0, 1, 7, 40, 150, 400):  # shifts midway between consecutive eigenvalues
        sigma = 0.5 * (dense[index] + dense[index + 1]) if index else -1e-3
        assert factor.factor(sigma) == int(np.sum(dense < sigma)), (backend, sigma)
        x = factor.solve(np.ones(pencil.n))
        a = (stiffness - sigma * mass)
        assert np.linalg.norm(a @ x - 1) < 1e-8 * np.linalg.norm(x) * spla.norm(a, 1)


def test_qdldl_zero_pivot_is_caught():
    if not fx.qdldl_available():
        pytest.skip("qdldl not installed")
    stiffness = sp.csr_matrix(np.array([[1.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]]))
    pencil = fx.Pencil.build(stiffness, np.ones(3))
    factor = fx.make_factor(pencil, fx.make_ordering(pencil, "qdldl"))
    assert factor.factor(-0.5) == 0
    with pytest.raises(fx.FactorError):
        factor.factor(0.0)  # S is singular: qdldl's update would return a 0 pivot silently


def test_non_diagonal_mass():
    stiffness, mass = build("procedural:bumpy-sphere:4", alpha=0.3, mass="full")
    assert (mass - sp.diags(mass.diagonal())).nnz > 0
    ref = baseline(stiffness, mass, 66)
    result = eigsh_sliced(stiffness, mass, 60, workers=2)
    assert_agrees(result, stiffness, mass, *ref)


def test_ordering_is_reused_across_alpha(sphere4):
    stiffness, mass = sphere4
    _, other = build("procedural:bumpy-sphere:4", alpha=0.8)
    first = eigsh_sliced(stiffness, mass, 70, workers=1)
    reused = eigsh_sliced(stiffness, other, 70, workers=2, ordering=first.ordering)
    fresh = eigsh_sliced(stiffness, other, 70, workers=2)
    assert reused.stats["ordering_reused"] and not fresh.stats["ordering_reused"]
    assert reused.ordering is first.ordering
    np.testing.assert_allclose(reused.eigenvalues, fresh.eigenvalues, rtol=1e-13)
    np.testing.assert_allclose(reused.eigenvectors, fresh.eigenvectors, atol=1e-10)
    # a pickled ordering (another process) keeps the permutation and rebuilds the rest
    for backend in ("qdldl", "pardiso") if fx.pardiso_available() else ("qdldl",):
        made = eigsh_sliced(stiffness, mass, 70, workers=1, backend=backend)
        copy = pickle.loads(pickle.dumps(made.ordering))
        assert copy.live is None
        again = eigsh_sliced(stiffness, other, 70, workers=1, ordering=copy)
        assert again.stats["ordering_reused"] and again.stats["backend"] == backend
        np.testing.assert_allclose(again.eigenvalues, fresh.eigenvalues, rtol=1e-11, atol=1e-11)
    # another pattern: the ordering is not used
    small, small_mass = build("procedural:bumpy-sphere:3")
    assert not eigsh_sliced(small, small_mass, 20, ordering=first.ordering).stats[
        "ordering_reused"]


def test_bad_shift_plan_recovers(sphere4, sphere4_ref, monkeypatch):
    stiffness, mass = sphere4
    lam = sphere4_ref[0]
    # one huge interval, then a top far below λ_k: split and extended until verified
    shifts = [lam[3] * 0.999 + lam[4] * 0.001, 0.5 * (lam[70] + lam[71])]
    result = eigsh_sliced(stiffness, mass, 90, workers=2, shifts=shifts, band=25)
    assert_agrees(result, stiffness, mass, *sphere4_ref)
    assert all(m <= 2 * 25 for _, _, m in result.stats["intervals"])
    # a band that loses a pair (as ARPACK might) is detected by its count and redone
    original, calls = BandSolver.band, []

    def lossy(self, lo, hi, m, row0):
        out = original(self, lo, hi, m, row0)
        calls.append(m)
        if len(calls) == 2 and out["ok"]:
            out["lam"], out["found"] = out["lam"][:-1], out["found"] - 1
        return out

    monkeypatch.setattr(BandSolver, "band", lossy)
    repaired = eigsh_sliced(stiffness, mass, 90, workers=1)
    assert repaired.stats["bands"] == len(calls) - 1  # the lossy band was redone as two
    assert_agrees(repaired, stiffness, mass, *sphere4_ref)


def test_backend_fallback(sphere4, sphere4_ref, monkeypatch):
    stiffness, mass = sphere4
    monkeypatch.setattr(fx, "qdldl_available", lambda: False)
    monkeypatch.setattr(fx, "pardiso_available", lambda: False)
    assert slicing.choose_backend(stiffness.shape[0]) == "superlu"
    assert slicing.choose_backend(10**6) == "superlu"
    monkeypatch.setattr(fx, "qdldl_available", lambda: True)
    assert slicing.choose_backend(10**6) == "superlu"  # METIS beats qdldl's AMD when large
    monkeypatch.setattr(fx, "metis_available", lambda: False)
    assert slicing.choose_backend(10**6) == "qdldl"
    monkeypatch.setattr(fx, "pardiso_available", lambda: True)
    assert slicing.choose_backend(10**6) == "pardiso"
    assert slicing.choose_backend(1000) == "qdldl"
    monkeypatch.setattr(fx, "qdldl_available", lambda: False)
    monkeypatch.setattr(fx, "pardiso_available", lambda: False)
    monkeypatch.setattr(fx, "metis_available", lambda: True)
    result = eigsh_sliced(stiffness, mass, 90, workers=2)
    assert result.stats["backend"] == "superlu" and result.stats["ordering"] == "metis"
    assert_agrees(result, stiffness, mass, *sphere4_ref)
    monkeypatch.setitem(sys.modules, "pymetis", None)  # no METIS either: COLAMD
    result = eigsh_sliced(stiffness, mass, 90, workers=1)
    assert result.stats["ordering"] == "colamd"
    assert_agrees(result, stiffness, mass, *sphere4_ref)
    # no inertia from SuperLU (it pivoted off the diagonal): the whole solve moves to qdldl,
    # and the result says so (there is no unverified path)
    monkeypatch.setattr(fx.SuperLUFactor, "factor", lambda self, sigma: None)
    with pytest.raises(SlicingError, match="no inertia count and qdldl is not installed"):
        eigsh_sliced(stiffness, mass, 90, workers=1)
    monkeypatch.setattr(fx, "qdldl_available", lambda: True)
    result = eigsh_sliced(stiffness, mass, 90, workers=1, backend="superlu")
    assert result.stats["backend"].startswith("qdldl (the chosen backend gave no inertia")
    assert result.certificate is not None and result.certificate.k == 90
    assert_agrees(result, stiffness, mass, *sphere4_ref)


def test_clean_errors(sphere3):
    stiffness, mass = sphere3
    shifted = stiffness - 5.0 * sp.diags(mass.diagonal())  # indefinite "stiffness"
    with pytest.raises(NumericalError, match="not positive semidefinite") as info:
        eigsh_sliced(shifted, mass, 20)
    assert "\n" not in str(info.value)
    bad = mass.diagonal().copy()
    bad[5] = 0.0
    with pytest.raises(NumericalError, match="mass matrix is not positive definite"):
        eigsh_sliced(stiffness, bad, 20)
    with pytest.raises(NumericalError, match="k = 0"):
        eigsh_sliced(stiffness, mass, 0)
    with pytest.raises(NumericalError, match="unknown backend"):
        eigsh_sliced(stiffness, mass, 20, backend="cholmod")
    assert issubclass(SlicingError, NumericalError)


def test_no_shared_memory_left_behind(sphere4):
    from shaperep.spectral.engine import pool as workers

    seen = []
    enter = workers.Pool.__enter__

    def record(self):
        out = enter(self)
        seen.extend(p.pid for p in self._procs)
        return out

    workers.Pool.__enter__ = record
    try:
        eigsh_sliced(*sphere4, 40, workers=2, backend="pardiso" if fx.pardiso_available()
                     else "auto")
    finally:
        workers.Pool.__enter__ = enter
    assert len(seen) == 2
    for pid in seen:
        assert not list(Path("/dev/shm").glob(f"*{pid}*"))


def _thread_counts(task):
    from threadpoolctl import threadpool_info

    # BLAS libraries only: Intel OpenMP resets its own default after fork, but MKL keeps
    # its thread setting (1), and nothing else here uses OpenMP
    return {info["internal_api"]: info["num_threads"] for info in threadpool_info()
            if info["user_api"] == "blas"}


def test_workers_run_single_threaded():
    if fx.pardiso_available():
        load_pardiso()
    with Pool(2, _thread_counts) as pool:
        counts = pool.map([0, 1, 2])
    assert all(set(c.values()) == {1} for c in counts), counts


def test_worker_failure_cleans_up(sphere4, monkeypatch):
    import multiprocessing

    def broken(self, lo, hi, m, row0):
        raise ValueError("boom in a band")

    monkeypatch.setattr(BandSolver, "band", broken)
    with pytest.raises(ValueError, match="boom in a band"):
        eigsh_sliced(*sphere4, 60, workers=2)
    assert multiprocessing.active_children() == []


def _solve_in_daemon(matrices):
    return eigsh_sliced(*matrices, 40, workers=2).stats["workers"]


def test_inside_a_daemonic_pool_worker(sphere3):
    import multiprocessing

    with multiprocessing.get_context("fork").Pool(1) as pool:
        assert pool.apply(_solve_in_daemon, (sphere3,)) == 1  # no grandchildren: in-process


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_workers(tmp_path, signum):
    script = tmp_path / "run.py"
    # a shell starts background jobs with SIGINT ignored, and a child inherits that: restore
    # the default, as for a user at a terminal (else the test fails when pytest runs with &)
    script.write_text(textwrap.dedent("""
        import signal, sys
        signal.signal(signal.SIGINT, signal.default_int_handler)
        from shaperep import registry
        from shaperep.geometry.sources import load_mesh
        from shaperep.spectral.engine import pool as workers
        from shaperep.spectral.engine.slicing import eigsh_sliced
        enter = workers.Pool.__enter__
        def announce(self):
            out = enter(self)
            print(*[p.pid for p in self._procs], flush=True)
            return out
        workers.Pool.__enter__ = announce
        s, mass = registry.get("interpolated").build(load_mesh("procedural:bumpy-sphere:5"),
                                                     alpha=0.5)
        eigsh_sliced(s, mass, 600, workers=2)
    """))
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                            env=env)
    pids = [int(p) for p in proc.stdout.readline().split()]
    assert len(pids) == 2
    time.sleep(0.5)
    proc.send_signal(signum)
    assert proc.wait(timeout=20) in (128 + signum, -signum, 1)  # SystemExit / interrupted
    time.sleep(0.5)
    for pid in pids:
        status = Path(f"/proc/{pid}/status")
        assert not status.exists() or "zombie" in status.read_text()
        assert not list(Path("/dev/shm").glob(f"__KMP_REGISTERED_LIB_{pid}_*"))


def test_exactly_repeated_eigenvalues():
    """Icosahedral symmetry: eigenvalues with multiplicity up to 5, some split by boundaries."""
    from shaperep.geometry.mesh import Mesh
    from shaperep.geometry.procedural import icosphere

    vertices, faces = icosphere(3)  # 642 vertices, no bumps
    method = registry.get("lbo")
    stiffness, mass = method.build(Mesh(vertices, faces), **method.resolve({}))
    stiffness, mass = sp.csr_matrix(stiffness), sp.csr_matrix(mass)
    dense_lam, dense_phi = scipy.linalg.eigh(stiffness.toarray(), mass.toarray())
    gaps = np.diff(dense_lam) / dense_lam[1:].clip(1e-12)
    k = int(np.flatnonzero(gaps[:100] > 1e-6)[-1]) + 1  # the end of a cluster
    assert np.sum(gaps[1:k] < 1e-10) >= 10  # many exact multiplicities below k
    for workers in (1, 2):
        result = eigsh_sliced(stiffness, mass, k, workers=workers, band=12)
        assert_agrees(result, stiffness, mass, dense_lam, dense_phi[:, :k + 10])


def test_small_problem_uses_dense():
    stiffness, mass = build("procedural:bumpy-sphere:2")  # 162 vertices
    result = eigsh_sliced(stiffness, mass, 30)
    ref = scipy.linalg.eigh(stiffness.toarray(), mass.toarray(), eigvals_only=True)[:30]
    assert result.stats["backend"] == "dense"
    np.testing.assert_allclose(result.eigenvalues[1:], ref[1:], rtol=1e-10)


def test_horse(mirror):
    stiffness, mass = build("horse_ref")
    ref = baseline(stiffness, mass, 46)
    assert_agrees(eigsh_sliced(stiffness, mass, 40, workers=2), stiffness, mass, *ref)


@pytest.mark.parametrize("threads", [1, 2])
def test_merge_rayleigh_ritz_fixes_non_orthogonal_neighbours(sphere3, threads):
    """Three bands of exact pairs (dense LAPACK), the second band's first vector mixed with
    1e-6 of the first band's last: the merge finds that neighbour product above ORTHO_FIX,
    Rayleigh–Ritzes the two bands (one fix) and returns M-orthonormal pairs with the exact
    eigenvalues — computing the neighbours' products in threads or not."""
    stiffness, mass = sphere3
    lam, phi = scipy.linalg.eigh(stiffness.toarray(), mass.toarray(), subset_by_index=[0, 29])
    phi = phi.copy()
    phi[:, 10] = (phi[:, 10] + 1e-6 * phi[:, 9]) / np.sqrt(1 + 1e-12)
    sq = np.sqrt(mass.diagonal())
    ctx = type("Ctx", (), {"sq": sq, "mass": mass, "mass_diag": mass.diagonal(),
                           "stiffness": stiffness,
                           "rows": type("Rows", (), {"array": np.ascontiguousarray(phi.T)})})
    done = [{"lam": lam[a:a + 10].copy(), "vecs": None, "row0": a, "found": 10}
            for a in (0, 10, 20)]
    merged, rows, fixes, all_lam, all_rows = merge.merge_bands(ctx, done, 30, threads)
    assert fixes == 1
    gram = rows @ (mass @ rows.T)
    assert np.abs(gram - np.eye(30)).max() <= 1e-12
    np.testing.assert_allclose(merged, lam, rtol=1e-10, atol=1e-12 * lam.max())
    np.testing.assert_array_equal(all_lam, merged)
    np.testing.assert_array_equal(all_rows, rows)


def test_certificate_counts_from_the_bands_without_a_factorisation(sphere4, monkeypatch):
    """The certificate's two shifts sit within the rounding margin of λ_k's cluster; with the
    near pairs' residual bound (Kahan) they are counted from the bands' eigenvalues, with no
    factorisation, and the counts equal those of a factorisation at the same shifts."""
    stiffness, mass = sphere4
    factorised = []
    original = slicing.count

    def spy(factor, sigma):
        factorised.append(sigma)
        return original(factor, sigma)

    real_certify = slicing._certify

    def certify_spied(*args):
        monkeypatch.setattr(slicing, "count", spy)
        try:
            return real_certify(*args)
        finally:
            monkeypatch.setattr(slicing, "count", original)

    monkeypatch.setattr(slicing, "_certify", certify_spied)
    result = eigsh_sliced(stiffness, mass, 120, workers=1)
    assert factorised == []
    c = result.certificate
    pencil = fx.Pencil.build(stiffness, mass)
    factor = fx.make_factor(pencil, fx.make_ordering(pencil, "qdldl"))
    assert factor.factor(c.shift_below) == c.count_below
    assert factor.factor(c.shift_above) == c.count_above == 120
