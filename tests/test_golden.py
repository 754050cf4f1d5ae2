"""Result regression against tests/golden/fast.csv (regenerate: `shaperep regression update
tests/golden/fast.csv`, and say why in the commit).

Every row of the table is checked; a method shipped in methods/ without rows yet (a metric just
added) is reported as skipped with the command that adds its rows (`shaperep regression add
tests/golden/fast.csv`, which keeps every existing row). Rows are at each method's example
parameters and each convention bundle's; procedural cases always run, the horse cases through
the mesh mirror.
"""

import numpy as np
import pandas as pd
import pytest
from conftest import REPO

from shaperep.geometry.sources import load_mesh
from shaperep.harness import regression
from shaperep.harness.request import RunRequest
from shaperep.harness.run import solve
from shaperep.spectral.projection import Projector

GOLDEN = REPO / "tests" / "golden" / "fast.csv"


@pytest.fixture(scope="module")
def golden() -> pd.DataFrame:
    return pd.read_csv(GOLDEN)


def _recompute(golden: pd.DataFrame, on_mirror: bool) -> pd.DataFrame:
    """The recomputed rows of every method the golden table has rows for, on the procedural
    meshes or on the mirror's (the horse)."""
    selected = [case for case in regression.cases(sorted(set(golden["method"])))
                if case.needs_mirror == on_mirror]
    return regression.compute_table(selected)


@pytest.fixture(scope="module")
def actual(golden) -> pd.DataFrame:
    """The procedural rows (default tier)."""
    return _recompute(golden, on_mirror=False)


@pytest.fixture(scope="module")
def actual_on_mirror(mirror, golden) -> pd.DataFrame:
    """The horse's rows (full tier: the ``mirror`` fixture; ≈ 5 min)."""
    return _recompute(golden, on_mirror=True)


@pytest.mark.parametrize("name", regression.shipped_methods())
def test_every_shipped_method_has_golden_rows(name, golden):
    if name not in set(golden["method"]):
        pytest.skip(f"{name}: no golden rows yet: run `shaperep regression add "
                    "tests/golden/fast.csv` (with SHAPEREP_MESH_DIR set) and commit the table")
    assert set(golden.loc[golden["method"] == name, "mesh"]) >= {
        mesh for mesh, _, _, mirror in regression.MESHES if not mirror}


def test_every_golden_method_is_shipped(golden):
    """A row of a method that is gone (renamed, deleted) fails: rows are never silently
    dropped."""
    assert set(golden["method"]) <= set(regression.shipped_methods())


def _check(actual: pd.DataFrame, golden: pd.DataFrame) -> None:
    expected = golden[golden["mesh"].isin(set(actual["mesh"]))]
    assert len(expected) == len(actual) > 0
    diff = regression.compare(expected, actual)
    assert diff.empty, "rows moved beyond their tolerances:\n" + regression.format_diff(diff)


def test_scores_match_golden_table(actual, golden):
    _check(actual, golden)


def test_horse_scores_match_golden_table(actual_on_mirror, golden):
    _check(actual_on_mirror, golden)


def test_every_golden_value_is_finite_and_positive(actual):
    assert actual[regression.VALUE_COLUMNS].notna().all().all()
    assert (actual["mse"] > 0).all()


def test_comparison_detects_a_perturbed_input(golden):
    """Moving one vertex by 1e-3 of the bbox diagonal must move some rows beyond tolerance."""
    mesh = load_mesh("procedural:bumpy-sphere:3")
    expected = golden[(golden["mesh"] == "procedural:bumpy-sphere:3")
                      & (golden["method"] == "interpolated")]
    ks = sorted(int(k) for k in expected["k"].unique())
    params = expected["params"].iloc[0]
    vertices = mesh.vertices.copy()
    vertices[17] += 1e-3 * mesh.bbox_diagonal()
    perturbed = mesh.with_vertices(vertices)
    request = RunRequest.create("procedural:bumpy-sphere:3", "interpolated", 31, alpha=0.4)
    basis = solve(request, perturbed)
    rows = [{"mesh": "procedural:bumpy-sphere:3", "method": "interpolated", "params": params,
             "k": k, "projection": p, "measure": m,
             "mse": Projector(perturbed, basis, p).error(k, m),
             "eigenvalue_k": basis.eigenvalues[k - 1]}
            for p in ("metric", "area-optimal") for m in ("area", "frobenius") for k in ks]
    diff = regression.compare(expected, pd.DataFrame(rows))
    assert len(diff) >= len(rows) // 2
    assert "mse_rel_change" in regression.format_diff(diff)


def test_golden_k_ends_a_degenerate_cluster():
    """k is moved below a cluster of equal eigenvalues, never inside it."""
    lam = np.array([0.0, 1.0, 1.0, 1.0, 2.0, 3.0, 3.0, 4.0])
    assert regression.gap_below(lam, 3) == 1
    assert regression.gap_below(lam, 4) == 4
    assert regression.gap_below(lam, 6) == 5


