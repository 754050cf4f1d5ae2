"""Golden-result regression: recompute a small table of scores and compare it with a stored one.

Usage (documented in docs/reproduction.md)::

    shaperep regression check  tests/golden/fast.csv     # compare, print the rows that moved
    shaperep regression update tests/golden/fast.csv     # regenerate after an intended change
    shaperep regression add    tests/golden/fast.csv     # add rows of new methods, keep the rest
    shaperep regression check-paper results/tables/paper_comparison.csv
                                        # a workflow run against tests/golden/paper_comparison.csv
    shaperep regression check-paper --subset results/tables/paper_comparison.csv
                                        # a run of config/paper.yaml (fewer methods)
    shaperep regression update-paper results/tables/paper_comparison.csv

A case is (mesh, method, parameters, k): every method shipped in ``methods/`` at its declared
``example`` parameters and at each convention bundle's parameters, on two procedural meshes and
(with a mesh mirror) the closed horse. Each row is a score row (:mod:`shaperep.harness.rows`)
reduced to :data:`KEY_COLUMNS` and :data:`VALUE_COLUMNS`; k is recorded only at the end of an
eigenvalue cluster (:func:`gap_below`).

A shipped method without golden rows (a metric just added to ``methods/``) is not a failure:
``check`` compares every row the table has and names the methods it has none for
(:func:`missing_methods`); ``add`` computes exactly those methods' rows and appends them,
leaving every existing row as it is. Meshes that need the mirror are kept from the table when
no mirror is set (``update`` and ``add`` say so).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from shaperep import registry
from shaperep.geometry.sources import load_mesh
from shaperep.harness.request import RunRequest
from shaperep.harness.rows import score_rows
from shaperep.harness.run import declined, solve
from shaperep.io import check_output

KEY_COLUMNS = ["mesh", "method", "params", "k", "projection", "measure"]
VALUE_COLUMNS = ["mse", "eigenvalue_k"]
DEFAULT_RTOL = 1e-6
# Tolerances per golden quantity, from what the numerics guarantee (docs/engine.md,
# "Tolerances of the golden tables"), so that a check flags real changes on every machine
# and never the last bits of another BLAS kernel:
#: certified eigenvalues (the degenerate suite's bound against dense LAPACK)
EIGENVALUE_RTOL = 1e-8
#: errors of a certified basis at a k that ends a cluster (golden k have a gap ≥ 1e-6 λ_k)
ERROR_RTOL = DEFAULT_RTOL
#: α* is only defined to the search's tolerance in α (config xtol: 0.01)
ALPHA_ATOL = 0.01
#: the error at a searched α*: α* moves within xtol, the error by its (second-order) change
#: there; measured: 4.7e-6 relative between OpenBLAS kernels
SEARCHED_ERROR_RTOL = 1e-4
#: fitted methods (a fit stopped after max_solves = 3 exact solves): the optimiser's path
#: moves with round-off — measured between OpenBLAS kernels (same code): tuned-conformal on the
#: horse 4.3 % in error and 7 % in λ_k, hamiltonian on the barbell 32 % in error. So a golden
#: row of a fitted method only guards against gross breakage; their guarantees are the
#: contract tests' (orthonormal, complete, never worse than the start).
FITTED_RTOL = 0.5
#: The paper-comparison golden (workflow/README.md): key columns and the compared value.
PAPER_GOLDEN = Path(__file__).resolve().parents[2] / "tests" / "golden" / "paper_comparison.csv"
PAPER_KEY_COLUMNS = ["mesh", "method", "compares_to", "k", "quantity", "measure", "projection"]
PAPER_VALUE_COLUMNS = ["ours"]
#: (mesh spec, close holes, k, needs the mesh mirror)
MESHES = (("procedural:bumpy-sphere:3", False, 30, False),
          ("procedural:barbell:1", False, 30, False),
          ("horse_ref", True, 100, True))


@dataclass(frozen=True)
class Case:
    mesh: str
    method: str
    k: int
    params: dict[str, Any] = field(default_factory=dict)
    close_holes: bool = False
    needs_mirror: bool = False

    @property
    def label(self) -> str:
        return self.mesh + (" closed" if self.close_holes else "")


def shipped_methods() -> list[str]:
    """Methods of the repository's ``methods/`` folder (not plug-ins from elsewhere)."""
    return [name for name in registry.names() if registry.origin(name).startswith("methods/")]


