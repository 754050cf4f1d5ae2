"""Golden-result regression: recompute a small table of scores and compare it with a stored one.

Usage (documented in docs/reproduction.md)::

    python -m shaperep.regression check  tests/golden/fast.csv       # compare, print moved rows
    python -m shaperep.regression update tests/golden/fast.csv       # regenerate after a change
    python -m shaperep.regression check-paper results/tables/paper_comparison.csv
                                        # a workflow run against tests/golden/paper_comparison.csv
    python -m shaperep.regression update-paper results/tables/paper_comparison.csv

A case is (mesh spec, method, parameters, k); each row of the table is one (case, projection,
measure) with the score and the k-th eigenvalue. ``mirror`` cases (real meshes) are skipped
when no mesh mirror is configured.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from shaperep.mesh import load_mesh
from shaperep.pipeline import build_basis, scores

KEY_COLUMNS = ["mesh", "method", "params", "k", "projection", "measure"]
VALUE_COLUMNS = ["score", "eigenvalue_k"]
DEFAULT_RTOL = 1e-6
#: The paper-comparison golden (workflow/README.md): key columns and the compared value.
PAPER_GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "golden" / "paper_comparison.csv"
PAPER_KEY_COLUMNS = ["mesh", "method", "compares_to", "k", "quantity", "measure", "projection"]
PAPER_VALUE_COLUMNS = ["ours"]


@dataclass(frozen=True)
class Case:
    mesh: str
    method: str
    k: int
    params: dict[str, Any] = field(default_factory=dict)
    close_holes: bool = False
    needs_mirror: bool = False


_PARAMS = {"interpolated": {"alpha": 0.4}, "equi-affine": {"alpha": 0.3}}
_METHODS = ["graph-laplacian", "lbo", "scale-invariant", "interpolated", "equi-affine"]

FAST_CASES: tuple[Case, ...] = (
    *(Case("procedural:bumpy-sphere:3", m, 30, _PARAMS.get(m, {})) for m in _METHODS),
    *(Case("procedural:barbell:1", m, 30, _PARAMS.get(m, {})) for m in _METHODS),
    Case("procedural:barbell:1", "graph-laplacian", 30, {"variant": "random-walk"}),
    *(Case("horse_ref", m, 100, _PARAMS.get(m, {}), close_holes=True, needs_mirror=True)
      for m in _METHODS),
)


def gap_below(eigenvalues, k: int, rel_gap: float = 1e-6) -> int:
    """Largest j ≤ k with λ_j < λ_{j+1} by a relative gap (1-based j).

    Truncating inside a degenerate eigenspace (symmetric meshes, e.g. the icosphere's graph
    Laplacian) makes the error depend on the solver's arbitrary rotation of that eigenspace;
    golden values are only recorded at k that end a cluster.
    """
    scale = float(abs(eigenvalues[-1]))
    for j in range(min(k, len(eigenvalues) - 1), 0, -1):
        if eigenvalues[j] - eigenvalues[j - 1] > rel_gap * scale:
            return j
    raise ValueError("no spectral gap below k")


def compute_table(cases=FAST_CASES, ks_fraction=(0.5, 1.0)) -> pd.DataFrame:
    """Scores for every case at k and k/2, both projections, both main measures."""
    rows = []
    meshes: dict[tuple[str, bool], Any] = {}
    for case in cases:
        if case.needs_mirror and not os.environ.get("SHAPEREP_MESH_DIR"):
            continue
        key = (case.mesh, case.close_holes)
        if key not in meshes:
            meshes[key] = load_mesh(case.mesh, close_holes=case.close_holes)
        mesh = meshes[key]
        basis = build_basis(mesh, case.method, case.k + 1, case.params)
        ks = sorted({gap_below(basis.eigenvalues, round(f * case.k)) for f in ks_fraction})
        for projection in ("metric", "area-optimal"):
            for measure in ("area", "frobenius"):
                for k, value in scores(mesh, basis, ks, projection, measure).items():
                    rows.append({"mesh": case.mesh + (" closed" if case.close_holes else ""),
                                 "method": case.method,
                                 "params": json.dumps(case.params, sort_keys=True),
                                 "k": k, "projection": projection, "measure": measure,
                                 "score": value, "eigenvalue_k": basis.eigenvalues[k - 1]})
    return pd.DataFrame(rows, columns=KEY_COLUMNS + VALUE_COLUMNS)


def compare(expected: pd.DataFrame, actual: pd.DataFrame, rtol: float = DEFAULT_RTOL,
            atol_fraction: float = 1e-12, key_columns: list[str] | None = None,
            value_columns: list[str] | None = None) -> pd.DataFrame:
    """Rows whose values moved beyond ``rtol`` (or that are missing on one side).

    Eigenvalues near zero (the constant mode) are compared with an absolute tolerance of
    ``atol_fraction`` times the largest eigenvalue of the table. ``key_columns`` /
    ``value_columns``: default :data:`KEY_COLUMNS` / :data:`VALUE_COLUMNS`.
    """
    key_columns = key_columns or KEY_COLUMNS
    merged = expected.merge(actual, on=key_columns, how="outer", suffixes=("_golden", "_now"),
                            indicator=True)
    moved = merged["_merge"] != "both"
    for column in value_columns or VALUE_COLUMNS:
        golden, now = merged[f"{column}_golden"], merged[f"{column}_now"]
        atol = atol_fraction * float(expected[column].abs().max())
        moved |= (now - golden).abs() > rtol * golden.abs() + atol
        merged[f"{column}_rel_change"] = (now - golden) / golden.abs()
    return merged[moved].drop(columns="_merge")


def format_diff(diff: pd.DataFrame, key_columns: list[str] | None = None,
                value_columns: list[str] | None = None) -> str:
    prefixes = tuple(value_columns or ("score", "eigenvalue"))
    columns = (key_columns or KEY_COLUMNS) + [c for c in diff.columns if c.startswith(prefixes)]
    with pd.option_context("display.width", 200, "display.max_columns", 30,
                           "display.float_format", "{:.9g}".format):
        return diff[columns].to_string(index=False)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m shaperep.regression",
                                     description="check or regenerate a golden score table")
    parser.add_argument("action", choices=["check", "update", "check-paper", "update-paper"])
    parser.add_argument("table", type=Path, help="golden table (check-paper: a fresh "
                        "results/tables/paper_comparison.csv)")
    parser.add_argument("--rtol", type=float, default=DEFAULT_RTOL)
    parser.add_argument("--golden", type=Path, default=PAPER_GOLDEN,
                        help="check-paper: the golden paper comparison")
    args = parser.parse_args(argv)
    if args.action == "check-paper":
        return check_paper(args.table, args.golden, args.rtol)
    if args.action == "update-paper":
        return update_paper(args.table, args.golden)
    actual = compute_table()
    if args.action == "update":
        args.table.parent.mkdir(parents=True, exist_ok=True)
        actual.to_csv(args.table, index=False, float_format="%.12g")
        print(f"wrote {len(actual)} rows to {args.table}")
        return 0
    expected = pd.read_csv(args.table)
    expected = expected[expected["mesh"].isin(set(actual["mesh"]))]  # mirror cases may be off
    diff = compare(expected, actual, args.rtol)
    if diff.empty:
        print(f"{len(actual)} rows match {args.table} within rtol {args.rtol:g}")
        return 0
    print(f"{len(diff)} rows moved beyond rtol {args.rtol:g}:\n{format_diff(diff)}")
    return 1


def check_paper(table: Path, golden: Path = PAPER_GOLDEN, rtol: float = DEFAULT_RTOL) -> int:
    """Compare a workflow's paper_comparison.csv (column ``ours``) with the golden one."""
    expected, actual = pd.read_csv(golden), pd.read_csv(table)
    diff = compare(expected, actual, rtol, 0.0, PAPER_KEY_COLUMNS, PAPER_VALUE_COLUMNS)
    if diff.empty:
        print(f"{len(actual)} rows of {table} match {golden} within rtol {rtol:g}")
        return 0
    print(f"{len(diff)} rows moved beyond rtol {rtol:g} (or missing on one side):\n"
          f"{format_diff(diff, PAPER_KEY_COLUMNS, PAPER_VALUE_COLUMNS)}")
    return 1


def update_paper(table: Path, golden: Path = PAPER_GOLDEN) -> int:
    """Regenerate the golden paper comparison from a workflow's paper_comparison.csv."""
    fresh = pd.read_csv(table)[PAPER_KEY_COLUMNS + PAPER_VALUE_COLUMNS]
    fresh.to_csv(golden, index=False, float_format="%.10g")
    print(f"wrote {len(fresh)} rows to {golden}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
