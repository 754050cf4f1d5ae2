"""Issue 18, class 5: scores of round-off are not results.

A reconstruction whose area error is below EXACT_FLOOR (1e-20) of the shape's second moment is
``exact``: the score rows say so, the leaderboard neither ranks nor divides it, the invariance
view reports no change on it, and a collection k rule that makes k ≥ n is refused. Before, with
k = n (≈ 1e-29 errors) the leaderboard named winners and the invariance view reported a
"change" of 19.9 on a declared invariant.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from shaperep.errors import ShapeRepError
from shaperep.geometry.mesh import Mesh
from shaperep.harness.collections import EXACT, leaderboard, markdown
from shaperep.harness.invariance import invariance_rows
from shaperep.harness.request import RunRequest
from shaperep.harness.run import execute
from shaperep.spectral.projection import EXACT_FLOOR


@pytest.fixture(scope="module")
def tetrahedron() -> Mesh:
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    return Mesh(v, np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]), "tet")


def rows_at(mesh: Mesh, k: int, method: str = "lbo") -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return execute(RunRequest.create("tet", method, k), mesh).rows()[0]


def test_the_floor_is_stated_once_and_is_tiny():
    assert EXACT_FLOOR == 1e-20


def test_rows_say_exact_at_k_equal_n_only(tetrahedron):
    full, partial = rows_at(tetrahedron, 4), rows_at(tetrahedron, 3)
    assert full["exact"] and full["mse"] < 1e-20  # round-off: ≈ 5e-30
    assert not partial["exact"] and partial["mse"] == pytest.approx(13.8564, rel=1e-4)


def test_invariance_reports_no_change_on_exact_scores(tetrahedron):
    rows = invariance_rows(tetrahedron, "lbo", {"mass": "voronoi"}, 4,
                           ["scaling", "rigid", "equi-affine"])
    assert all(r["exact"] for r in rows)
    assert all(np.isnan(r["score_change"]) for r in rows)  # before: 19.9 under "rigid"
    (partial,) = invariance_rows(tetrahedron, "lbo", {"mass": "voronoi"}, 3, ["rigid"])
    assert not partial["exact"] and partial["score_change"] < 1e-8


def _scores(exact_mesh: bool) -> pd.DataFrame:
    rows = []
    for mesh, values in (("a", {"lbo": 2.0, "x": 1.0}), ("b", {"lbo": 4.0, "x": 8.0}),
                         ("c", {"lbo": 1e-29, "x": 3e-30})):
        for method, mse in values.items():
            exact = mesh == "c" and exact_mesh
            rows.append({"mesh": mesh, "method": method, "k": 4, "mse": mse, "exact": exact,
                         "n_vertices": 4, "measure": "area", "projection": "metric"})
    return pd.DataFrame(rows)


def test_leaderboard_neither_ranks_nor_divides_exact_scores():
    board, winners = leaderboard(_scores(True), "s", ["lbo", "x"], {})
    by_mesh = winners.set_index("mesh")
    assert by_mesh.loc["c", "winner"] == EXACT and np.isnan(by_mesh.loc["c", "ratio"])
    assert by_mesh.loc["c", "exact_methods"] == "lbo x"
    assert list(by_mesh.loc[["a", "b"], "winner"]) == ["x", "lbo"]
    x = board.set_index("method").loc["x"]
    assert x["n_exact"] == 1 and x["wins"] == 1 and x["mean_rank"] == pytest.approx(1.5)
    assert x["median_ratio"] == pytest.approx(np.median([0.5, 2.0]))  # c is not a ratio
    # before: the round-off on c counted as a win and a ratio of 0.3
    old_board, _ = leaderboard(_scores(False), "s", ["lbo", "x"], {})
    assert old_board.set_index("method").loc["x", "wins"] == 2


def test_leaderboard_markdown_says_exact_when_every_score_is():
    frame = _scores(True)
    frame = frame[frame["mesh"] == "c"]
    board, _ = leaderboard(frame, "s", ["lbo", "x"], {})
    text = markdown(board, {})
    assert "| x | 1 (1 exact) | exact | exact–exact | exact | 0 |" in text


def test_collection_rules_that_make_k_n_are_refused():
    with pytest.raises(ShapeRepError, match="makes k the vertex count n"):
        RunRequest.create("m", "lbo", 40, k_fraction=1.0)
    rule = RunRequest.create("m", "lbo", 40, k_fraction=0.5, k_min=10).evaluation
    assert rule.for_mesh(42).k == 21
    with pytest.raises(ShapeRepError, match="gives k = 10 for a mesh of 10 vertices"):
        rule.for_mesh(10)


def test_the_plan_refuses_a_collection_fraction_of_one():
    from shaperep.harness.plan import PlanError, WorkflowPlan

    config = {"conventions": "principled", "methods": {"lbo": {}},
              "collections": {"s": {"meshes": ["procedural:bumpy-sphere:1"],
                                    "k": {"fraction": 1.0, "min": 1, "max": 50}}}}
    with pytest.raises(PlanError, match="makes k the vertex count n"):
        WorkflowPlan(config)


def test_leaderboard_counts_and_captions_cut_clusters():
    """A score at a k that cuts an eigenvalue cluster is counted (n_cut) and captioned."""
    from shaperep.harness.collections import markdown

    scores = _scores(False).assign(cluster_cut=False)
    scores.loc[(scores["mesh"] == "a") & (scores["method"] == "x"), "cluster_cut"] = True
    board, _ = leaderboard(scores, "s", ["lbo", "x"], {})
    assert board.set_index("method")["n_cut"].to_dict() == {"lbo": 0, "x": 1}
    text = markdown(board, {})
    assert "(1 cut†)" in text and "cuts an eigenvalue cluster" in text
    clean, _ = leaderboard(_scores(False), "s", ["lbo", "x"], {})
    assert "†" not in markdown(clean, {})