def missing_methods(golden: pd.DataFrame) -> list[str]:
    """Shipped methods that have no row in the golden table ``golden`` (add them with
    ``shaperep regression add TABLE``)."""
    have = set(golden["method"])
    return [name for name in shipped_methods() if name not in have]


def cases(methods: Sequence[str] | None = None) -> list[Case]:
    """Every shipped method (or those of ``methods``) at its example parameters and at each
    convention bundle's."""
    out = []
    for mesh, close, k, mirror in MESHES:
        for name in shipped_methods():
            if methods is not None and name not in methods:
                continue
            method = registry.get(name)
            settings = [dict(method.example)]
            for bundle in method.conventions.values():
                settings.append({**method.example, **dict(bundle.params)})
            for params in {json.dumps(p, sort_keys=True): p for p in settings}.values():
                out.append(Case(mesh, name, k, params, close, mirror))
    return out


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


def compute_table(selected: Sequence[Case] | None = None,
                  ks_fraction=(0.5, 1.0)) -> pd.DataFrame:
    """Scores for every case at k and k/2 (moved below eigenvalue clusters), both main
    projections and measures; mirror cases are skipped when no mesh mirror is set, and so is a
    case the method declines (:meth:`~shaperep.method.Method.skip_reason`)."""
    rows = []
    meshes: dict[tuple[str, bool], Any] = {}
    for case in cases() if selected is None else selected:
        if case.needs_mirror and not os.environ.get("SHAPEREP_MESH_DIR"):
            continue
        key = (case.mesh, case.close_holes)
        if key not in meshes:
            meshes[key] = load_mesh(case.mesh, close_holes=case.close_holes)
        mesh = meshes[key]
        request = RunRequest.create(case.mesh, case.method, case.k + 1, params=case.params,
                                    close_holes=case.close_holes)
        basis = solve(request, mesh)
        if declined(basis):
            continue
        ks = sorted({gap_below(basis.eigenvalues, round(f * case.k)) for f in ks_fraction})
        for row in score_rows(mesh, basis, ks, ["metric", "area-optimal"],
                              ["area", "frobenius"], method=case.method,
                              conventions=request.labels.conventions, mesh_label=case.label):
            rows.append({**row, "params": json.dumps(case.params, sort_keys=True)})
    frame = pd.DataFrame(rows, columns=KEY_COLUMNS + VALUE_COLUMNS)
    return frame.sort_values(KEY_COLUMNS[:2], kind="stable").reset_index(drop=True)


def _fitted(method: str) -> bool:
    try:
        return bool(registry.get(method).fitted)
    except Exception:  # a method not installed here: the default tolerances
        return False


def tolerances(merged: pd.DataFrame, column: str) -> tuple[pd.Series, pd.Series]:
    """Per-row (rtol, atol-in-units-of-|golden|) of ``column`` from the policy above."""
    index = merged.index
    fitted = merged["method"].map(_fitted) if "method" in merged else pd.Series(False, index)
    if column == "eigenvalue_k":
        rtol = pd.Series(EIGENVALUE_RTOL, index)
    elif "quantity" in merged:  # the paper comparison: α* rows and errors at searched α*
        # by method, not (mesh, method): the gallop's poses are scored in the reference mesh's
        # bases, at that mesh's searched α*, and have no α* row of their own
        searched = merged.groupby("method")["quantity"].transform(
            lambda q: (q == "alpha_star").any())
        rtol = pd.Series(ERROR_RTOL, index).where(~searched, SEARCHED_ERROR_RTOL)
        alpha = merged["quantity"] == "alpha_star"
        return rtol.where(~alpha, 0.0), pd.Series(0.0, index).where(~alpha, ALPHA_ATOL)
    else:
        rtol = pd.Series(ERROR_RTOL, index)
    return rtol.where(~fitted, FITTED_RTOL), pd.Series(0.0, index)


