"""Scheduling priorities of the workflow's jobs: each job's expected work, so that Snakemake
starts the longest first and both cores stay busy to the end.

The unit is 10⁶ vertex·pairs, n·k of one exact solve (n: the mesh registry's vertex count,
else 10·k); a job's work is its number of solve-equivalents times that. Every job's priority is
below :data:`PRIORITY_MESH`, the mesh jobs' (they unblock everything). Read by
:class:`~shaperep.harness.plan.WorkflowPlan`, whose methods the rules call.
"""

from __future__ import annotations

from shaperep import registry
from shaperep.geometry import catalog
from shaperep.harness.request import RunRequest

PRIORITY_MESH = 1000
"""Priority of the mesh jobs: cheap, and every other job waits for one."""
SOLVES_SEARCH = 8
"""Exact solves of a typical α search, for its priority: 5 anchors, α₁ and its 2 neighbours
(at most 5 + :data:`shaperep.spectral.alpha.MAX_REFINE`)."""
SOLVES_POSE = 0.06
"""Solve-equivalents of one gallop pose and basis, read, checked and projected (measured
18 Dec 2026: the paper's gallop job, 24 poses × 2 bases, 8.4 s; a horse lbo job 2.8 s)."""
SOLVES_FIT = 30
"""Solve-equivalents of a fitted method's fit, for its priority (an order of magnitude:
tuned-conformal on the centaur took ≈ 70 basis solves' time in the paper run)."""


def work(request: RunRequest, solves: float) -> float:
    """``solves`` solve-equivalents of the request's n × k, in 10⁶ vertex·pairs (capped below
    :data:`PRIORITY_MESH`)."""
    entry, k = catalog.registry().get(request.mesh.spec), request.evaluation.k
    n = entry.vertices if entry is not None else 10 * k
    return min(solves * n * k / 1e6, PRIORITY_MESH - 1)


def request_priority(request: RunRequest) -> float:
    """The priority of the job solving ``request``: one solve, :data:`SOLVES_SEARCH` for an α
    search, :data:`SOLVES_FIT` for a fitted method."""
    plugin = registry.get(request.method.name)
    return work(request, SOLVES_FIT if plugin.fitted else
                SOLVES_SEARCH if request.method.searches_alpha else 1)
