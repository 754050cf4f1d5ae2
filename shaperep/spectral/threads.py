"""Threads for the parent's own block work: the basis checks' column chunks and band windows
(:mod:`shaperep.spectral.checks`) and the engine's merge of neighbouring bands
(:mod:`shaperep.spectral.engine.merge`). The work is sparse products (SciPy's sparsetools),
NumPy matmul (BLAS) and NumPy reductions over blocks, all of which release the GIL, so the
threads run in parallel; each uses one BLAS thread (the caller's threadpoolctl limit), so a job
never runs more threads than its budget. Results come back in task order, so they do not
depend on the number of threads."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar

T = TypeVar("T")


def thread_map(fn: Callable[[Any], T], items: Sequence, threads: int) -> list[T]:
    """``[fn(x) for x in items]``, run in ``min(threads, len(items))`` threads when that is
    more than one; in task order either way."""
    if threads <= 1 or len(items) <= 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(min(threads, len(items))) as pool:
        return list(pool.map(fn, items))
