"""Issue 18, class 4: a fitted method fits the score its row reports, or refuses it.

For every fitted method of the registry and every (projection, measure): either the request is
refused when it is made (one line naming what the method can fit), or the fit's
``start_score`` and ``fitted_score`` are in the row's own score — ``fitted_score`` equals the
row's ``mse`` (to round-off, rtol 1e-8) and is not above ``start_score`` (the fit only accepts
steps that decrease it; tolerance 1e-12 relative). Before, ``tuned-conformal`` and
``hamiltonian`` always tuned the area-optimal area score: with ``unit-columns`` the row scored
far worse than the start, and start/fitted were in another measure than the row.
"""

from __future__ import annotations

import itertools
import warnings

import pytest
from conftest import full_tier_except

from shaperep import registry
from shaperep.errors import ShapeRepError
from shaperep.geometry.sources import load_mesh
from shaperep.harness.request import RunRequest
from shaperep.harness.run import execute
from shaperep.spectral.projection import MEASURES, PROJECTIONS

SPEC = "procedural:bumpy-sphere:3"  # 642 vertices
K = 16
# fitted methods that declare the scores they fit (a method without ``fits`` accepts any
# score, unchecked: methods merged later, e.g. ofp, are listed in the report, not here)
FITTED = [name for name in registry.names()
          if registry.get(name).fitted and registry.get(name).fits is not None]
SCORES = list(itertools.product(PROJECTIONS, MEASURES))


@pytest.fixture(scope="module")
def mesh():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_mesh(SPEC)


def small_params(name: str) -> dict:
    method = registry.get(name)
    return {key: value for key, value in method.example.items() if key != "start"}


def test_every_fitted_method_declares_what_it_fits():
    assert len(FITTED) >= 3, "the fitted methods lost their fits= declarations"
    for name in FITTED:
        fits = registry.get(name).fits
        assert fits and set(fits) <= set(SCORES), name


@pytest.mark.parametrize("name, projection, measure", full_tier_except(
    [(n, p, m) for n in FITTED for p, m in SCORES],
    keep={(n, *registry.get(n).fits[0]) for n in FITTED}))  # each method's first fit: default
def test_fitted_score_is_the_rows_score_and_never_worse_than_the_start(mesh, name,
                                                                       projection, measure):
    method = registry.get(name)
    make = lambda: RunRequest.create(SPEC, name, K, params=small_params(name),  # noqa: E731
                                     projection=projection, measure=measure)
    if (projection, measure) not in method.fits:
        with pytest.raises(ShapeRepError) as err:
            make()
        text = str(err.value)
        assert f"cannot fit projection {projection!r} with measure {measure!r}" in text
        assert "it fits --projection" in text
        return
    result = execute(make(), mesh)
    row, fit = result.rows()[0], result.basis.info["fit"]
    assert (row["projection"], row["measure"]) == (projection, measure)
    assert fit["measure"] == measure
    assert fit["fitted_score"] == pytest.approx(row["mse"], rel=1e-8)
    assert fit["fitted_score"] <= fit["start_score"] * (1 + 1e-12)


def test_the_cli_refuses_an_unfittable_score_in_one_line_before_loading(capsys):
    from shaperep.cli import main

    code = main(["mse", "no/such/mesh.obj", "--method", "tuned-conformal", "--k", "10",
                 "--projection", "unit-columns"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "cannot fit projection 'unit-columns' with measure 'area'" in err[0]
