"""The reference solvers: dense LAPACK (the truth, and the solver of every small problem) and
ARPACK shift-invert with SuperLU (the baseline), plus what every engine shares: the seeded start
vector, the ARPACK tolerance, the default shift, the one dense threshold and the one sign rule.

The baseline is what a user would write: ``scipy.sparse.linalg.eigsh(S, k, M, sigma=σ,
which="LM")`` with a small negative σ, started from a fixed seeded vector so runs are
deterministic.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from shaperep.errors import NumericalError

ARPACK_TOL = 1e-12
SEED = 20120101
#: problems with n ≤ this are solved by dense LAPACK whatever solver is asked (and counted by a
#: dense LDLᵀ): the one dense threshold of the package
DENSE_LIMIT = 600


def largest_entry_signs(phi: np.ndarray) -> np.ndarray:
    """The sign rule of every basis: sign (k,) of each column's entry of largest magnitude —
    the first such, as ``np.argmax(|φ|, axis=0)`` picks — or 0 for a zero column. From the
    column maxima and minima (reductions along the rows, no (n, k) temporary of |φ|); an exact
    tie |max| = |min| falls back to the argmax."""
    return signs_from_extremes(phi.max(axis=0), phi.min(axis=0), phi)


def signs_from_extremes(high: np.ndarray, low: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """:func:`largest_entry_signs` from the column maxima and minima ``high``, ``low`` (k,)
    already computed (a pass over Φ that has them); ``phi`` (n, k) is read only for exact
    ties."""
    signs = np.where(high > -low, 1.0, np.where(high < -low, -1.0, 0.0))
    ties = np.flatnonzero((high == -low) & (high != 0))
    if ties.size:
        rows = np.argmax(np.abs(phi[:, ties]), axis=0)
        signs[ties] = np.sign(phi[rows, ties])
    return signs


def start_vector(n: int) -> np.ndarray:
    """The fixed start vector (n,) of every ARPACK run (seed :data:`SEED`)."""
    return np.random.default_rng(SEED).standard_normal(n)


def default_shift(stiffness: sp.spmatrix, mass: sp.spmatrix) -> float:
    """A small negative shift σ = −1e-6 · mean(diag S / diag M), far below λ₁ yet safe."""
    ratio = stiffness.diagonal() / mass.diagonal()
    return -1e-6 * float(np.mean(ratio))


def solve_dense(stiffness, mass, k: int) -> tuple[np.ndarray, np.ndarray]:
    """All-dense LAPACK (``scipy.linalg.eigh`` subset): small problems only."""
    lam, phi = scipy.linalg.eigh(stiffness.toarray(), mass.toarray(), subset_by_index=[0, k - 1])
    return lam, phi


def solve_arpack(stiffness, mass, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Baseline: ARPACK shift-invert with SuperLU, fixed start vector."""
    sigma = default_shift(stiffness, mass)
    try:
        return spla.eigsh(sp.csc_matrix(stiffness), k, M=sp.csc_matrix(mass), sigma=sigma,
                          which="LM", v0=start_vector(stiffness.shape[0]), tol=ARPACK_TOL)
    except spla.ArpackNoConvergence as exc:
        raise NumericalError(f"ARPACK did not converge: {len(exc.eigenvalues)} of {k} "
                             "eigenpairs found") from None
    except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
        raise NumericalError(f"factorisation of S − σM failed ({exc})") from None
