"""Whole-process time a user feels: ``shaperep basis`` against the baseline's solve alone.

Run from the repository root (real meshes from the mirror):

    SHAPEREP_MESH_DIR=../shared/meshes python benchmarks/bench_process.py --repeats 3

Per repeat, interleaved (load changes hit both alike):

* ``baseline``: a fresh Python process builds the horse's LBO (not timed) and times only
  ``scipy.sparse.linalg.eigsh(S, k, M=M, sigma=-small, which="LM")`` — what a user would write
  (SuperLU, default tol and **default BLAS threads**);
* ``ours``: the wall time of the whole command ``shaperep basis MESH --method lbo --k K --out
  FILE`` from ``exec`` to exit (interpreter start, imports, reading the mesh, the operator,
  the solve with the default engine and workers, the checks, writing the ``.npz``).
``ours`` runs with Python's default bytecode cache (warmed by one run first), whatever the
calling environment says (this sandbox sets ``PYTHONDONTWRITEBYTECODE=1``).

Reported: best of ``--repeats`` of each, their ratio (goal ≥ 3 on the horse at k = 300), and
the 1-minute load average before and after. Prints a Markdown row; ``--out`` gets a CSV.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BASELINE = """
import sys, time
import scipy.sparse.linalg as spla
from shaperep import registry
from shaperep.geometry.sources import load_mesh
from shaperep.spectral.engine.reference import default_shift
stiffness, mass = registry.get("lbo").build(load_mesh(sys.argv[1]))
start = time.perf_counter()
spla.eigsh(stiffness, int(sys.argv[2]), M=mass, sigma=default_shift(stiffness, mass),
           which="LM")
print(time.perf_counter() - start)
"""


def baseline(mesh: str, k: int) -> float:
    out = subprocess.run([sys.executable, "-c", BASELINE, mesh, str(k)], check=True,
                         capture_output=True, text=True, cwd=REPO)
    return float(out.stdout.strip().splitlines()[-1])


def ours(mesh: str, k: int) -> float:
    """Wall time of the whole command, with Python's default bytecode cache."""
    shaperep = Path(sys.executable).with_name("shaperep")
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run([str(shaperep), "basis", mesh, "--method", "lbo", "--k", str(k),
                        "--quiet", "--out", str(Path(tmp) / "basis.npz")], check=True,
                       cwd=REPO, env=env)
        return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", default="horse_ref")
    parser.add_argument("--k", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default="results/bench", help="directory for process.csv")
    args = parser.parse_args()
    load = [os.getloadavg()[0]]
    times: dict[str, list[float]] = {"baseline": [], "ours": []}
    ours(args.mesh, args.k)  # warm-up: writes the bytecode cache a user's first run writes
    for _ in range(args.repeats):
        times["baseline"].append(baseline(args.mesh, args.k))
        times["ours"].append(ours(args.mesh, args.k))
    load.append(os.getloadavg()[0])
    best = {name: min(values) for name, values in times.items()}
    ratio = best["baseline"] / best["ours"]
    Path(args.out).mkdir(parents=True, exist_ok=True)
    with open(Path(args.out) / "process.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["mesh", "k", "baseline_solve_s", "ours_process_s", "ratio",
                         "load_before", "load_after", "repeats"])
        writer.writerow([args.mesh, args.k, best["baseline"], best["ours"], ratio, *load,
                         args.repeats])
    print("| mesh | k | baseline solve s | `shaperep basis` process s | ratio | load |")
    print("|---|---|---|---|---|---|")
    print(f"| {args.mesh} | {args.k} | {best['baseline']:.2f} | {best['ours']:.2f} | "
          f"**{ratio:.1f}** | {load[0]:.1f} → {load[1]:.1f} |")


if __name__ == "__main__":
    main()
