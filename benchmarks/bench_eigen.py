"""Eigen engine and α-search benchmark: baseline (ARPACK shift-invert + SuperLU) vs ours.

Run from the repository root (see docs/performance.md):

    SHAPEREP_MESH_DIR=../shared/meshes .venv/bin/python benchmarks/bench_eigen.py \
        --repeats 3 --out benchmarks/results

Every case times baseline and ours interleaved in the same process (best of ``--repeats``),
checks that both agree (max relative eigenvalue difference on λ₂…λ_k ≤ 1e-8; λ₁ ≈ 0 compared
absolutely) and that both have max relative residual ≤ 1e-8, and reports the peak RSS of a
fresh child process per solve. Writes eigen.csv and alpha.csv and prints Markdown tables.
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import resource
import sys
import time
from pathlib import Path

import numpy as np

CASES = [("horse_ref", 300), ("centaur0", 500), ("procedural:bumpy-sphere:6", 300),
         ("procedural:bumpy-sphere:7", 300)]


def _problem(mesh_name):
    from shaperep import registry
    from shaperep.geometry.sources import load_mesh

    return registry.get("interpolated").build(load_mesh(mesh_name), alpha=0.5)


def _solve(args):
    """Child process: one solve; returns (seconds, eigenvalues, residual, peak RSS bytes)."""
    mesh_name, k, solver = args
    from shaperep.spectral.eigen import solve_eigenbasis

    stiffness, mass = _problem(mesh_name)
    start = time.perf_counter()
    basis = solve_eigenbasis(stiffness, mass, k, solver)
    seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return seconds, basis.eigenvalues, basis.residual, peak


def run_child(pool_ctx, args):
    with pool_ctx.Pool(1, maxtasksperchild=1) as pool:
        return pool.apply(_solve, (args,))


def compare(ref, ours):
    scale = float(np.abs(ref).max())
    diff = np.abs(ours - ref)
    rel = diff[1:] / np.abs(ref[1:])
    return float(max(rel.max(), diff[0] / scale))


def bench_eigen(cases, repeats, ctx):
    rows = []
    for mesh_name, k in cases:
        times = {"arpack": [], "sliced": []}
        result = {}
        for _ in range(repeats):
            for solver in ("arpack", "sliced"):
                seconds, lam, res, peak = run_child(ctx, (mesh_name, k, solver))
                times[solver].append(seconds)
                old = result.get(solver)
                result[solver] = (lam, res, max(peak, old[2] if old else 0))
            n = len(result["sliced"][0])
        base, ours = result["arpack"], result["sliced"]
        row = {"mesh": mesh_name, "n": None, "k": k, "baseline_s": min(times["arpack"]),
               "ours_s": min(times["sliced"]),
               "ratio": min(times["arpack"]) / min(times["sliced"]),
               "max_rel_eig_diff": compare(base[0], ours[0]), "baseline_residual": base[1],
               "ours_residual": ours[1], "baseline_peak_rss_mib": base[2] / 2**20,
               "ours_peak_rss_mib": ours[2] / 2**20}
        row["n"] = _n_vertices(mesh_name)
        assert n == k
        row["accurate"] = (row["max_rel_eig_diff"] <= 1e-8 and base[1] <= 1e-8
                           and ours[1] <= 1e-8)
        print(row, flush=True)
        rows.append(row)
    return rows


def _n_vertices(mesh_name):
    from shaperep.geometry.sources import load_mesh

    return load_mesh(mesh_name).n_vertices


def _alpha_child(args):
    """Child process: ours (subspace search) vs a ``grid``-point baseline grid, then a dense
    exact reference: fast exact solves on a 0.01 grid in the baseline grid's bracket and a
    0.0025 grid within ±0.01 of the best of those (the fast engine has the baseline's
    eigenvalues to 1e-8)."""
    mesh_name, k, grid = args
    import shaperep

    mesh = shaperep.load_mesh(mesh_name, close_holes=True)
    reference = {}

    def exact(a, solver):
        basis = shaperep.build_basis(mesh, "interpolated", k, alpha=float(a), solver=solver)
        value = shaperep.score(mesh, basis, k)
        reference[round(float(a), 6)] = value
        return value

    start = time.perf_counter()
    found = shaperep.search_alpha(mesh, "interpolated", k)
    ours_s = time.perf_counter() - start
    n_full = sum(s.stage != "approx" for s in found.samples)
    start = time.perf_counter()
    alphas = np.linspace(0, 1, grid)
    values = [exact(a, "arpack") for a in alphas]
    base_s = time.perf_counter() - start
    best = float(alphas[int(np.argmin(values))])
    step = 1.0 / (grid - 1)
    for a in np.arange(max(best - step, 0), min(best + step, 1) + 1e-9, 0.01):
        if round(float(a), 6) not in reference:
            exact(a, "sliced")
    centre = min(reference, key=reference.get)
    for a in np.arange(max(centre - 0.01, 0), min(centre + 0.01, 1) + 1e-9, 0.0025):
        if round(float(a), 6) not in reference:
            exact(a, "sliced")
    alpha_ref = min(reference, key=reference.get)
    # approximate samples against exact values at the same α (those within 0.03 of α_ref)
    approx_err = []
    for s in found.samples:
        if s.stage == "approx" and abs(s.alpha - alpha_ref) <= 0.03 and len(approx_err) < 4:
            approx_err.append(abs(s.mse - exact(s.alpha, "sliced")) / s.mse)
    curve = ";".join(f"{a:.4f}:{v:.5e}" for a, v in sorted(reference.items()))
    return {"mesh": mesh_name, "n": mesh.n_vertices, "k": k, "baseline_grid_s": base_s,
            "ours_s": ours_s, "ratio": base_s / ours_s, "full_solves": n_full,
            "alpha_ours": found.alpha, "alpha_grid": best, "alpha_ref": alpha_ref,
            "mse_ours": found.mse, "mse_ref": reference[alpha_ref],
            "mse_gap_rel": found.mse / reference[alpha_ref] - 1,
            "within_0.005": abs(found.alpha - alpha_ref) <= 0.005,
            "approx_rel_err_max": max(approx_err) if approx_err else float("nan"),
            "exact_curve": curve}


def write_csv(rows, path):
    if not rows:
        return
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def markdown(rows, columns):
    out = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        cells = [f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]) for c in columns]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", nargs="*", default=None,
                        help="mesh:k pairs, e.g. horse_ref:300 (default: all four; none: skip)")
    parser.add_argument("--alpha", nargs="*", default=["horse_ref:300"],
                        help="mesh:k pairs for the α-search comparison ('none' to skip)")
    parser.add_argument("--grid", type=int, default=21)
    parser.add_argument("--out", default="benchmarks/results")
    args = parser.parse_args(argv)
    cases = CASES if args.cases is None else [
        (c.rsplit(":", 1)[0], int(c.rsplit(":", 1)[1])) for c in args.cases if c != "none"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = mp.get_context("spawn")
    rows = bench_eigen(cases, args.repeats, ctx) if cases else []
    write_csv(rows, out / "eigen.csv")
    print(markdown(rows, ["mesh", "n", "k", "baseline_s", "ours_s", "ratio", "max_rel_eig_diff",
                          "ours_residual", "baseline_peak_rss_mib", "ours_peak_rss_mib"]))
    alpha_rows = []
    for spec in args.alpha:
        if spec == "none":
            continue
        name, k = spec.rsplit(":", 1)[0], int(spec.rsplit(":", 1)[1])
        with ctx.Pool(1, maxtasksperchild=1) as pool:
            alpha_rows.append(pool.apply(_alpha_child, ((name, k, args.grid),)))
        print(alpha_rows[-1], flush=True)
    write_csv(alpha_rows, out / "alpha.csv")
    if alpha_rows:
        print(markdown(alpha_rows, [c for c in alpha_rows[0] if c != "exact_curve"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
