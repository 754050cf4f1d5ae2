"""The two APIs: ``import shaperep`` (the user's: load, run, build, score, search, the types)
and ``shaperep.plugin`` (the metric author's), their signatures, their light import, the
conventions a basis carries into ``score``, and the argument checks at the boundary."""

from __future__ import annotations

import inspect
import json
import subprocess
import sys

import numpy as np
import pytest

import shaperep
from shaperep import api, plugin
from shaperep.errors import ShapeRepError
from shaperep.harness.request import RunRequest
from shaperep.harness.run import execute

SPEC = "procedural:bumpy-sphere:2"  # 162 vertices: the dense solver, fast and deterministic
USER_API = {"load_mesh", "run", "build_basis", "score", "search_alpha", "Mesh", "Eigenbasis",
            "RunResult", "AlphaSearchResult", "ShapeRepError", "__version__"}


@pytest.fixture(scope="module")
def ball():
    return shaperep.load_mesh(SPEC)


def test_all_is_the_user_api_and_every_name_resolves():
    assert set(shaperep.__all__) == USER_API
    for name in shaperep.__all__:
        assert getattr(shaperep, name) is not None
    from shaperep.geometry.mesh import Mesh
    from shaperep.spectral.basis import Eigenbasis

    assert shaperep.Mesh is Mesh and shaperep.Eigenbasis is Eigenbasis
    assert shaperep.Method is plugin.Method  # the old plug-in import still works


@pytest.mark.parametrize("name", ["load_mesh", "run", "build_basis", "score", "search_alpha"])
def test_the_exported_functions_have_the_api_signatures(name):
    """The wrappers in shaperep/__init__.py are what editors show: same parameters, defaults
    and annotations as the implementation, and a numpy-style docstring."""
    wrapper, impl = getattr(shaperep, name), getattr(api, name)
    assert inspect.signature(wrapper) == inspect.signature(impl)
    assert "Returns\n    -------" in wrapper.__doc__


def test_plugin_blocks_have_the_signatures_of_the_geometry_functions():
    from shaperep.geometry import curvature, operators

    blocks = [name for name in plugin.__all__ if inspect.isfunction(getattr(plugin, name))
              and getattr(plugin, name).__module__ == "shaperep.plugin"]
    assert len(blocks) == 10
    for name in blocks:
        original = getattr(operators, name, None) or getattr(curvature, name)
        ours, theirs = inspect.signature(getattr(plugin, name)), inspect.signature(original)
        assert [(p.name, p.default) for p in ours.parameters.values()] == [
            (p.name, p.default) for p in theirs.parameters.values()], name


