"""The invariance view against what the methods declare."""

from __future__ import annotations

import pytest
from shapes import folded_pair

from shaperep import registry
from shaperep.harness.invariance import TRANSFORMS, declares, invariance_rows, transformed

KINDS = ("scaling", "rigid", "equi-affine")


class _Rows(dict):
    """(method, transform) → invariance row, computed per method on first use (a test process
    computes only the methods it runs)."""

    def __init__(self, mesh):
        super().__init__()
        self.mesh = mesh

    def __missing__(self, key):
        name = key[0]
        method = registry.get(name)
        for row in invariance_rows(self.mesh, name, method.resolve(method.example), 20, KINDS):
            self[(name, row["transform"])] = row
        return self[key]


@pytest.fixture(scope="module")
def rows(sphere3):
    return _Rows(sphere3)


@pytest.mark.parametrize("name", registry.names())
def test_every_method_is_rigid_motion_invariant(rows, name):
    row = rows[(name, "rigid")]
    assert row["declared"]
    if not registry.get(name).fitted:
        assert row["spectrum_change"] < 1e-8 and row["score_change"] < 1e-6
        return
    # A fitted basis is refitted on the moved mesh. Its cost is invariant, but the score at k
    # is not smooth where λ_k and λ_{k+1} cross, and on this sphere (near-multiplets at
    # k = 20) the optimiser's path depends on round-off: measured score changes 1e-12
    # (fragments, tuned-conformal) and 0.085 (hamiltonian). The view reports it as is.
    assert row["score_change"] < 0.15


@pytest.mark.parametrize("name", registry.names())
def test_declared_scale_invariance_shows_and_undeclared_does_not(rows, name):
    """Declared: λ unchanged to 1e-8. Not declared: the spectrum moves by far more (every
    other operator here scales its eigenvalues by a power of the scale, |2.5^-2 − 1| = 0.84
    for the LBO). The dimensionless error never moves: every basis spans the same space
    at every scale."""
    row = rows[(name, "scaling")]
    if row["declared"]:
        assert row["spectrum_change"] < 1e-8
    else:
        assert row["spectrum_change"] > 1e-3
    assert row["score_change"] < 1e-8


def test_declares_reads_the_parameters():
    interp = registry.get("interpolated")
    assert declares(interp, "scaling", {"alpha": 1.0}) and not declares(interp, "scaling",
                                                                          {"alpha": 0.5})


def test_isometry_needs_a_pose_with_the_same_connectivity(sphere3, sphere2):
    with pytest.raises(ValueError, match="same connectivity"):
        transformed(sphere3, "isometry", sphere2)
    with pytest.raises(ValueError, match="unknown transformation"):
        transformed(sphere3, "shear")
    assert set(TRANSFORMS) == {"scaling", "rigid", "equi-affine", "isometry"}


def test_intrinsic_methods_do_not_see_an_exact_isometry():
    """The spectrum (and the basis) of an intrinsic method is unchanged; the error is not —
    the signal, the coordinates, is another shape."""
    sheet, folded = folded_pair()
    for name in registry.names():
        method = registry.get(name)
        params = method.resolve(method.example)
        (row,) = invariance_rows(sheet, name, params, 20, ["isometry"], folded)
        if row["declared"]:
            assert row["spectrum_change"] < 1e-9, name


def test_figure_with_a_transformation_only_one_mesh_has(tmp_path):
    """The horse has an isometry row (a gallop pose), the others not: blank cells, no error
    (the paper run's invariance figure failed on this)."""
    import pandas as pd

    from shaperep.harness.figures.charts import invariance_figure

    rows = [{"mesh": mesh, "method": method, "transform": kind, "k": 20,
             "spectrum_change": 1e-3, "score_change": 1e-3, "declared": kind == "rigid"}
            for mesh, kinds in (("horse", ("rigid", "isometry")), ("centaur", ("rigid",)))
            for method in ("lbo", "interpolated") for kind in kinds]
    caption = invariance_figure(pd.DataFrame(rows), tmp_path / "i.png", tmp_path / "i.pdf",
                                tmp_path / "i.txt", {})
    assert (tmp_path / "i.png").stat().st_size > 1000 and "Invariance" in caption
