"""The fairness test of docs/beyond.md: fit on one pose of the horse, reconstruct the others.

Run from the repository root (real meshes from the mirror; several minutes per fitted method):

    SHAPEREP_MESH_DIR=../shared/meshes .venv/bin/python benchmarks/beyond_generalisation.py \\
        --out results/bench

Protocol (the paper's Fig. 8, under the ``paper`` conventions: closed holes, ‖X − X̂‖_F with
the metric projection, k = 300): every method's basis is fitted (α searched, or tuned) on the
*training* pose only, then each other pose's coordinates are projected onto that one basis
(fixed basis and mass; the poses share the connectivity). Training poses: the reference horse
(``horse_ref``, tested on all 24 gallop poses) and gallop pose 1 (tested on poses 2–24). A
fitted basis that merely copied its training shape would do well on it and badly on the
others. Writes ``generalisation.csv`` (one row per method, training pose and tested pose) and
prints the averages as Markdown.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import pandas as pd

import shaperep
from shaperep.spectral.projection import Projector

POSES = [f"horse_gallop_{i:02d}" for i in range(1, 25)]
METHODS = {  # method: options of build_basis (the paper config's instances)
    "lbo": {},
    "interpolated": {"alpha": "auto"},
    "fragments": {"params": {"parts": 12, "width": 0.4}},
    "tuned-conformal": {"params": {"m": 20, "max_solves": 6}},
    "hamiltonian": {"params": {"m": 20, "max_solves": 6}},
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--k", type=int, default=300)
    parser.add_argument("--methods", nargs="*", default=list(METHODS))
    parser.add_argument("--train", nargs="*", default=["horse_ref", POSES[0]],
                        help="training poses (default: the reference horse and pose 1)")
    parser.add_argument("--out", default="results/bench")
    args = parser.parse_args()
    meshes = {name: shaperep.load_mesh(name, close_holes=True)
              for name in ["horse_ref", *POSES]}
    rows = []
    for train in args.train:
        tested = [pose for pose in POSES if pose != train]
        for method in args.methods:
            start = time.perf_counter()
            basis = shaperep.build_basis(meshes[train], method, args.k, conventions="paper",
                                         **METHODS[method])
            seconds = time.perf_counter() - start
            n_params = int(basis.info.get("n_params", 0))
            for pose in [train, *tested]:  # the training pose first
                error = Projector(meshes[pose], basis, "metric").error(args.k, "frobenius")
                rows.append({"method": method, "train": train, "pose": pose,
                             "held_out": pose != train, "frobenius": error,
                             "n_params": n_params, "fit_seconds": seconds})
            print(f"{method} on {train}: {seconds:.0f} s", flush=True)
    table = pd.DataFrame(rows)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    table.to_csv(Path(args.out) / "generalisation.csv", index=False)
    summary = (table.groupby(["train", "method", "held_out"], sort=False)["frobenius"].mean()
               .unstack("held_out").rename(columns={False: "training pose",
                                                    True: "held-out poses (mean)"}))
    print(summary.to_string(float_format=lambda v: f"{v:.4f}"))


if __name__ == "__main__":
    main()
