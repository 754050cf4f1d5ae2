"""The run request (validated once, conventions resolved once), its execution (each basis
solved once), score rows, and threads that reach BLAS."""

from __future__ import annotations

import json
from dataclasses import fields, replace

import numpy as np
import pytest
from threadpoolctl import threadpool_info

from shaperep.errors import ShapeRepError
from shaperep.harness import request as request_module
from shaperep.harness import run as run_module
from shaperep.harness.jobs import alpha_search_job
from shaperep.harness.request import Execution, RunRequest
from shaperep.harness.rows import SCORE_COLUMNS, ordered_columns
from shaperep.spectral import eigen
from shaperep.spectral.basis import Eigenbasis

SPEC = "procedural:bumpy-sphere:3"


def test_paper_conventions_are_resolved_into_the_request():
    gl = RunRequest.create(SPEC, "graph-laplacian", 10, conventions="paper")
    assert gl.method.params == {"variant": "random-walk"}
    assert gl.evaluation.projection == "unit-columns"
    assert gl.evaluation.measure == "frobenius" and gl.mesh.close_holes
    lbo = RunRequest.create(SPEC, "lbo", 10, conventions="paper")
    assert lbo.evaluation.projection == "metric" and lbo.labels.conventions == "paper"
    explicit = RunRequest.create(SPEC, "graph-laplacian", 10, conventions="paper",
                                 projection="metric", params={"variant": "symmetric"},
                                 close_holes=False)
    assert explicit.evaluation.projection == "metric"
    assert explicit.method.params == {"variant": "symmetric"}
    assert not explicit.mesh.close_holes


@pytest.mark.parametrize(("kwargs", "fragment"), [
    ({"method": "lbo", "alpha": 0.3}, "method 'lbo' has no α parameter"),
    ({"method": "interpolated", "alpha": "auto", "params": {"alpha": 0.2}},
     "α given twice: params alpha=0.2 and alpha auto"),
    ({"method": "interpolated", "alpha": 1.2}, "alpha = 1.2 is outside [0.0, 1.0]"),
    ({"method": "lbo", "solver": "fastest"}, "unknown eigen solver 'fastest'"),
    ({"method": "lbo", "projection": "oblique"}, "unknown projection 'oblique'"),
    ({"method": "lbo", "measure": "l1"}, "unknown measure 'l1'"),
    ({"method": "lbo", "threads": 0}, "threads must be a positive integer"),
    ({"method": "lbo", "k": 0}, "k must be a positive integer"),
    ({"method": "lbo", "params": {"mass": "heavy"}}, "mass must be one of"),
    ({"method": "no-such", "params": {}}, "unknown method 'no-such'"),
])
def test_bad_requests_are_refused_with_the_option_named(kwargs, fragment):
    kwargs = {"k": 10, **kwargs}
    with pytest.raises(ShapeRepError) as info:
        RunRequest.create(SPEC, kwargs.pop("method"), kwargs.pop("k"), **kwargs)
    assert fragment in str(info.value)


def test_alpha_as_a_parameter_is_the_alpha():
    a = RunRequest.create(SPEC, "interpolated", 10, params={"alpha": "0.3"})
    b = RunRequest.create(SPEC, "interpolated", 10, alpha=0.3)
    assert a == b and a.method.alpha == 0.3 and "alpha" not in a.method.params


def test_request_round_trips_through_json():
    request = RunRequest.create(SPEC, "interpolated", 10, alpha="auto", conventions="paper")
    again = RunRequest.from_dict(json.loads(json.dumps(request.to_dict())))
    assert again == request


def test_every_field_of_every_piece_has_one_flat_key():
    pieces = {f.name: f.type for f in fields(RunRequest)}
    assert set(pieces) == set(request_module._PIECES)
    expected = {(piece, f.name) for piece, cls in request_module._PIECES.items()
                for f in fields(cls)}
    assert set(request_module._FLAT.values()) == expected
    assert len(request_module._FLAT) == len(expected)


def test_from_dict_trusts_the_plan_and_does_not_revalidate(monkeypatch):
    """Issue 20: the workflow's to_dict → from_dict round trip is a trusted rebuild of what
    the plan already checked: no registry look-up, no convention or value checks."""
    data = RunRequest.create(SPEC, "interpolated", 10, alpha=0.3).to_dict()

    def refuse(*args, **kwargs):
        raise AssertionError("from_dict re-validated")

    for name in ("create",):
        for cls in request_module._PIECES.values():
            if hasattr(cls, name):
                monkeypatch.setattr(cls, name, classmethod(refuse))
    monkeypatch.setattr(request_module.registry, "get", refuse)
    monkeypatch.setattr(request_module, "get_conventions", refuse)
    again = RunRequest.from_dict({**data, "threads": 2})  # a rule's script sets threads
    assert again.execution.threads == 2 and again.method.alpha == 0.3
    with pytest.raises(KeyError, match="not fields of a run request: thread"):
        RunRequest.from_dict({**data, "thread": 2})


