"""Shared-budget selection of fragment functions (used by :mod:`shaperep.fitting.fragments`).

:func:`greedy_select` adds, one at a time, the candidate function with the largest lookahead
gain and orthonormalises the selection in the area inner product (CGS2);
:class:`GramSelection` holds the Gram matrix of every candidate so that the exact area error of
any per-part prefix allocation costs one k × k Cholesky, and refines the counts by exchanges.
Written by hand: no library selects a shared budget across non-orthogonal families.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg

DEPENDENT = 1e-8  # a function whose A-norm after orthogonalisation falls below this is skipped
RIDGE = 1e-10  # relative ridge on the unit-diagonal Gram matrix (dependent fragments)


def greedy_select(candidates: Sequence[tuple[np.ndarray, np.ndarray]], areas: np.ndarray,
                  x: np.ndarray, k: int, window: int = 4):
    """Greedy shared-budget selection with area orthonormalisation.

    Parameters
    ----------
    candidates : per part, (index (n_r,), functions (n_r, K_p)) with the part's functions in
        their own order (rows of the region given by ``index``).
    areas : (n,) inner-product weights a; x : (n, 3) the signal; k : the budget.
    window : lookahead; a part's score is max_L mean(gain of its next L ≤ window functions),
        each gain ‖rᵀAE‖² / ‖r‖²_A with r the function orthogonalised against the selection
        and E the current residual.

    Returns
    -------
    q (n, k') A-orthonormal, functions (n, k'), part_of (k',), index_in_part (k',), gains (k',)
    with k' = k unless every candidate is used or dependent.
    """
    n = len(areas)
    q = np.zeros((n, k))
    chosen = np.zeros((n, k))
    part_of, index_in, gains = [], [], []
    residual = np.array(x, dtype=np.float64)
    n_parts = len(candidates)
    nxt = [0] * n_parts
    pending: list[list[tuple[int, np.ndarray, np.ndarray, float]]] = [[] for _ in range(n_parts)]

    def orth(v: np.ndarray, t: int) -> np.ndarray:
        for _ in range(2):  # CGS2: classical Gram–Schmidt, twice, is orthogonal to round-off
            v = v - q[:, :t] @ (q[:, :t].T @ (areas * v))
        return v

    def refill(p: int, t: int) -> None:
        index, funcs = candidates[p]
        while len(pending[p]) < window and nxt[p] < funcs.shape[1]:
            f = np.zeros(n)
            f[index] = funcs[:, nxt[p]]
            pending[p].append((nxt[p], f, orth(f, t), float(np.sqrt(areas @ f**2))))
            nxt[p] += 1

    for p in range(n_parts):
        refill(p, 0)
    t = 0
    while t < k:
        scores = np.full(n_parts, -1.0)
        for p in range(n_parts):
            g = []
            for _, _, r, norm in pending[p]:
                rr = float(areas @ r**2)
                g.append(0.0 if rr <= (DEPENDENT * norm) ** 2 else
                         float(((r * areas) @ residual) @ ((r * areas) @ residual)) / rr)
            if g:
                scores[p] = float(np.max(np.cumsum(g) / np.arange(1, len(g) + 1)))
        best = int(np.argmax(scores))
        if scores[best] < 0:
            break  # every candidate used
        j, f, r, norm = pending[best].pop(0)
        r = orth(r, t)
        rnorm = float(np.sqrt(areas @ r**2))
        if rnorm > DEPENDENT * norm:
            qt = r / rnorm
            coeff = (qt * areas) @ residual
            residual -= np.outer(qt, coeff)
            q[:, t], chosen[:, t] = qt, f
            part_of.append(best)
            index_in.append(j)
            gains.append(float(coeff @ coeff))
            t += 1
            for p in range(n_parts):
                pending[p] = [(jj, ff, rr - qt * ((qt * areas) @ rr), nn)
                              for jj, ff, rr, nn in pending[p]]
        refill(best, t)
    return (q[:, :t], chosen[:, :t], np.array(part_of, dtype=np.int64),
            np.array(index_in, dtype=np.int64), np.array(gains))


class GramSelection:
    """All candidate functions B (n, N) with G = Bᵀ A B and Bᵀ A X, so that the exact error of
    any per-part prefix allocation costs one Cholesky of a k × k block (:meth:`error`), and a
    part's block can be swapped for another of the same size (:meth:`replace`)."""

    def __init__(self, candidates: Sequence[tuple[np.ndarray, np.ndarray]],
                 areas: np.ndarray, x: np.ndarray):
        self.areas, self.x = areas, x
        self.total = float(areas @ (x * x).sum(axis=1))
        self.offsets = np.cumsum([0] + [f.shape[1] for _, f in candidates])
        self.b = np.zeros((len(areas), self.offsets[-1]))
        for p, (index, funcs) in enumerate(candidates):
            self.b[index, self.offsets[p]:self.offsets[p + 1]] = funcs
        ab = areas[:, None] * self.b
        self.gram, self.rhs = self.b.T @ ab, ab.T @ x
        self.evaluations = 0

    def replace(self, p: int, index: np.ndarray, funcs: np.ndarray) -> None:
        """Swap part p's candidate functions (same count, e.g. another α): O(n·N·K_p)."""
        cols = slice(self.offsets[p], self.offsets[p + 1])
        self.b[:, cols] = 0.0
        self.b[index, cols] = funcs
        ab = self.areas[:, None] * self.b[:, cols]
        rows = ab.T @ self.b
        self.gram[cols, :], self.gram[:, cols] = rows, rows.T
        self.rhs[cols] = ab.T @ self.x

    def error(self, alloc: np.ndarray) -> float:
        """Σ a |x − x̂|² (area-optimal) for the first alloc[p] functions of every part."""
        self.evaluations += 1
        sel = np.concatenate([self.offsets[p] + np.arange(c) for p, c in enumerate(alloc)])
        scale = np.sqrt(np.maximum(np.diag(self.gram)[sel], 1e-300))
        g = self.gram[np.ix_(sel, sel)] / np.outer(scale, scale) + RIDGE * np.eye(len(sel))
        chol = scipy.linalg.cholesky(g, lower=True, check_finite=False)
        y = scipy.linalg.solve_triangular(chol, self.rhs[sel] / scale[:, None], lower=True,
                                          check_finite=False)
        return self.total - float((y * y).sum())

    def exchange(self, allocation: np.ndarray, steps: Sequence[int] = (16, 8, 4, 2, 1),
                 tries: int = 6) -> tuple[np.ndarray, float]:
        """Exchange search on the counts at a fixed total: a move gives δ functions to part p
        and takes δ from part q; moves are ranked by (gain of adding δ to p alone) − (loss of
        removing δ from q alone), the best ``tries`` are evaluated exactly and the first
        improving one is taken, until none improves, for δ in ``steps``."""
        alloc = np.array(allocation, dtype=np.int64)
        sizes = np.diff(self.offsets)
        current = self.error(alloc)
        unit = np.eye(len(alloc), dtype=np.int64)
        for d in steps:
            while True:
                gain = {p: current - self.error(alloc + d * unit[p])
                        for p in range(len(alloc)) if alloc[p] + d <= sizes[p]}
                loss = {q: self.error(alloc - d * unit[q]) - current
                        for q in range(len(alloc)) if alloc[q] > d}
                moves = sorted(((gain[p] - loss[q], p, q) for p in gain for q in loss
                                if p != q), reverse=True)[:tries]
                moved = False
                for estimate, p, q in moves:
                    if estimate <= 0:
                        break
                    trial = alloc + d * (unit[p] - unit[q])
                    value = self.error(trial)
                    if value < current * (1.0 - 1e-9):
                        alloc, current, moved = trial, value, True
                        break
                if not moved:
                    break
        return alloc, current
