"""Tidy score rows (one ``p_<name>`` column per parameter, ``status`` and ``reason``), a method
that declines a mesh (``Method.skip``: rows with status "skipped", never an exception in a
job) and Markdown tables whose cells are escaped."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from shaperep import registry
from shaperep.cli import main
from shaperep.errors import MethodError
from shaperep.harness import jobs
from shaperep.harness.collections import markdown
from shaperep.harness.request import RunRequest
from shaperep.harness.rows import SCORE_COLUMNS, ordered_columns
from shaperep.harness.run import declined, execute
from shaperep.io import markdown_cell, markdown_table
from shaperep.method import Method
from shaperep.spectral.basis import Eigenbasis

SPEC = "procedural:bumpy-sphere:2"  # 162 vertices
PICKY = '''
from shaperep.plugin import Method, Parameter, cotan_stiffness, mass_matrix


def operator(mesh, floor):
    return cotan_stiffness(mesh), mass_matrix(mesh)


def skip(mesh, floor):
    if mesh.n_vertices < floor:
        return f"needs at least {floor} vertices, this mesh has {mesh.n_vertices}"
    return None


METHOD = Method(name="picky", description="the LBO, declining small meshes",
                operator=operator, skip=skip,
                parameters=(Parameter("floor", 500, "fewest vertices handled", 1, 10**6),))
'''


@pytest.fixture
def picky(tmp_path, monkeypatch):
    (tmp_path / "picky.py").write_text(PICKY)
    monkeypatch.setenv("SHAPEREP_METHOD_PATH", str(tmp_path))
    registry.clear_cache()
    yield "picky"
    registry.clear_cache()


def test_score_rows_have_one_column_per_parameter_and_no_json(sphere2):
    row = execute(RunRequest.create(SPEC, "interpolated", 10, alpha=0.4), sphere2).rows()[0]
    assert "params" not in row and "p_alpha" not in row and row["alpha"] == 0.4
    method = registry.get("interpolated")
    assert {f"p_{p.name}" for p in method.parameters if p.name != "alpha"} == {
        c for c in row if c.startswith("p_")}
    assert row["p_eps"] == method.parameter("eps").default
    assert row["status"] == "ok" and row["reason"] == ""
    assert list(row) == ordered_columns(row)


def test_column_order_is_keys_measures_status_parameters_provenance():
    columns = ordered_columns(["platform", "p_z", "extra", *SCORE_COLUMNS[::-1], "p_a"])
    assert columns[:12] == ["mesh", "n_vertices", "method", "alpha", "k", "projection",
                            "measure", "mse", "eigenvalue_k", "exact", "status", "reason"]
    assert columns[12:14] == ["p_a", "p_z"] and columns[14] == "cluster_cut"
    assert columns[-1] == "extra" and columns[-2] == "platform"


def test_a_declined_mesh_gives_skipped_rows_with_the_reason(picky, sphere2, sphere3):
    small = execute(RunRequest.create(SPEC, picky, 10), sphere2)
    reason = "needs at least 500 vertices, this mesh has 162"
    assert small.status == "skipped" and small.reason == reason and math.isnan(small.mse)
    rows = small.rows(ks=[5, 10], measures=["frobenius"])
    assert len(rows) == 4 and {r["status"] for r in rows} == {"skipped"}
    assert {r["reason"] for r in rows} == {reason} and all(math.isnan(r["mse"]) for r in rows)
    assert rows[0]["p_floor"] == 500
    big = execute(RunRequest.create("procedural:bumpy-sphere:3", picky, 10), sphere3)
    assert big.status == "ok" and big.reason is None and 0 < big.mse < math.inf
    # the parameter reaches skip(): with a lower floor the small mesh is handled
    assert execute(RunRequest.create(SPEC, picky, 10, params={"floor": 100}),
                   sphere2).status == "ok"


def test_declining_jobs_write_their_outputs(picky, sphere2, tmp_path):
    """The workflow's jobs: the basis job writes a (declined) basis file, the score job its
    rows with status "skipped"; the α search of a declined mesh writes no samples."""
    mesh_path = tmp_path / "mesh.npz"
    sphere2.save(mesh_path)
    request = RunRequest.create(SPEC, picky, 10).to_dict()
    jobs.basis_job(request, mesh_path, tmp_path / "basis.npz")
    basis = Eigenbasis.load(tmp_path / "basis.npz")
    assert basis.k == 0 and declined(basis).startswith("needs at least 500 vertices")
    frame = jobs.score_job(request, mesh_path, tmp_path / "basis.npz", [5], ["metric"],
                           ["area"], tmp_path / "scores.csv")
    table = pd.read_csv(tmp_path / "scores.csv")
    assert len(frame) == len(table) == 2 and set(table["status"]) == {"skipped"}
    assert table["mse"].isna().all() and "params" not in table


def test_cli_reports_a_declined_mesh_as_a_row(picky, capsys):
    assert main(["mse", SPEC, "--method", picky, "--k", "10", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["status"] == "skipped" and row["mse"] is None and "162" in row["reason"]
    assert main(["basis", SPEC, "--method", picky, "--k", "10", "--out", "unused.npz"]) == 2
    assert "declines this mesh" in capsys.readouterr().err


@pytest.mark.parametrize("bad", [0, "", "two\nlines"])
def test_a_skip_hook_must_return_none_or_one_line(bad, sphere2):
    method = Method(name="odd", description="bad skip", operator=lambda mesh: None,
                    skip=lambda mesh: bad)
    with pytest.raises(MethodError, match="skip"):
        method.skip_reason(sphere2)


def test_markdown_cells_are_escaped():
    assert markdown_cell("a|b") == "a\\|b"
    assert markdown_cell("x_1 *bold*\nnext") == "x\\_1 \\*bold\\* next"
    table = markdown_table(["method", "n"], [["lab | metric", 3]])
    body = table.splitlines()[2]
    assert body == "| lab \\| metric | 3 |"
    assert body.replace("\\|", "").count("|") == 3  # two cells


def test_leaderboard_markdown_keeps_a_label_with_a_bar_in_one_cell():
    board = pd.DataFrame([{"method": "m", "n_meshes": 3, "median_ratio": 0.5,
                           "q25_ratio": 0.4, "q75_ratio": 0.6, "mean_rank": 1.0, "wins": 2}])
    line = markdown(board, {"m": "a|b"}).splitlines()[2]
    assert line.startswith("| a\\|b | 3 | 0.500 |")
    assert line.replace("\\|", "").count("|") == 7


def test_every_table_column_is_documented_in_docs_tables():
    from conftest import REPO

    from shaperep.harness import collections, invariance, tables
    from shaperep.harness.jobs import SAMPLE_COLUMNS
    from shaperep.harness.regression import KEY_COLUMNS, VALUE_COLUMNS

    page = (REPO / "docs" / "tables.md").read_text()
    columns = {*SCORE_COLUMNS, "p_<name>", *SAMPLE_COLUMNS, *tables.COMPARISON_COLUMNS,
               *tables.SENSITIVITY_COLUMNS, *collections.BOARD_COLUMNS,
               *collections.WINNER_COLUMNS, *KEY_COLUMNS, *VALUE_COLUMNS,
               *(c for c in invariance.COLUMNS if c != "params")}
    missing = sorted(c for c in columns if f"`{c}" not in page and f" {c}," not in page
                     and f" {c}`" not in page)
    assert not missing, f"columns not in docs/tables.md: {missing}"


def test_the_skip_hook_is_asked_once_per_run(sphere2, monkeypatch):
    from shaperep.plugin import cotan_stiffness, mass_matrix

    calls = []
    counted = Method(name="counted", description="the LBO, counting skip calls",
                     operator=lambda mesh: (cotan_stiffness(mesh), mass_matrix(mesh)),
                     skip=lambda mesh: calls.append(mesh.n_vertices))
    known = registry.get
    monkeypatch.setattr(registry, "get", lambda n: counted if n == "counted" else known(n))
    result = execute(RunRequest.create(SPEC, "counted", 10), sphere2)
    assert result.status == "ok" and calls == [162]


def test_a_leaderboard_with_a_declined_mesh_names_it_and_the_reason():
    from shaperep.errors import ShapeRepError
    from shaperep.harness.collections import leaderboard

    rows = [{"mesh": mesh, "method": method, "k": 10, "n_vertices": 42, "measure": "area",
             "projection": "metric", "mse": math.nan if skipped else 1.0,
             "status": "skipped" if skipped else "ok", "reason": "too small" if skipped else ""}
            for mesh in ("a", "b") for method in ("lbo", "picky")
            for skipped in [mesh == "b" and method == "picky"]]
    with pytest.raises(ShapeRepError, match=r"no score for \['picky'\].*picky declined b "
                                            r"\(too small\)"):
        leaderboard(pd.DataFrame(rows), "c1", ["lbo", "picky"], {})


def test_view_jobs_keep_parameter_columns_and_write_nothing_for_a_declined_mesh(
        picky, sphere2, tmp_path):
    from shaperep.harness import view_jobs

    mesh_path = tmp_path / "mesh.npz"
    sphere2.save(mesh_path)
    for floor, name in ((100, "ok"), (500, "declined")):
        request = RunRequest.create(SPEC, picky, 20, params={"floor": floor}).to_dict()
        basis = tmp_path / f"{name}.npz"
        jobs.basis_job(request, mesh_path, basis)
        rd = view_jobs.rate_distortion_job(request, mesh_path, basis, [10], [8], ["area"], 4,
                                       tmp_path / f"rd_{name}.csv")
        inv = view_jobs.invariance_job(request, mesh_path, basis, 10, None,
                                   tmp_path / f"inv_{name}.csv")
        if name == "ok":
            assert len(rd) == 2 and {row["p_floor"] for row in rd} == {100}
            assert all(row["mse"] > 0 for row in rd)
            assert len(inv) == 3 and {row["p_floor"] for row in inv} == {100}
            assert not any("params" in row for row in inv)
        else:
            assert rd == [] and inv == []
            assert pd.read_csv(tmp_path / "rd_declined.csv").empty
