"""Benchmark of the slicing eigen engine against plain ARPACK shift-invert.

Run from the repository root (real meshes from the mirror):

    SHAPEREP_MESH_DIR=<mirror> python benchmarks/bench_engine.py --repeats 3 --out results/bench
    # subsets: --cases horse_ref:300 centaur0:500 ; --with-baseline-160k ; --no-serial ;
    #          --baseline-1thread

Per case and repeat, in this order (interleaved, so load changes hit both alike):

* ``baseline``: what a user would write, ``scipy.sparse.linalg.eigsh(S, k, M=M,
  sigma=-small, which="LM")`` (SuperLU, ARPACK's default start vector and tol, **default BLAS
  threads**);
* ``baseline1`` (with ``--baseline-1thread``, information): the same, BLAS pinned to 1
  thread — on a loaded machine the default-threads baseline is slowed by oversubscription;
* ``ours2``: ``eigsh_sliced(S, M, k, workers=2)``; ``ours1``: the same with ``workers=1``
  (information only; skip with ``--no-serial``).

Every solve runs in a fresh child process (``python benchmarks/bench_engine.py --child …``);
the time is the solve alone (not the operator build), its CPU time (user + system, the
workers included) is reported too — on a loaded machine it is the steadier measure — as is
ours' critical path (parent CPU + the busiest worker's CPU: the wall time to expect on an idle
machine, ignoring memory-bandwidth contention between the two workers) — the peak
RSS is the child's
``ru_maxrss`` (its own; the workers' maximum is reported separately; ``rss_build`` is the
peak before the solve, i.e. of building the operator), and the machine load
(1-min average) is recorded before and after. Reported: best of ``--repeats``; accuracy of
ours against the baseline (max relative eigenvalue difference on λ₂…λ_k, |λ₁| absolutely
relative to λ_k), max relative residual ‖Sφ − λMφ‖/‖Sφ‖ of both, and the smallest singular
value of Φ_oursᵀ M Φ_base (same invariant subspace ⇔ ≈ 1). ``accurate`` = eigenvalues ≤ 1e-8,
both residuals ≤ 1e-8. The 163842-vertex case runs ours only unless ``--with-baseline-160k``.
Writes engine.csv to ``--out`` and prints a Markdown table.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
CASES = [("horse_ref", 300), ("centaur0", 500), ("procedural:bumpy-sphere:6", 300),
         ("procedural:bumpy-sphere:7", 300)]
BIG = 100_000  # cases with more vertices: ours only unless --with-baseline-160k


def problem(mesh_name: str):
    """The test problem: S (cotangent stiffness), M (lumped mass) of ``interpolated``, α = ½."""
    from shaperep import registry
    from shaperep.geometry.sources import load_mesh

    return registry.get("interpolated").build(load_mesh(mesh_name), alpha=0.5)


def child(solver: str, mesh_name: str, k: int, out: str) -> None:
    """One solve in this (fresh) process; results to ``out`` (.npz)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from shaperep.spectral.checks import relative_residuals
    from shaperep.spectral.engine.reference import default_shift

    stiffness, mass = problem(mesh_name)
    stiffness, mass = sp.csr_matrix(stiffness), sp.csr_matrix(mass)
    stats: dict = {}
    rss_build = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    cpu0 = os.times()
    start = time.perf_counter()
    if solver.startswith("baseline"):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1 if solver == "baseline1" else None):
            lam, phi = spla.eigsh(stiffness.tocsc(), k, M=mass.tocsc(),
                                  sigma=default_shift(stiffness, mass), which="LM")
        order = np.argsort(lam)
        lam, phi = lam[order], phi[:, order]
    else:
        from shaperep.spectral.engine.slicing import eigsh_sliced

        result = eigsh_sliced(stiffness, mass, k, workers=int(solver[-1]))
        lam, phi, stats = result.eigenvalues, result.eigenvectors, result.stats
    seconds = time.perf_counter() - start
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # before the checks below
    cpu1 = os.times()
    cpu = sum(cpu1[i] - cpu0[i] for i in range(4))
    residual = float(relative_residuals(stiffness, mass, lam, phi).max())
    keep = {key: stats[key] for key in ("backend", "bands", "factor_s", "solve_s", "arpack_s",
                                        "solves", "plan_s", "analyse_s", "critical_path_s",
                                        "parent_cpu_s", "worker_cpu_s") if key in stats}
    np.savez(out, lam=lam, phi=phi, seconds=seconds, residual=residual, cpu=cpu,
             rss=rss, rss_build=rss_build,
             rss_workers=resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024,
             stats=json.dumps(keep))


def run_child(solver: str, mesh_name: str, k: int, tmp: Path) -> dict:
    out = tmp / f"{solver}.npz"
    load_before = os.getloadavg()[0]
    subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", solver, mesh_name,
                    str(k), str(out)], check=True, cwd=REPO)
    load_after = os.getloadavg()[0]
    with np.load(out) as z:
        data = {key: z[key] for key in z.files}
    data.update(load_before=load_before, load_after=load_after,
                stats=json.loads(str(data["stats"])))
    out.unlink()
    return data


def accuracy(ref: np.ndarray, ours: np.ndarray) -> float:
    rel = np.abs(ours[1:] - ref[1:]) / np.abs(ref[1:])
    return float(max(rel.max(), abs(ours[0] - ref[0]) / abs(ref[-1])))


def subspace(mass, phi_ours: np.ndarray, phi_base: np.ndarray) -> float:
    return float(np.linalg.svd(phi_ours.T @ (mass @ phi_base), compute_uv=False).min())