def test_check_paper_subset_compares_only_the_pairs_run(tmp_path, capsys):
    """A run of fewer methods (config/paper.yaml) passes with --subset only, and a moved or
    missing row of a pair it ran still fails."""
    golden = pd.read_csv(regression.PAPER_GOLDEN)
    part = golden[golden["method"] != "curvedness"]
    table = tmp_path / "paper_comparison.csv"
    part.to_csv(table, index=False)
    assert regression.check_paper(table) == 1                      # curvedness rows missing
    assert regression.check_paper(table, subset=True) == 0
    assert "horse/curvedness" in capsys.readouterr().out
    moved = part.copy()
    moved.loc[moved.index[0], "ours"] *= 1 + 1e-5
    moved.to_csv(table, index=False)
    assert regression.check_paper(table, subset=True) == 1
    part.iloc[1:].to_csv(table, index=False)                        # one row of a run pair lost
    assert regression.check_paper(table, subset=True) == 1


def test_add_appends_a_missing_method_and_keeps_every_stored_row(golden, tmp_path, capsys):
    """`shaperep regression add` on a table lacking one method's rows: the stored lines stay
    byte for byte, the method's rows come back equal to the golden ones (within their
    tolerances)."""
    from shaperep import registry

    name = next(n for n in sorted(set(golden["method"])) if not registry.get(n).fitted)
    lines = GOLDEN.read_text().splitlines(keepends=True)
    kept = [line for line in lines if f",{name}," not in line]
    table = tmp_path / "fast.csv"
    table.write_text("".join(kept))
    assert regression.run("add", table) == 0
    assert name in capsys.readouterr().out
    after = table.read_text()
    assert after.startswith("".join(kept))
    added = pd.read_csv(table).iloc[len(kept) - 1:]
    assert set(added["method"]) == {name} and len(added) > 0
    expected = golden[(golden["method"] == name) & golden["mesh"].isin(set(added["mesh"]))]
    assert regression.compare(expected, added).empty
    assert regression.run("add", table) == 0  # nothing left to add
    assert "nothing to add" in capsys.readouterr().out


def test_check_names_the_methods_without_rows_and_still_checks_the_rest(golden, tmp_path,
                                                                        capsys):
    """`shaperep regression check` on a table holding one method's rows: those are compared
    (and pass), every other shipped method is named as having no golden rows yet (exit 0); a
    moved row of the method still fails."""
    from shaperep import registry

    name = next(n for n in sorted(set(golden["method"])) if not registry.get(n).fitted)
    table = tmp_path / "fast.csv"
    lines = GOLDEN.read_text().splitlines(keepends=True)
    table.write_text("".join([lines[0], *(line for line in lines if f",{name}," in line)]))
    assert regression.run("check", table) == 0
    out = capsys.readouterr().out
    others = [m for m in regression.shipped_methods() if m != name]
    assert f"no golden rows yet for {', '.join(others)}" in out and "rows match" in out
    moved = pd.read_csv(table)
    # a procedural row: checked with or without the mirror (the horse rows need it)
    moved.loc[moved["mesh"].str.startswith("procedural:").idxmax(), "mse"] *= 1 + 1e-5
    regression.write_csv_exact(moved, table)
    assert regression.run("check", table) == 1


def test_each_golden_quantity_has_its_own_tolerance(tmp_path):
    """α* within xtol, an error at a searched α* (also the gallop's, in the horse's basis at its
    α*) within 1e-4, any other error within 1e-6: the paper golden passes with the first and
    fails beyond each."""
    golden = pd.read_csv(regression.PAPER_GOLDEN)
    table = tmp_path / "paper_comparison.csv"

    def check(select, factor=None, shift=None) -> int:
        moved = golden.copy()
        index = moved.index[select(moved)][0]
        if factor is not None:
            moved.loc[index, "ours"] *= factor
        else:
            moved.loc[index, "ours"] += shift
        moved.to_csv(table, index=False)
        return regression.check_paper(table)

    alpha = lambda f: f["quantity"] == "alpha_star"  # noqa: E731
    searched = lambda f: (f["method"] == "interpolated") & (f["quantity"] == "mse")  # noqa: E731
    plain = lambda f: (f["method"] == "lbo") & (f["quantity"] == "mse")  # noqa: E731
    assert check(alpha, shift=0.009) == 0 and check(alpha, shift=0.02) == 1
    assert check(searched, factor=1 + 5e-5) == 0 and check(searched, factor=1 + 1e-3) == 1
    assert check(plain, factor=1 + 5e-7) == 0 and check(plain, factor=1 + 5e-6) == 1
    # the gallop's poses are scored in the horse's bases, at its searched α*: measured, a
    # 1e-5 move of the horse's α* (Brent's path at round-off) moves them by 5e-6
    gallop = lambda f: (f["mesh"] == "gallop") & (f["method"] == "interpolated")  # noqa: E731
    assert check(gallop, factor=1 + 5e-5) == 0 and check(gallop, factor=1 + 1e-3) == 1


def test_fitted_rows_have_the_fit_path_tolerance(golden):
    """A fitted method's row may move by its optimiser's path spread (< 50 %), an eigen
    method's eigenvalue by no more than 1e-8."""
    fitted = golden[golden["method"] == "tuned-conformal"].head(1).copy()
    plain = golden[golden["method"] == "lbo"].head(1).copy()
    for rows, column, ok, bad in ((fitted, "mse", 1.3, 1.7), (plain, "eigenvalue_k",
                                                               1 + 5e-9, 1 + 1e-7)):
        for factor, moved in ((ok, False), (bad, True)):
            now = rows.copy()
            now[column] *= factor
            assert (not regression.compare(rows, now).empty) == moved
