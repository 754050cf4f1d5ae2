"""The parent's step after the bands: stack their eigenvectors in order and make
neighbouring bands M-orthogonal. Bands are computed apart (their own shift-invert runs), so
pairs of two neighbouring bands close in λ can come out slightly non-orthogonal; those two bands
are Rayleigh–Ritzed together. (Bands further apart are orthogonal to within residual / gap:
:func:`shaperep.spectral.checks.banded_orthonormality` bounds that on the final basis.)"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.linalg

from shaperep.spectral.engine.bands import BandSolver
from shaperep.spectral.threads import thread_map

ORTHO_FIX = 1e-10  # |φ_iᵀ M φ_j| between neighbouring bands above this: Rayleigh–Ritz


def merge_bands(ctx: BandSolver, done: list[dict], k: int, threads: int = 1
                ) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, np.ndarray]:
    """Stack the bands' rows in order, Rayleigh–Ritz non-orthogonal neighbours, keep k.
    The neighbours' M-products are formed in ``threads`` threads.

    Returns eigenvalues (k,), eigenvector rows (k, n) (row i = φ_i), the number of fixes, and
    every band's pairs: eigenvalues (N(top),) — all eigenvalues below the top boundary — and
    their rows (N(top), n), whose first k are the first two.
    """
    lam = np.concatenate([r["lam"] for r in done])
    rows = ctx.rows.array
    contiguous = (all(r["vecs"] is None for r in done) and done[0]["row0"] == 0
                  and all(a["row0"] + a["found"] == b["row0"]
                          for a, b in itertools.pairwise(done)))
    if contiguous:
        phi = rows[:len(lam)]
    else:
        phi = np.vstack([r["vecs"].T if r["vecs"] is not None
                         else rows[r["row0"]:r["row0"] + r["found"]] for r in done])
    edges = np.cumsum([0] + [r["found"] for r in done])
    pairs = [(slice(edges[i], edges[i + 1]), slice(edges[i + 1], edges[i + 2]))
             for i in range(len(done) - 1)]

    def cross_max(pair: tuple[slice, slice]) -> float:
        cross = phi[pair[0]] @ mass_times_rows(ctx, phi[pair[1]])
        return float(np.abs(cross).max()) if cross.size else 0.0

    fixes = 0
    # every neighbour product at once, in threads (the usual case: none needs a fix); a fix
    # changes its bands, so from the first one on the pairs are redone in order, as one loop
    needed = [m > ORTHO_FIX for m in thread_map(cross_max, pairs, threads)]
    first = needed.index(True) if any(needed) else len(pairs)
    for sa, sb in pairs[first:]:
        if cross_max((sa, sb)) > ORTHO_FIX:
            both = slice(sa.start, sb.stop)
            q = phi[both]
            theta, y = scipy.linalg.eigh(q @ (ctx.stiffness @ q.T), q @ mass_times_rows(ctx, q))
            phi[both], lam[both] = y.T @ q, theta
            fixes += 1
    return lam[:k].copy(), phi[:k], fixes, lam, phi


def mass_times_rows(ctx: BandSolver, rows: np.ndarray) -> np.ndarray:
    """M Φ for Φ given as rows (p, n): returns (n, p) (a diagonal M by its exact diagonal,
    not the square of the bands' √M)."""
    diag = ctx.mass_diag
    if diag is not None:
        return (rows * diag).T
    return ctx.mass @ rows.T