def bench_case(mesh_name: str, k: int, repeats: int, solvers: list[str], mass) -> dict:
    best: dict[str, dict] = {}
    loads = []
    with tempfile.TemporaryDirectory() as tmpdir:
        for _ in range(repeats):
            for solver in solvers:
                data = run_child(solver, mesh_name, k, Path(tmpdir))
                loads += [data["load_before"], data["load_after"]]
                print(f"  {mesh_name} k={k} {solver}: {float(data['seconds']):.2f} s "
                      f"(load {data['load_before']:.2f} → {data['load_after']:.2f})",
                      file=sys.stderr, flush=True)
                if solver not in best or data["seconds"] < best[solver]["seconds"]:
                    best[solver] = data
    ours = best["ours2"]
    row = {"mesh": mesh_name, "n": ours["phi"].shape[0], "k": k,
           "ours2_s": float(ours["seconds"]), "ours2_cpu_s": float(ours["cpu"]),
           "res_ours": float(ours["residual"]),
           "rss_ours_MiB": round(float(ours["rss"]) / 2**20),
           "rss_ours_workers_MiB": round(float(ours["rss_workers"]) / 2**20),
           "rss_build_MiB": round(float(ours["rss_build"]) / 2**20),
           "backend": ours["stats"].get("backend"), "bands": ours["stats"].get("bands"),
           "factor_s": ours["stats"].get("factor_s"), "solve_s": ours["stats"].get("solve_s"),
           "arpack_s": ours["stats"].get("arpack_s"), "solves": ours["stats"].get("solves"),
           "ours2_critical_s": ours["stats"].get("critical_path_s"),
           "load_min": min(loads), "load_max": max(loads)}
    if "ours1" in best:
        row["ours1_s"] = float(best["ours1"]["seconds"])
        row["ours1_cpu_s"] = float(best["ours1"]["cpu"])
    if "baseline" in best:
        base = best["baseline"]
        row.update(baseline_s=float(base["seconds"]), res_base=float(base["residual"]),
                   rss_base_MiB=round(float(base["rss"]) / 2**20),
                   ratio2=float(base["seconds"]) / row["ours2_s"],
                   max_rel_eig_diff=accuracy(base["lam"], ours["lam"]),
                   subspace_min_sv=subspace(mass, ours["phi"], base["phi"]))
        row["baseline_cpu_s"] = float(base["cpu"])
        if "ours1_s" in row:
            row["ratio1"] = row["baseline_s"] / row["ours1_s"]
        if "baseline1" in best:
            row["baseline1_s"] = float(best["baseline1"]["seconds"])
            row["baseline1_cpu_s"] = float(best["baseline1"]["cpu"])
            row["cpu_ratio_vs_1thread"] = row["baseline1_cpu_s"] / row["ours2_cpu_s"]
            if row["ours2_critical_s"]:
                row["critical_ratio_vs_1thread"] = (row["baseline1_cpu_s"]
                                                    / row["ours2_critical_s"])
            row["ratio2_vs_1thread"] = row["baseline1_s"] / row["ours2_s"]
        row["accurate"] = bool(row["max_rel_eig_diff"] <= 1e-8 and row["res_base"] <= 1e-8
                               and row["res_ours"] <= 1e-8)
    else:
        row["accurate"] = bool(row["res_ours"] <= 1e-8)
    return row


COLUMNS = ["mesh", "n", "k", "baseline_s", "ours2_s", "ratio2", "ours1_s", "ratio1",
           "baseline1_s", "ratio2_vs_1thread", "baseline_cpu_s", "baseline1_cpu_s",
           "ours1_cpu_s", "cpu_ratio_vs_1thread", "ours2_critical_s", "critical_ratio_vs_1thread",
           "max_rel_eig_diff", "subspace_min_sv", "res_base", "res_ours", "accurate",
           "rss_base_MiB", "rss_ours_MiB", "rss_ours_workers_MiB", "rss_build_MiB",
           "ours2_cpu_s", "backend",
           "bands", "solves", "factor_s", "solve_s", "arpack_s", "load_min", "load_max"]


def fmt(value) -> str:
    if value is None or value == "":
        return "–"
    if isinstance(value, float):
        if value != 0 and (abs(value) < 1e-3 or abs(value) >= 1e5):
            return f"{value:.1e}"
        return f"{value:.3g}" if abs(value) < 100 else f"{value:.0f}"
    return str(value)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="*", default=None, help="MESH:K (default: all four)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default="results/bench", help="directory for engine.csv")
    parser.add_argument("--with-baseline-160k", action="store_true")
    parser.add_argument("--no-serial", action="store_true", help="skip ours with workers=1")
    parser.add_argument("--baseline-1thread", action="store_true",
                        help="also time the baseline with BLAS pinned to 1 thread")
    parser.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        solver, mesh_name, k, out = args.child
        child(solver, mesh_name, int(k), out)
        return 0
    cases = CASES if args.cases is None else [
        (c.rsplit(":", 1)[0], int(c.rsplit(":", 1)[1])) for c in args.cases]
    rows = []
    for mesh_name, k in cases:
        import scipy.sparse as sp

        mass = sp.csr_matrix(problem(mesh_name)[1])
        solvers = ["ours2"] if args.no_serial else ["ours2", "ours1"]
        if mass.shape[0] < BIG or args.with_baseline_160k:
            solvers.insert(0, "baseline")
            if args.baseline_1thread:
                solvers.insert(1, "baseline1")
        rows.append(bench_case(mesh_name, k, args.repeats, solvers, mass))
        del mass
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "engine.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    print(f"repeats: {args.repeats}; cpu count: {os.cpu_count()}; load (1 min) during the run: "
          f"{min(r['load_min'] for r in rows):.2f}–{max(r['load_max'] for r in rows):.2f}\n")
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for row in rows:
        print("| " + " | ".join(fmt(row.get(c)) for c in COLUMNS) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
