"""Do 2 threads beat 1 on 2 cores? The eigen solve and the α search at threads = 1 and 2.

Run from the repository root (results in docs/performance.md, "Threads"):

    SHAPEREP_MESH_DIR=../shared/meshes .venv/bin/python benchmarks/bench_threads.py \\
        --repeats 3 --out benchmarks/results

Each measurement runs in a fresh child process (so thread pools start clean), the settings
interleaved, best of ``--repeats``; the load average is recorded before and after. ``threads``
is what a workflow rule's ``threads:`` or ``--threads`` passes to the solver: the BLAS threads
of one process, or the engine's worker processes (:data:`shaperep.spectral.eigen.DEFAULT_THREADS`
is set from this measurement).
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import os
import sys
import time
from pathlib import Path

CASES = [("horse_ref", 300, "basis"), ("horse_ref", 300, "alpha")]


def _child(args):
    mesh_name, k, what, threads = args
    import shaperep

    mesh = shaperep.load_mesh(mesh_name, close_holes=True)
    start = time.perf_counter()
    if what == "basis":
        shaperep.build_basis(mesh, "interpolated", k, alpha=0.5, threads=threads)
    else:
        shaperep.search_alpha(mesh, "interpolated", k, threads=threads)
    return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", nargs="*", default=None,
                        help="mesh:k:basis|alpha triples (default: the horse, both)")
    parser.add_argument("--out", default="benchmarks/results")
    args = parser.parse_args(argv)
    cases = CASES if args.cases is None else [
        (c.split(":")[0], int(c.split(":")[1]), c.split(":")[2]) for c in args.cases]
    ctx = mp.get_context("spawn")
    rows = []
    for mesh_name, k, what in cases:
        load = [os.getloadavg()[0]]
        times: dict[int, list[float]] = {1: [], 2: []}
        for _ in range(args.repeats):
            for threads in (1, 2):
                with ctx.Pool(1, maxtasksperchild=1) as pool:
                    times[threads].append(pool.apply(_child,
                                                     ((mesh_name, k, what, threads),)))
        load.append(os.getloadavg()[0])
        row = {"mesh": mesh_name, "k": k, "what": what, "threads1_s": min(times[1]),
               "threads2_s": min(times[2]), "speedup_2_over_1": min(times[1]) / min(times[2]),
               "load_before": load[0], "load_after": load[1]}
        print(row, flush=True)
        rows.append(row)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "threads.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
