"""The engine's tasks: inertia counts and bands of eigenpairs by shift-invert with deflation.

A :class:`BandSolver` is built in the parent before the workers fork (they inherit the
matrices, the factorisation object and the shared rows). Its tasks:

* ``("count", σ)`` → (σ', N(σ')): the number of eigenvalues below σ' from the inertia of
  S − σ'M (Sylvester), σ' = σ or σ nudged up slightly when S − σM factors badly;
* ``("band", lo, hi, m, row0)`` → the m eigenpairs in [lo, hi), vectors written to the shared
  rows row0 … row0 + m − 1.

Why deflation (the root cause of the engine's failures in exact clusters): ARPACK is a
single-vector Lanczos method. In exact arithmetic its Krylov space holds *one* direction per
distinct eigenvalue, so every further copy of a repeated eigenvalue (the 3-, 4- and 5-fold
clusters of a symmetric mesh) appears only through round-off — which BLAS kernel ran decides
whether it does. A band that the count says holds m pairs but that returned fewer is therefore
not re-split (a cluster cannot be split) but *deflated*: ARPACK runs again on the operator with
the pairs found so far projected out, P (S − σM)⁻¹ M P with P = I − ΦΦᵀM, whose start vector
now has a component in the missing copies' directions. Each round finds at least one more copy
of every incomplete cluster, so the number of rounds is bounded by the largest multiplicity,
whatever the kernel's rounding. A final Rayleigh–Ritz on the band's vectors makes the pairs
exactly M-orthonormal within the band.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from shaperep.errors import NumericalError
from shaperep.spectral.engine import factor as fx
from shaperep.spectral.engine.pool import SharedRows
from shaperep.spectral.engine.reference import SEED

RESIDUAL_GOAL = 1e-9  # a band whose pairs are worse than this is re-run with tol / 100
MAX_DEFLATIONS = 8  # deflated rounds per band: ≥ the largest multiplicity of a symmetric mesh
#: ARPACK's Lanczos basis size per band, ncv = NCV_FACTOR · nev + 1 (at least 20). Its own cost
#: is the reorthogonalisation against ncv vectors (BLAS-2, memory-bound), while the number of
#: solves hardly depends on ncv: measured quiet (17 Dec, 4 interleaved runs, docs/engine.md),
#: 1.5 against the textbook 2 cut the centaur's k = 500 solve 9 % and the horse's 5 % with the
#: same solves (1520 vs 1492); 1.25 needed 17 % more solves and was slower; 2.5 slower still
NCV_FACTOR = 1.5


class SlicingError(NumericalError):
    """Spectrum slicing could not produce verified eigenpairs."""


class BandSolver:
    """The worker side: count and band tasks. Built in the parent before the fork, so every
    worker inherits the matrices, its factorisation object and the shared rows."""

    def __init__(self, pencil: fx.Pencil, factor: fx.Factor, rows: SharedRows, tol: float):
        self.pencil, self.factor, self.rows, self.tol = pencil, factor, rows, tol
        n = pencil.n
        self.v0 = np.random.default_rng(SEED).standard_normal(n)
        self.stiffness = sp.csr_matrix((pencil.s_data, pencil.indices, pencil.indptr), (n, n))
        self.mass = sp.csr_matrix((pencil.m_data, pencil.indices, pencil.indptr), (n, n))
        self.mass_diag = d = pencil.mass_diag  # (n,) for a diagonal M, else None
        self.sq = None if d is None else np.sqrt(d)
        self.s_norm = float(spla.norm(self.stiffness, 1))
        pos = pencil.diag_pos  # the spectrum's scale, for the null pairs' residual
        self.lam_scale = float(np.mean(np.abs(pencil.s_data[pos])
                                       / np.maximum(np.abs(pencil.m_data[pos]), 1e-300)))

    def __call__(self, task: tuple) -> Any:
        if task[0] == "count":
            return count(self.factor, task[1])
        return self.band(*task[1:])

    def band(self, lo: float, hi: float, m: int, row0: int) -> dict:
        """The m eigenpairs in [lo, hi): shift-invert at the centre, deflated until all m are
        found, written to rows row0 … (or returned in ``vecs`` when they do not fit)."""
        n, out = self.pencil.n, {"lo": lo, "hi": hi, "m": m, "ok": False}
        centre = 0.5 * (lo + hi)
        start = time.perf_counter()
        for attempt in range(4):
            try:
                self.factor.factor(centre)
                break
            except fx.FactorError:
                centre += (hi - lo) * 1e-3 * (attempt + 1)
        else:
            out["error"] = "no stable factorisation at the band centre"
            return out
        out["factor_s"] = time.perf_counter() - start
        out.update(solve_s=0.0, arpack_s=0.0, solves=0, sigma=centre, tightened=0,
                   deflations=0)
        lam = np.empty(0)
        vec = np.empty((n, 0))
        worst = 0.0  # the largest relative residual of the pairs found so far
        for _ in range(MAX_DEFLATIONS + 1):
            missing = m - len(lam)
            nev = min(missing + max(2, math.ceil(0.05 * missing)), n - 2 - vec.shape[1])
            if nev < 1:
                break
            try:
                new_lam, new_vec, new_worst = self._inside(centre, nev, lo, hi, vec, out)
            except spla.ArpackNoConvergence:
                out["error"] = "ARPACK did not converge"
                return out
            if new_lam.size == 0:
                break
            lam, vec = np.concatenate([lam, new_lam]), np.hstack([vec, new_vec])
            worst = max(worst, new_worst)
            if len(lam) >= m:
                break
            out["deflations"] += 1
        if out["deflations"]:  # new vectors: their residuals are computed afresh
            lam, vec = self._rayleigh_ritz(vec)
            worst = float(self.residuals(lam, vec).max(initial=0.0))
        order = np.argsort(lam, kind="stable")
        lam, vec = lam[order], vec[:, order]
        out["residual"] = worst  # (the order does not change the largest)
        out.update(lam=lam, found=len(lam), ok=True, vecs=None, row0=row0)
        if row0 >= 0 and len(lam) <= m:  # rows row0 … row0 + m − 1 are this band's
            self.rows.array[row0:row0 + len(lam)] = vec.T
        else:
            out["vecs"] = vec
        return out

    def _inside(self, centre: float, nev: int, lo: float, hi: float, locked: np.ndarray,
                out: dict) -> tuple[np.ndarray, np.ndarray, float]:
        """Eigenpairs in [lo, hi) from nev nearest ``centre``, ``locked`` (n, p) projected out,
        and their largest relative residual; re-run with a 100× tighter tolerance when that
        misses :data:`RESIDUAL_GOAL`."""
        tol = self.tol
        for _ in range(2):
            lam, vec = self._arpack(centre, nev, tol, locked, out)
            inside = np.flatnonzero(np.isfinite(lam) & (lam >= lo) & (lam < hi))
            lam, vec = lam[inside], vec[:, inside]
            worst = float(self.residuals(lam, vec).max(initial=0.0))
            if worst <= RESIDUAL_GOAL:
                break
            tol, out["tightened"] = tol * 1e-2, 1
        return lam, vec, worst

    def _arpack(self, centre: float, nev: int, tol: float, locked: np.ndarray,
                out: dict) -> tuple[np.ndarray, np.ndarray]:
        """nev eigenpairs nearest ``centre``, shift-invert on the current factorisation, with
        the M-orthonormal columns of ``locked`` (n, p) deflated (p = 0: plain shift-invert)."""
        n = self.pencil.n
        ncv = min(n - 1, max(int(NCV_FACTOR * nev) + 1, 20))
        solve = self.factor.solve

        def timed(x: np.ndarray) -> np.ndarray:
            t = time.perf_counter()
            y = solve(x)
            out["solve_s"] += time.perf_counter() - t
            out["solves"] += 1
            return y

        start, solve_before = time.perf_counter(), out["solve_s"]
        try:
            if self.sq is not None:  # symmetric form: T = D^½ (S − σM)⁻¹ D^½, ψ = D^½ φ
                sq = self.sq
                y = locked * sq[:, None]  # orthonormal columns in the Euclidean product

                def project(v: np.ndarray) -> np.ndarray:
                    return v - y @ (y.T @ v) if y.shape[1] else v

                op = spla.LinearOperator(
                    (n, n), dtype=np.float64,
                    matvec=lambda v: project(sq * timed(sq * project(v.ravel()))))
                mu, vec = spla.eigsh(op, nev, which="LM", v0=project(self.v0), tol=tol,
                                     ncv=ncv)
                with np.errstate(divide="ignore"):
                    return centre + 1.0 / mu, vec / sq[:, None]
            mass = self.mass

            def project_m(x: np.ndarray) -> np.ndarray:  # P x = x − Φ Φᵀ M x
                return x - locked @ (locked.T @ (mass @ x)) if locked.shape[1] else x

            inv = spla.LinearOperator((n, n), dtype=np.float64,
                                      matvec=lambda v: project_m(timed(np.ravel(v))))
            return spla.eigsh(spla.aslinearoperator(self.stiffness), nev, M=mass,
                              sigma=centre, OPinv=inv, which="LM", v0=project_m(self.v0),
                              tol=tol, ncv=ncv)
        finally:
            out["arpack_s"] += time.perf_counter() - start - (out["solve_s"] - solve_before)

    def _rayleigh_ritz(self, vec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pairs of the pencil restricted to span(vec) (n, p): exactly M-orthonormal."""
        mv = self.mass @ vec
        theta, y = scipy.linalg.eigh(vec.T @ (self.stiffness @ vec), vec.T @ mv)
        return theta, vec @ y

    def residuals(self, lam: np.ndarray, vec: np.ndarray) -> np.ndarray:
        """(m,) ‖Sφ − λMφ‖ / ‖Sφ‖ (backward error ‖r‖ / (‖S‖₁‖φ‖) for λ ≈ 0)."""
        s_phi = self.stiffness @ vec
        r = np.linalg.norm(s_phi - (self.mass @ vec) * lam, axis=0)
        s = np.linalg.norm(s_phi, axis=0)
        null = np.abs(lam) <= 1e-9 * max(float(np.abs(lam).max(initial=0.0)), self.lam_scale)
        return np.where(null, r / (self.s_norm * np.linalg.norm(vec, axis=0)),
                        r / np.maximum(s, 1e-300))


def count(factor: fx.Factor, sigma: float) -> tuple[float, int | None]:
    """(σ', N(σ')) with σ' = σ or σ nudged up by ≤ 1e-5 relative if S − σM factors badly."""
    for attempt in range(5):
        shifted = sigma + attempt * 2e-6 * max(abs(sigma), 1e-300)
        try:
            return shifted, factor.factor(shifted)
        except fx.FactorError:
            continue
    raise SlicingError(f"S − σM cannot be factored stably near σ = {sigma:.6g}")
