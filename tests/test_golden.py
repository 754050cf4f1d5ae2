"""Result regression against tests/golden/fast.csv (regenerate: see docs/reproduction.md).

Procedural cases always run; the horse cases run through the mesh mirror (SHAPEREP_MESH_DIR).
"""

import numpy as np
import pandas as pd
import pytest
from conftest import REPO

from shaperep import regression
from shaperep.mesh import load_mesh
from shaperep.pipeline import build_basis, scores

GOLDEN = REPO / "tests" / "golden" / "fast.csv"


@pytest.fixture(scope="module")
def actual(request) -> pd.DataFrame:
    if (REPO.parent / "shared" / "meshes").is_dir():
        request.getfixturevalue("mirror")  # sets SHAPEREP_MESH_DIR when the mirror exists
    return regression.compute_table()


def test_scores_match_golden_table(actual):
    expected = pd.read_csv(GOLDEN)
    expected = expected[expected["mesh"].isin(set(actual["mesh"]))]
    assert len(expected) == len(actual) > 0
    diff = regression.compare(expected, actual)
    assert diff.empty, "rows moved beyond rtol 1e-6:\n" + regression.format_diff(diff)


def test_every_golden_value_is_finite(actual):
    assert actual[regression.VALUE_COLUMNS].notna().all().all()
    assert (actual["score"] > 0).all()


def test_comparison_detects_a_perturbed_input():
    """Moving one vertex by 1e-3 of the bbox diagonal must move some rows beyond tolerance."""
    mesh = load_mesh("procedural:bumpy-sphere:3")
    expected = pd.read_csv(GOLDEN)
    expected = expected[(expected["mesh"] == "procedural:bumpy-sphere:3")
                        & (expected["method"] == "interpolated")]
    ks = sorted(int(k) for k in expected["k"].unique())
    vertices = mesh.vertices.copy()
    vertices[17] += 1e-3 * mesh.bbox_diagonal()
    perturbed = mesh.with_vertices(vertices)
    basis = build_basis(perturbed, "interpolated", 31, {"alpha": 0.4})
    rows = [{"mesh": "procedural:bumpy-sphere:3", "method": "interpolated",
             "params": '{"alpha": 0.4}', "k": k, "projection": p, "measure": m, "score": v,
             "eigenvalue_k": basis.eigenvalues[k - 1]}
            for p in ("metric", "area-optimal") for m in ("area", "frobenius")
            for k, v in scores(perturbed, basis, ks, p, m).items()]
    diff = regression.compare(expected, pd.DataFrame(rows))
    assert len(diff) >= len(rows) // 2
    assert "score_rel_change" in regression.format_diff(diff)


def test_golden_k_ends_a_degenerate_cluster():
    """k is moved below a cluster of equal eigenvalues, never inside it."""
    lam = np.array([0.0, 1.0, 1.0, 1.0, 2.0, 3.0, 3.0, 4.0])
    assert regression.gap_below(lam, 3) == 1
    assert regression.gap_below(lam, 4) == 4
    assert regression.gap_below(lam, 6) == 5