@pytest.mark.parametrize(("kwargs", "field", "cli", "api", "config"), [
    ({"k": 0}, "k", "--k must be a positive integer, got 0",
     "k= must be a positive integer", "meshes.horse.k must be a positive integer"),
    ({"method": "interpolated", "alpha": "auto", "params": {"alpha": 0.2}}, "alpha",
     "α given twice: --param alpha=0.2 and --alpha auto; give one",
     "α given twice: params= alpha=0.2 and alpha= auto",
     "α given twice: methods.interpolated.params alpha=0.2 and meshes.horse.alpha."),
    ({"threads": 0}, "threads", "--threads must be a positive integer", "threads= must be",
     "threads must be"),
    ({"k_policy": "grow"}, "k_policy", "--k-policy must be one of keep, extend, shrink",
     "k_policy= must be one of", "k_policy must be one of"),
])
def test_option_errors_carry_the_field_and_each_face_words_them(kwargs, field, cli, api,
                                                                config):
    """The request raises OptionError (field + problem); the CLI, the API and the workflow
    plan each name the option their own way (no map of the faces' spellings in the
    request)."""
    import pickle

    from shaperep.api import SPELLING as API
    from shaperep.cli import SPELLING as CLI
    from shaperep.errors import OptionError

    kwargs = {"method": "lbo", "k": 10, **kwargs}
    with pytest.raises(OptionError) as info:
        RunRequest.create(SPEC, kwargs.pop("method"), kwargs.pop("k"), **kwargs)
    error = info.value
    assert error.field == field and isinstance(error, ValueError)
    assert cli in error.worded(CLI) and api in str(error.spelled(API))
    assert error.spelled(API).field == field
    again = pickle.loads(pickle.dumps(error))
    assert str(again) == str(error) and again.field == field
    method = "interpolated" if field == "alpha" else "lbo"
    plan_words = {"k": "meshes.horse.k", "params": f"methods.{method}.params",
                  "alpha": f"meshes.horse.alpha.{method} / methods.{method}.alpha",
                  "k_policy": "k_policy"}
    assert config in error.worded(plan_words)


class CountingSolve:
    def __init__(self):
        self.calls = 0

    def __call__(self, *args, **kwargs):
        self.calls += 1
        return eigen.solve_eigenbasis(*args, **kwargs)


def test_alpha_search_basis_is_never_solved_twice(monkeypatch, sphere3):
    counting = CountingSolve()
    monkeypatch.setattr(run_module, "solve_eigenbasis", counting)
    request = RunRequest.create(SPEC, "interpolated", 20, alpha="auto")
    result = run_module.execute(request, sphere3)
    assert counting.calls == result.search.n_solves
    assert result.basis.k == 20 and result.alpha == result.search.alpha
    assert result.mse == pytest.approx(result.search.mse, rel=1e-12)
    assert result.basis.info["alpha_solves"] == counting.calls


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
def test_alpha_search_job_writes_the_searched_basis(monkeypatch, sphere3, tmp_path):
    counting = CountingSolve()
    monkeypatch.setattr(run_module, "solve_eigenbasis", counting)
    sphere3.save(tmp_path / "mesh.npz")
    request = RunRequest.create(SPEC, "interpolated", 20, alpha="auto", mesh_label="sphere")
    alpha = alpha_search_job(request.to_dict(), tmp_path / "mesh.npz", tmp_path / "s.csv",
                             tmp_path / "a.json", tmp_path / "b.npz")
    star = json.loads((tmp_path / "a.json").read_text())
    assert star["alpha"] == alpha and star["n_evaluations"] == counting.calls
    basis = Eigenbasis.load(tmp_path / "b.npz")
    assert basis.info["params"]["alpha"] == alpha and basis.k == 20


def test_rows_have_the_documented_columns_and_provenance(sphere3):
    request = RunRequest.create(SPEC, "lbo", 20)
    rows = run_module.execute(request, sphere3).rows([10, 20], ["area-optimal"], ["frobenius"])
    assert len(rows) == 2 * 2 * 2
    columns = ordered_columns([*SCORE_COLUMNS, "p_mass"])  # lbo's one parameter
    assert all(list(r) == columns for r in rows)
    assert {r["p_mass"] for r in rows} == {"voronoi"} and {r["status"] for r in rows} == {"ok"}
    assert {r["k"] for r in rows} == {10, 20}
    assert rows[0]["projection"] == "metric" and rows[0]["measure"] == "area"
    assert all(r["eigenvalue_k"] > 0 and r["n_params"] == 0 for r in rows)


def test_k_above_the_vertex_count_fails_with_one_line(sphere2):
    request = RunRequest.create(SPEC, "lbo", 500)
    with pytest.raises(ShapeRepError, match="k = 500 is larger than the mesh's 162 vertices"):
        run_module.execute(request, sphere2)


@pytest.mark.parametrize("threads", [1, 2])
def test_threads_reach_blas_during_the_solve(monkeypatch, sphere3, threads):
    seen = []

    def spy(stiffness, mass, k, threads_given, cache):
        seen.append({i["internal_api"]: i["num_threads"] for i in threadpool_info()})
        return eigen.SOLVERS["arpack"](stiffness, mass, k, threads_given, cache)

    monkeypatch.setitem(eigen.SOLVERS, "spy", spy)
    request = RunRequest.create(SPEC, "lbo", 10, solver="arpack", threads=threads)
    request = replace(request, execution=Execution("spy", threads))
    run_module.execute(request, sphere3)
    assert seen and all(n == threads for n in seen[0].values()), seen
    assert np.isfinite(run_module.execute(request, sphere3).mse)


@pytest.mark.parametrize(("method", "alpha"), [("lbo", None), ("interpolated", "auto")])
def test_execution_reads_the_request_once_per_stage(sphere2, method, alpha):
    """Issue 20: execution used to return to the request module at every step (for_mesh,
    params_at per α sample, ...). Now execute() reads each piece once: the evaluation on this
    mesh, the method's parameters, whether α is searched — then only plain values."""
    import sys

    request = RunRequest.create(SPEC, method, 10, alpha=alpha)
    entered = []

    def profile(frame, event, arg):
        if event == "call" and frame.f_code.co_filename == request_module.__file__ and \
                frame.f_back.f_code.co_filename != request_module.__file__:
            entered.append(frame.f_code.co_name)

    sys.setprofile(profile)
    try:
        run_module.execute(request, sphere2)
    finally:
        sys.setprofile(None)
    assert sorted(entered) == ["for_mesh", "params_at", "searches_alpha"], entered
