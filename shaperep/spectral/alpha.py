"""The α search: the α ∈ [0, 1] that minimises the k-term reconstruction error, and its basis.

:func:`search_alpha` takes the operator as a callable ``build(α) -> (stiffness, mass)`` and the
solver as ``solve(stiffness, mass, k) -> Eigenbasis``, so it knows nothing of methods. It
returns α*, its error, every sample and the **exact basis at α*** (so no caller solves it
again). α* is always the best *exactly evaluated* α.

Two engines, chosen by problem size (:func:`worth_subspace`):

``subspace`` (meshes above the dense limit with n > 4k; at most ``anchors`` + ``refines`` =
5 + :data:`MAX_REFINE` = 10 exact solves by default, 8 in the usual case):

1. exact solves at ``anchors`` equispaced α in [0, 1] (default :data:`ANCHORS` = {0, ¼, ½, ¾,
   1}; stage ``grid``): an exact bracket;
2. approximate samples (stage ``approx``, :class:`~shaperep.spectral.reduced.ReducedModel`:
   Rayleigh–Ritz in the span of the two exact bases around each α) on an 11-point grid across
   the bracket, then Brent on that approximation — only there: an approximate sample costs a
   SYRK of n·p² (p ≈ 2.2k) and its subspace a QR, which outside the bracket would only draw
   the curve the exact anchors already show. The bracket's two anchor intervals are taken one
   at a time (:meth:`_SubspaceSearch.approximate_bracket`): the one towards the lower
   neighbouring anchor first, the other only if the first has no sample below the best
   anchor;
3. a pattern search on the exact curve (stage ``refine``, :meth:`_SubspaceSearch.refine`):
   an exact solve at the approximate minimiser, then at its neighbours ± xtol/2, and on
   downhill while the exact error falls (at most ``refines`` = :data:`MAX_REFINE` solves).
   Exact solves, not a new approximate curve around each: a new subspace (a QR of n × 2.2k
   and its projections) and the samples on it cost the centaur at k = 500 about three exact
   solves per side (docs/performance.md, "The α search's refine stage").

The two budgets are the config's ``alpha_search.anchors`` and ``alpha_search.refines``: fewer
anchors widen the bracket the approximate curve is drawn in (its subspace then spans bases
further apart), fewer refines stop earlier; α* stays the best exactly evaluated α either way.

Exact bases are solved with k + a margin (:func:`extended_k`) so the subspace also holds the
pairs just above the truncation index that cross it as α moves; the basis returned is the
winner's first k pairs.

``exact`` (small problems): :data:`EXACT_GRID` equispaced exact samples, then Brent inside the
bracket of the best one to ``xtol``.

When the mass diagonal is log-affine in α (``interpolated``; checked at α = ½ against the
built operator), M_α is formed from M_0 and M_1 without rebuilding the operator; a stiffness
that changes with α (``equi-affine``) is projected per sample.

Near its minimum the exact error(α) is not smooth on the 0.01 scale (eigenvalues cross the
truncation index k), so α* is only as well defined as that curve (docs/performance.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from shaperep.geometry.mesh import Mesh
from shaperep.spectral.basis import Eigenbasis, diagonal_of
from shaperep.spectral.projection import Projector
from shaperep.spectral.reduced import ReducedModel

Build = Callable[[float], tuple[sp.csr_matrix, sp.csr_matrix]]
Solve = Callable[[sp.spmatrix, sp.spmatrix, int], Eigenbasis]

DEFAULT_XTOL = 5e-3
EXACT_GRID = 6
ANCHORS = (0.0, 0.25, 0.5, 0.75, 1.0)
BRACKET_GRID = 11
MAX_REFINE = 5


@dataclass(frozen=True)
class AlphaSample:
    """One evaluated α: its error and how it was obtained (``grid``/``refine``: an exact
    solve; ``approx``: a Rayleigh–Ritz sample)."""

    alpha: float
    mse: float
    stage: str


@dataclass(frozen=True, eq=False)
class AlphaSearchResult:
    """α*, its exact error, every sample in evaluation order, the engine used, and the exact
    basis of size k at α*."""

    alpha: float
    mse: float
    samples: tuple[AlphaSample, ...]
    engine: str
    basis: Eigenbasis

    @property
    def n_solves(self) -> int:
        return sum(s.stage != "approx" for s in self.samples)

    @property
    def n_approx(self) -> int:
        return sum(s.stage == "approx" for s in self.samples)


def extended_k(k: int, n: int) -> int:
    """Pairs solved per exact basis of the subspace search: k plus a margin, so the subspace
    also holds the pairs just above the truncation index that cross it as α moves."""
    return int(min(k + max(10, k // 10), n - 2))


def worth_subspace(n_vertices: int, k: int, dense_limit: int = 600) -> bool:
    """Whether the subspace search pays: not for dense-size problems or k close to n."""
    return n_vertices > dense_limit and n_vertices > 4 * k


def anchor_grid(anchors: int = len(ANCHORS)) -> tuple[float, ...]:
    """The subspace search's exact anchors: ``anchors`` ≥ 3 equispaced α in [0, 1].

    >>> anchor_grid() == ANCHORS, anchor_grid(3)
    (True, (0.0, 0.5, 1.0))
    """
    if int(anchors) < 3:
        raise ValueError(f"the α search needs at least 3 anchors (got {anchors})")
    return tuple(float(a) for a in np.linspace(0.0, 1.0, int(anchors)))


def search_alpha(mesh: Mesh, build: Build, k: int, *, projection: str, measure: str,
                 solve: Solve, xtol: float = DEFAULT_XTOL, anchors: int = len(ANCHORS),
                 refines: int = MAX_REFINE,
                 progress: Callable[[AlphaSample], None] | None = None) -> AlphaSearchResult:
    """Minimise the k-term error of ``measure`` (``projection``) over α ∈ [0, 1].

    ``build(α)`` gives (stiffness, mass) of the method at α; ``solve(S, M, k)`` an exact
    basis. ``anchors`` (≥ 3) and ``refines`` (≥ 1) are the subspace engine's exact solves:
    the equispaced anchors (:func:`anchor_grid`) and the most refining solves; the defaults
    are :data:`ANCHORS` and :data:`MAX_REFINE` (the small-problem ``exact`` engine ignores
    them). ``progress`` is called with every sample as it is evaluated.
    """
    if int(refines) < 1:
        raise ValueError(f"the α search needs at least 1 refining solve (got {refines})")
    if worth_subspace(mesh.n_vertices, k):
        return _SubspaceSearch(mesh, build, k, projection, measure, solve, xtol,
                               progress, anchor_grid(anchors), int(refines)).run()
    return _exact_search(mesh, build, k, projection, measure, solve, xtol, progress)


def _exact_search(mesh, build, k, projection, measure, solve, xtol, progress):
    from scipy.optimize import minimize_scalar  # only for a search: keeps start-up light

    samples: list[AlphaSample] = []
    memo: dict[float, float] = {}
    best: list = [None, np.inf]  # basis, error

    def run(alpha: float, stage: str) -> float:
        key = round(float(alpha), 12)
        if key not in memo:
            basis = solve(*build(key), k)
            memo[key] = Projector(mesh, basis, projection).error(k, measure)
            if memo[key] < best[1]:
                best[:] = [(key, basis), memo[key]]
            sample = AlphaSample(key, memo[key], stage)
            samples.append(sample)
            if progress is not None:
                progress(sample)
        return memo[key]

    alphas = np.linspace(0.0, 1.0, EXACT_GRID)
    values = [run(a, "grid") for a in alphas]
    i = int(np.argmin(values))
    bracket = (alphas[max(i - 1, 0)], alphas[min(i + 1, len(alphas) - 1)])
    minimize_scalar(lambda a: run(a, "refine"), bounds=bracket, method="bounded",
                    options={"xatol": xtol})
    (alpha, basis), mse = best
    return AlphaSearchResult(alpha, mse, tuple(samples), "exact", basis)


class _SubspaceSearch:
    """State of one subspace search (see the module docstring)."""

    def __init__(self, mesh, build, k, projection, measure, solve, xtol, progress,
                 anchors=ANCHORS, refines=MAX_REFINE):
        self.mesh, self.build, self.k = mesh, build, k
        self.anchors, self.refines = tuple(anchors), int(refines)
        self.projection, self.measure, self.solve = projection, measure, solve
        self.xtol, self.progress = xtol, progress
        self.k_ext = extended_k(k, mesh.n_vertices)
        self.samples: list[AlphaSample] = []
        self.exact: dict[float, tuple[Eigenbasis, float]] = {}
        self.approx: dict[tuple, float] = {}
        self.models: dict[tuple[float, ...], ReducedModel] = {}  # one per bracket interval
        s0, m0 = build(0.0)
        s1, m1 = build(1.0)
        self.s0 = s0
        self.fixed_stiffness = (s0 - s1).count_nonzero() == 0
        self.d0, self.d1 = diagonal_of(m0), diagonal_of(m1)
        self.log_affine = False
        if self.d0 is not None and self.d1 is not None and np.all(self.d0 > 0) \
                and np.all(self.d1 > 0):
            d_half = diagonal_of(build(0.5)[1])
            self.log_affine = d_half is not None and np.allclose(
                d_half, np.sqrt(self.d0 * self.d1), rtol=1e-10, atol=0)

    def record(self, alpha: float, mse: float, stage: str) -> None:
        sample = AlphaSample(alpha, mse, stage)
        self.samples.append(sample)
        if self.progress is not None:
            self.progress(sample)

    def solve_exact(self, alpha: float, stage: str) -> float:
        alpha = round(float(alpha), 12)
        if alpha not in self.exact:
            basis = self.solve(*self.build(alpha), self.k_ext)
            mse = Projector(self.mesh, basis, self.projection).error(self.k, self.measure)
            self.exact[alpha] = (basis, mse)
            self.record(alpha, mse, stage)
        return self.exact[alpha][1]

    def model(self, anchors: tuple[float, ...]) -> ReducedModel:
        if anchors not in self.models:
            blocks = [self.exact[a][0].eigenvectors for a in anchors]
            stacked = np.empty((self.mesh.n_vertices, sum(b.shape[1] for b in blocks)),
                               order="F")  # LAPACK's layout: no copy inside the QR
            np.concatenate(blocks, axis=1, out=stacked)
            # scipy's economic QR in place: half the time of numpy's on n × 2.2k
            u, _ = scipy.linalg.qr(stacked, mode="economic", overwrite_a=True,
                                   check_finite=False)
            self.models[anchors] = ReducedModel(self.mesh, u, self.k, self.projection,
                                                self.measure,
                                                self.s0 if self.fixed_stiffness else None)
        return self.models[anchors]

    def operators_at(self, alpha: float):
        if self.log_affine:
            return self.d0 * (self.d1 / self.d0) ** alpha, None
        stiffness, mass = self.build(alpha)
        diag = diagonal_of(mass)
        return (mass if diag is None else diag), (None if self.fixed_stiffness else stiffness)

    def bracketing(self, alpha: float) -> tuple[float, ...]:
        """The exact α's just below and above ``alpha`` (their bases span the RR subspace)."""
        below = [a for a in self.exact if a <= alpha]
        above = [a for a in self.exact if a >= alpha]
        pair = {max(below) if below else min(above), min(above) if above else max(below)}
        return tuple(sorted(pair))

    def evaluate_approx(self, alpha: float) -> float:
        alpha = round(float(min(max(alpha, 0.0), 1.0)), 12)
        if alpha in self.exact:
            return self.exact[alpha][1]
        key = (alpha, self.bracketing(alpha))
        if key not in self.approx:
            self.approx[key] = self.model(key[1]).error(*self.operators_at(alpha))
            self.record(alpha, self.approx[key], "approx")
        return self.approx[key]

    def run(self) -> AlphaSearchResult:
        from scipy.optimize import minimize_scalar

        # 1. exact coarse grid: brackets the minimum with exact values
        anchors = self.anchors
        for a in anchors:
            self.solve_exact(a, "grid")
        best = min(anchors, key=lambda a: self.exact[a][1])
        # 2. the curve approximately beside the best anchor (where it places the next solves;
        #    elsewhere the exact anchors draw the curve), then Brent on the approximation
        points = self.approximate_bracket(best)
        grid = sorted(points)
        values = [points[a] for a in grid]
        j = int(np.argmin(values))
        found = minimize_scalar(self.evaluate_approx,
                                bounds=(grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]),
                                method="bounded", options={"xatol": self.xtol / 2})
        alpha = min([(float(found.fun), float(found.x)), (values[j], float(grid[j]))])[1]
        # 3. a pattern search on the exact curve from the approximate minimiser
        self.refine(alpha)
        winner, (basis, mse) = min(self.exact.items(), key=lambda item: item[1][1])
        return AlphaSearchResult(winner, mse, tuple(self.samples), "subspace",
                                 basis.prefix(self.k))

    def approximate_bracket(self, best: float) -> dict[float, float]:
        """Stage ``approx`` on the grid of :data:`BRACKET_GRID` points across the anchor
        intervals either side of the best anchor, ``{α: error}``: first the interval towards
        the lower neighbouring anchor (where the parabola through the three exact samples
        has its vertex), then the other one only if none of the first's samples is below the
        best anchor's error. Each interval is a subspace of its own (a QR of n × 2.2k and its
        projections), so a second one the minimum is not in costs the centaur at k = 500
        as much as three exact solves."""
        i = self.anchors.index(best)
        sides = [(self.anchors[j], self.anchors[j + 1]) for j in (i - 1, i)
                 if 0 <= j < len(self.anchors) - 1]
        if len(sides) == 2 and self.exact[sides[1][1]][1] < self.exact[sides[0][0]][1]:
            sides.reverse()
        per_side = BRACKET_GRID if len(sides) == 1 else (BRACKET_GRID + 1) // 2
        points = {best: self.exact[best][1]}
        for side in sides:
            for a in np.linspace(*side, per_side):
                points[round(float(a), 12)] = self.evaluate_approx(a)
            if min(points, key=points.get) != best:
                break
        return points

    def refine(self, start: float) -> None:
        """Stage ``refine``: exact solves on the lattice ``start`` + j·h, h = xtol/2, at most
        ``refines`` of them (α already solved exactly, an anchor, cost nothing). The start;
        its neighbour on the side whose nearest approximate sample is lower
        (:meth:`probe_order`), and the other neighbour only if that one is not lower; then on
        in the lower neighbour's direction while the exact error falls. Unless the budget ran
        out, α* is a discrete local minimum of the exact curve at spacing h."""
        step, budget = self.xtol / 2, self.refines

        def exact_at(alpha: float) -> float | None:
            """The exact error at α, or None outside [0, 1] or past the budget."""
            nonlocal budget
            alpha = round(float(alpha), 12)
            if not 0.0 <= alpha <= 1.0:
                return None
            if alpha not in self.exact:
                if budget == 0:
                    return None
                budget -= 1
            return self.solve_exact(alpha, "refine")

        centre = round(float(start), 12)
        error = exact_at(centre)
        for direction in self.probe_order(centre):
            value = exact_at(centre + direction * step)
            if value is not None and value < error:
                break  # downhill: follow it (a local descent, not a global search)
        else:
            return  # neither neighbour is lower (or the budget is spent)
        position, error = centre + direction * step, value
        while True:
            value = exact_at(position + direction * step)
            if value is None or value >= error:
                return
            position, error = position + direction * step, value

    def probe_order(self, centre: float) -> tuple[int, int]:
        """(−1, +1) or (+1, −1): the side whose nearest approximate sample is lower first."""
        approx = [(s.alpha, s.mse) for s in self.samples if s.stage == "approx"]
        below = [(centre - a, v) for a, v in approx if a < centre]
        above = [(a - centre, v) for a, v in approx if a > centre]
        if below and above and min(above)[1] < min(below)[1]:
            return (1, -1)
        return (-1, 1)