def compare(expected: pd.DataFrame, actual: pd.DataFrame, rtol: float | None = None,
            atol_fraction: float = 1e-12, key_columns: list[str] | None = None,
            value_columns: list[str] | None = None) -> pd.DataFrame:
    """Rows whose values moved beyond their tolerance (or that are missing on one side).

    ``rtol=None`` (the default) applies each quantity's tolerance (:func:`tolerances`); a
    number overrides it for every row. Eigenvalues near zero (the constant mode) are compared
    with an absolute tolerance of ``atol_fraction`` times the largest value of the column.
    ``key_columns`` / ``value_columns``: default :data:`KEY_COLUMNS` / :data:`VALUE_COLUMNS`.
    """
    key_columns = key_columns or KEY_COLUMNS
    merged = expected.merge(actual, on=key_columns, how="outer", suffixes=("_golden", "_now"),
                            indicator=True)
    moved = merged["_merge"] != "both"
    for column in value_columns or VALUE_COLUMNS:
        golden, now = merged[f"{column}_golden"], merged[f"{column}_now"]
        atol = atol_fraction * float(expected[column].abs().max())
        if rtol is None:
            row_rtol, row_atol = tolerances(merged, column)
        else:
            row_rtol, row_atol = rtol, 0.0
        moved |= (now - golden).abs() > row_rtol * golden.abs() + row_atol + atol
        merged[f"{column}_rel_change"] = (now - golden) / golden.abs()
    return merged[moved].drop(columns="_merge")


def format_diff(diff: pd.DataFrame, key_columns: list[str] | None = None,
                value_columns: list[str] | None = None) -> str:
    prefixes = tuple(value_columns or VALUE_COLUMNS)
    columns = (key_columns or KEY_COLUMNS) + [c for c in diff.columns if c.startswith(prefixes)]
    with pd.option_context("display.width", 200, "display.max_columns", 30,
                           "display.float_format", "{:.9g}".format):
        return diff[columns].to_string(index=False)


def _has_columns(columns: list[str]):
    """``ours`` of :func:`shaperep.io.check_output`: a CSV whose header has ``columns``."""
    def ours(path: Path) -> bool:
        try:
            with open(path, encoding="utf-8") as fh:
                header = fh.readline().strip().split(",")
        except (OSError, UnicodeDecodeError):
            return False
        return set(columns) <= set(header)

    return ours


def run(action: str, table: str | Path, rtol: float | None = None,
        golden: str | Path | None = None, subset: bool = False, force: bool = False) -> int:
    """``shaperep regression ACTION TABLE``: 0 when the table matches, 1 when rows moved.
    ``update`` and ``update-paper`` refuse to overwrite their input or a file that is not a
    golden table of their kind (unless ``force``)."""
    table, golden = Path(table), Path(golden) if golden else PAPER_GOLDEN
    if action == "check-paper":
        return check_paper(table, golden, rtol, subset)
    if action == "update-paper":
        check_output(golden, [table], force=force, kind="golden paper comparison (a CSV "
                     f"with columns {', '.join(PAPER_KEY_COLUMNS)})",
                     ours=_has_columns(PAPER_KEY_COLUMNS + PAPER_VALUE_COLUMNS))
        return update_paper(table, golden)
    if action == "add":
        return add_methods(table)
    if action == "update":
        check_output(table, [], force=force, kind="golden score table (a CSV with columns "
                     f"{', '.join(KEY_COLUMNS)})", ours=_has_columns(KEY_COLUMNS))
    if action == "update":
        actual = compute_table()
        table.parent.mkdir(parents=True, exist_ok=True)
        write_csv_exact(_keep_unrun_meshes(table, actual), table)
        print(f"wrote {len(actual)} rows to {table}")
        return 0
    expected = pd.read_csv(table)
    missing = missing_methods(expected)
    actual = compute_table(cases([m for m in shipped_methods() if m not in missing]))
    expected = expected[expected["mesh"].isin(set(actual["mesh"]))]  # mirror cases may be off
    if missing:
        print(f"no golden rows yet for {', '.join(missing)}: run `shaperep regression add "
              f"{table}` (with SHAPEREP_MESH_DIR set) and commit the table")
    diff = compare(expected, actual, rtol)
    if diff.empty:
        print(f"{len(actual)} rows match {table} within {_tolerance_text(rtol)}")
        return 0
    print(f"{len(diff)} rows moved beyond {_tolerance_text(rtol)}:\n{format_diff(diff)}")
    return 1