def test_importing_the_apis_loads_no_numerical_library():
    code = ("import sys, shaperep, shaperep.plugin; "
            "print(sorted(m for m in ('numpy', 'scipy', 'igl', 'pandas', 'shaperep.api') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert json.loads(out.replace("'", '"')) == []


def test_run_returns_the_score_the_basis_and_the_rows(ball):
    result = shaperep.run(ball, "lbo", k=30)
    assert isinstance(result, shaperep.RunResult) and result.search is None
    assert result.status == "ok" and result.reason is None
    assert result.basis.eigenvectors.shape == (162, 30)
    row = result.rows()[0]
    assert row["mse"] == result.mse == shaperep.score(ball, result.basis)
    assert row["k"] == 30 and row["p_mass"] == "voronoi"
    # a spec gives the same as the loaded mesh (same preparation)
    assert shaperep.run(SPEC, "lbo", k=30).mse == pytest.approx(result.mse, rel=1e-12)


def test_run_with_auto_alpha_carries_the_search(ball):
    result = shaperep.run(ball, "interpolated", k=30, alpha="auto")
    assert isinstance(result.search, shaperep.AlphaSearchResult)
    assert result.mse == pytest.approx(result.search.mse, rel=1e-12)
    assert result.rows()[0]["alpha"] == result.search.alpha
    assert shaperep.search_alpha(ball, "interpolated", 30).alpha == result.search.alpha


def test_score_honours_the_conventions_the_basis_was_built_with(ball):
    """Issue 20: the graph Laplacian under `paper` scored 0.0503 through the API (metric,
    area) against 1.3304 from `shaperep mse --conventions paper` (unit columns, Frobenius) on
    the horse. Now both faces agree; here on the small sphere, at a k = 33 that ends an
    eigenvalue cluster (so the numbers do not depend on round-off): 0.5385 against 0.0204."""
    basis = shaperep.build_basis(ball, "graph-laplacian", 33, conventions="paper")
    assert basis.info["projection"] == "unit-columns" and basis.info["measure"] == "frobenius"
    request = RunRequest.create(SPEC, "graph-laplacian", 33, conventions="paper")
    assert shaperep.score(ball, basis) == pytest.approx(execute(request, ball).mse, rel=1e-12)
    assert shaperep.score(ball, basis) == pytest.approx(0.5385, abs=5e-5)
    assert shaperep.score(ball, basis, projection="metric", measure="area") == pytest.approx(
        0.0204, abs=5e-5)
    cli = subprocess.run([sys.executable, "-m", "shaperep", "mse", SPEC, "--method",
                          "graph-laplacian", "--k", "33", "--conventions", "paper", "--json"],
                         capture_output=True, text=True, check=True)
    assert json.loads(cli.stdout)["mse"] == pytest.approx(shaperep.score(ball, basis),
                                                          rel=1e-9)


def test_numpy_integers_are_integers(ball):
    a = shaperep.run(ball, "lbo", k=np.int64(20), threads=np.int32(1))
    b = shaperep.run(ball, "lbo", k=20, threads=1)
    k = a.request.evaluation.k
    assert a.mse == b.mse and k == 20 and type(k) is int
    basis = shaperep.build_basis(ball, "lbo", np.uint16(20))
    assert shaperep.score(ball, basis, k=np.int64(10)) == shaperep.score(ball, basis, k=10)


@pytest.mark.parametrize(("call", "error", "fragment"), [
    (lambda m, b: shaperep.run([[0, 0, 0]], "lbo", 10), TypeError, "mesh must be a Mesh"),
    (lambda m, b: shaperep.build_basis(m, "lbo", 5.0), TypeError,
     "k must be an integer, got float 5.0"),
    (lambda m, b: shaperep.run(m, "lbo", True), TypeError, "k must be an integer"),
    (lambda m, b: shaperep.run(m, "lbo", 0), ValueError, "k must be an integer ≥ 1, got 0"),
    (lambda m, b: shaperep.run(m, "interpolated", 10, params="eps=0.1"), TypeError,
     "params must be a mapping"),
    (lambda m, b: shaperep.run(m, "interpolated", 10, params={1: 0.1}), TypeError,
     "params keys must be parameter names"),
    (lambda m, b: shaperep.run(m, "interpolated", 10, alpha="half"), TypeError,
     "alpha must be a number in [0, 1] or 'auto'"),
    # the request's OptionError, worded in this API's spelling (the CLI says --param/--alpha)
    (lambda m, b: shaperep.run(m, "interpolated", 10, alpha="auto", params={"alpha": 0.2}),
     ValueError, "α given twice: params= alpha=0.2 and alpha= auto; give one"),
    (lambda m, b: shaperep.run(m, "lbo", 10, k_policy="grow"), ValueError,
     "k_policy= must be one of keep, extend, shrink"),
    (lambda m, b: shaperep.run(m, 3, 10), TypeError, "method must be a string"),
    (lambda m, b: shaperep.run(m, "lbo", 10, threads=1.5), TypeError,
     "threads must be an integer"),
    (lambda m, b: shaperep.run(m, "lbo", 10, close_holes=True), ValueError,
     "close_holes prepares a mesh that is loaded from a spec"),
    (lambda m, b: shaperep.score(m, b, k=5.0), TypeError, "k must be an integer"),
    (lambda m, b: shaperep.score(m, b, k=31), ValueError, "k must be an integer in [1, 30]"),
    (lambda m, b: shaperep.score(m, "basis.npz"), TypeError, "basis must be a Eigenbasis"),
    (lambda m, b: shaperep.score(shaperep.load_mesh("procedural:barbell:1"), b), ValueError,
     "basis has 162 rows but mesh has"),
    (lambda m, b: shaperep.load_mesh(42), TypeError, "spec must be a string"),
])
def test_bad_arguments_name_the_argument(call, error, fragment, ball):
    basis = shaperep.build_basis(ball, "lbo", 30)
    with pytest.raises(error) as info:
        call(ball, basis)
    assert fragment in str(info.value)
    assert isinstance(info.value, ShapeRepError)  # every user error is a ShapeRepError too


def test_build_basis_of_a_declined_mesh_says_why(ball, tmp_path, monkeypatch):
    from shaperep import registry

    (tmp_path / "coarse.py").write_text(
        "from shaperep.plugin import Method, cotan_stiffness, mass_matrix\n"
        "METHOD = Method(name='coarse-only', description='declines every mesh',\n"
        "                operator=lambda m: (cotan_stiffness(m), mass_matrix(m)),\n"
        "                skip=lambda m: 'declines every mesh')\n")
    monkeypatch.setenv("SHAPEREP_METHOD_PATH", str(tmp_path))
    registry.clear_cache()
    try:
        assert shaperep.run(ball, "coarse-only", 10).status == "skipped"
        with pytest.raises(ShapeRepError, match="declines this mesh: declines every mesh"):
            shaperep.build_basis(ball, "coarse-only", 10)
    finally:
        registry.clear_cache()
