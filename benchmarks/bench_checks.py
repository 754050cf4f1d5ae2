"""The basis checks' share of a solve: ``solve_eigenbasis`` wall time minus the solver's own
(``basis.seconds``) — residuals, orthonormality (band by band for ``ldlt``, or the whole Gram
matrix), the certificate, signs — against the solve. Goal (issue 19): checks ≤ 10 % of the
solve. Also prints the whole Gram matrix's time, what the check cost before it went band by
band, and the reported orthonormality bound beside the true deviation.

Run from the repository root (real meshes from the mirror):

    SHAPEREP_MESH_DIR=../shared/meshes python benchmarks/bench_checks.py --repeats 3
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from shaperep import registry
from shaperep.geometry.sources import load_mesh
from shaperep.spectral.checks import mass_gram
from shaperep.spectral.eigen import solve_eigenbasis


def measure(mesh_name: str, k: int, repeats: int) -> dict:
    stiffness, mass = registry.get("lbo").build(load_mesh(mesh_name))
    best: dict = {}
    for _ in range(repeats):
        start = time.perf_counter()
        basis = solve_eigenbasis(stiffness, mass, k)
        total = time.perf_counter() - start
        start = time.perf_counter()
        gram = mass_gram(basis.mass, basis.eigenvectors)
        gram_s = time.perf_counter() - start
        row = {"solve_s": basis.seconds, "checks_s": total - basis.seconds, "gram_s": gram_s,
               "bound": basis.info["certificate"]["orthonormality"],
               "true": float(np.abs(gram - np.eye(k)).max()),
               "by": basis.info["engine"]["orthonormality_by"]}
        if not best or row["checks_s"] + row["solve_s"] < best["checks_s"] + best["solve_s"]:
            best = row
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="*", default=["horse_ref:300", "centaur0:500"])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print("| mesh | k | solve s | checks s | share | whole Gram s | checked by | reported "
          "orthonormality | true |")
    print("|---|---|---|---|---|---|---|---|---|")
    for case in args.cases:
        name, k = case.rsplit(":", 1)
        r = measure(name, int(k), args.repeats)
        print(f"| {name} | {k} | {r['solve_s']:.3f} | {r['checks_s']:.3f} | "
              f"**{100 * r['checks_s'] / r['solve_s']:.0f} %** | {r['gram_s']:.3f} | {r['by']} | "
              f"{r['bound']:.1e} | {r['true']:.1e} |")
    print(f"1-minute load {load:.2f} → {os.getloadavg()[0]:.2f} (2 CPUs)")


if __name__ == "__main__":
    main()