def _keep_unrun_meshes(table: Path, actual: pd.DataFrame) -> pd.DataFrame:
    """``actual`` plus the stored rows of meshes it lacks (mirror cases without a mirror)."""
    if not table.is_file():
        return actual
    stored = pd.read_csv(table)
    kept = stored[~stored["mesh"].isin(set(actual["mesh"]))]
    if len(kept):
        print(f"kept {len(kept)} stored rows of {', '.join(sorted(set(kept['mesh'])))} "
              "(not recomputed: set SHAPEREP_MESH_DIR)")
    both = pd.concat([actual, kept], ignore_index=True)
    return both.sort_values(KEY_COLUMNS[:2], kind="stable").reset_index(drop=True)


def add_methods(table: Path) -> int:
    """``shaperep regression add TABLE``: append the rows of shipped methods the table has
    none for; every existing row stays exactly as stored."""
    stored = pd.read_csv(table)
    missing = missing_methods(stored)
    if not missing:
        print(f"every shipped method has rows in {table}; nothing to add")
        return 0
    fresh = compute_table(cases(missing))
    if not os.environ.get("SHAPEREP_MESH_DIR"):
        print("no mesh mirror (SHAPEREP_MESH_DIR): the horse rows of "
              f"{', '.join(missing)} are not added")
    with open(table, "a", newline="") as fh:
        fresh[KEY_COLUMNS + VALUE_COLUMNS].to_csv(fh, index=False, header=False,
                                                  float_format="%.12g")
    print(f"added {len(fresh)} rows of {', '.join(missing)} to {table}")
    return 0


def _tolerance_text(rtol: float | None) -> str:
    if rtol is not None:
        return f"rtol {rtol:g}"
    return (f"their tolerances (eigenvalues {EIGENVALUE_RTOL:g}, errors {ERROR_RTOL:g}, at a "
            f"searched α* {SEARCHED_ERROR_RTOL:g}, α* ±{ALPHA_ATOL:g}, fitted methods "
            f"{FITTED_RTOL:g}; docs/engine.md)")


def write_csv_exact(frame: pd.DataFrame, target: Path) -> None:
    """Golden tables keep 12 significant digits (tables elsewhere: 10)."""
    frame.to_csv(target, index=False, float_format="%.12g")


def check_paper(table: Path, golden: Path = PAPER_GOLDEN, rtol: float | None = None,
                subset: bool = False) -> int:
    """Compare a workflow's paper_comparison.csv (column ``ours``) with the golden one.

    ``subset``: only the golden rows of the (mesh, method) pairs the table has (a config that
    runs fewer methods); every row of those pairs must still be there and match."""
    expected, actual = pd.read_csv(golden), pd.read_csv(table)
    if subset:
        pairs = ["mesh", "method"]
        ran = expected[pairs].apply(tuple, axis=1).isin(set(actual[pairs].apply(tuple, axis=1)))
        skipped = sorted(set(expected.loc[~ran, pairs].apply(tuple, axis=1)))
        if skipped:
            print(f"not in this run, skipped: {len(skipped)} (mesh, method) pairs, "
                  f"{int((~ran).sum())} golden rows: "
                  + ", ".join(f"{mesh}/{method}" for mesh, method in skipped))
        expected = expected[ran]
    diff = compare(expected, actual, rtol, 0.0, PAPER_KEY_COLUMNS, PAPER_VALUE_COLUMNS)
    if diff.empty:
        print(f"{len(actual)} rows of {table} match {golden} within {_tolerance_text(rtol)}")
        return 0
    print(f"{len(diff)} rows moved beyond {_tolerance_text(rtol)} (or missing on one side):\n"
          f"{format_diff(diff, PAPER_KEY_COLUMNS, PAPER_VALUE_COLUMNS)}")
    return 1


def update_paper(table: Path, golden: Path = PAPER_GOLDEN) -> int:
    """Regenerate the golden paper comparison from a workflow's paper_comparison.csv."""
    fresh = pd.read_csv(table)[PAPER_KEY_COLUMNS + PAPER_VALUE_COLUMNS]
    fresh.to_csv(golden, index=False, float_format="%.10g")
    print(f"wrote {len(fresh)} rows to {golden}")
    return 0

