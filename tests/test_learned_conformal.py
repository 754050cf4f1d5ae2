"""learned-conformal: the frozen model (shaperep/data/learned_conformal.json), its features'
invariances, and the global-α metric inside the model."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pandas as pd
import pytest
from conftest import REPO

from shaperep import registry
from shaperep.geometry.curvature import gaussian_curvature, regularised_abs
from shaperep.geometry.features import FEATURES, raw_features

FROZEN = json.loads((REPO / "shaperep" / "data" / "learned_conformal.json").read_text())
# stage 1's weights (one round), which the frozen model (stage 2) continued
STAGE1 = json.loads((REPO / "shaperep" / "data" / "learned_conformal_stage1.json").read_text())


def test_frozen_model_is_small_and_states_its_split_and_cost():
    assert FROZEN["features"] == list(FEATURES)
    assert len(FROZEN["weights"]) == len(FROZEN["scales"]) == FROZEN["n_params"] == 6
    assert all(abs(w) <= 1.5 for w in FROZEN["weights"])  # the training bounds
    train, test = FROZEN["training"]["train"], FROZEN["training"]["test"]
    assert len(train) == 17 and len(test) == 18 and not set(train) & set(test)
    assert FROZEN["training"]["cpu_seconds"] > 0 and FROZEN["training"]["exact_solves"] > 0
    # training only accepts decreases: the learned value is at most the global α's
    assert FROZEN["training"]["learned_value"] <= FROZEN["training"]["global_alpha_value"]


def test_features_are_centred_and_invariant_to_scale_and_rigid_motion(sphere3):
    f = raw_features(sphere3)
    assert f.shape == (sphere3.n_vertices, 6)
    rng = np.random.default_rng(2)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    for beta in (1e-3, 7.0):
        moved = sphere3.with_vertices(beta * sphere3.vertices @ q.T + 3.0)
        np.testing.assert_allclose(raw_features(moved), f, atol=1e-8)


def test_the_global_alpha_metric_is_inside_the_model(sphere3):
    """u = (α/2) · centred log(|K| + ε) is the interpolated metric at α up to a constant
    factor of the mass (which leaves every basis and projection unchanged)."""
    alpha = 0.4
    f = raw_features(sphere3)
    u = 0.5 * alpha * f[:, 0]
    w = regularised_abs(gaussian_curvature(sphere3), 1e-2) ** alpha
    ratio = np.exp(2 * u) / w
    assert np.ptp(ratio) / ratio.mean() < 1e-10  # round-off of the logs (measured 1e-12)


def test_operator_uses_the_frozen_weights(sphere3):
    stiffness, mass = registry.get("learned-conformal").build(sphere3)
    f = raw_features(sphere3)
    u = f @ (np.array(FROZEN["weights"]) / np.array(FROZEN["scales"]))
    _, lbo_mass = registry.get("lbo").build(sphere3)
    np.testing.assert_allclose(mass.diagonal(), lbo_mass.diagonal() * np.exp(2 * u),
                               rtol=1e-12)
    assert stiffness.shape == mass.shape == (sphere3.n_vertices,) * 2


@pytest.mark.parametrize("name", ["learned-conformal"])
def test_no_parameters_and_no_fit(name):
    method = registry.get(name)
    assert method.parameters == () and not method.fitted


def test_shared_tuning_checkpoints_every_accepted_round(sphere2, sphere3):
    """tune_shared hands every accepted θ to ``checkpoint``; the last one is the result, and
    its value is the exact mean log-ratio at that θ (1e-9: the same solves repeated)."""
    from shaperep.fitting.shared_tuning import TrainingShape, tune_shared
    from shaperep.fitting.tuning import exact_score, tuned_conformal
    from shaperep.spectral.eigen import solve_eigenbasis

    k, shapes = 20, []
    for mesh in (sphere2, sphere3):
        family = tuned_conformal(mesh, 0)
        lbo = solve_eigenbasis(*family.operators(np.zeros(1)), k).eigenvectors
        shapes.append(TrainingShape(mesh.name or str(mesh.n_vertices), family, mesh.vertices,
                                    k, exact_score(family, np.zeros(1), lbo, mesh.vertices,
                                                   "area")))
    seen = []
    result = tune_shared(shapes, np.array([0.9]), np.array([0.0]), np.array([1.0]),
                         max_rounds=3, checkpoint=seen.append)
    accepted = [h for h in result.history[1:] if h["accepted"]]
    assert len(seen) == len(accepted) >= 1  # from α = 0.9 the first step improves
    assert [s.theta.tolist() for s in seen] == [h["theta"] for h in accepted]
    assert seen[-1].theta.tolist() == result.theta.tolist() and seen[-1].value == result.value
    assert result.value < result.history[0]["value"]
    again = np.mean([np.log(exact_score(s.family, result.theta, solve_eigenbasis(
        *s.family.operators(result.theta), s.anchor_k).eigenvectors[:, :k], s.x, "area")
        / s.reference) for s in shapes])
    assert abs(again - result.value) < 1e-9


def _script():
    spec = importlib.util.spec_from_file_location(
        "train_learned_conformal", REPO / "benchmarks" / "train_learned_conformal.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_report_marks_each_goal_met_or_missed_by_its_amount():
    script = _script()
    assert script.goal(-28.44, -10.0) == "-28.4 % (met)"
    assert script.goal(8.6, 0.0) == "+8.6 % (missed by 8.6 pts)"
    assert script.goal(-5.0, -10.0) == "-5.0 % (missed by 5.0 pts)"
    ratios = {"a": (0.5, 1.0, 0.6), "b": (2.0, 2.0, 1.0)}  # learned, global α, own α
    frame = pd.DataFrame([{"mesh": m, "metric": metric, "log_ratio": np.log(r),
                           "categories": "cad" if m == "a" else None}
                          for m, rs in ratios.items()
                          for metric, r in zip(("learned", "global_alpha", "own_best_alpha"), rs,
                                               strict=True)])
    rows = script.report(frame).splitlines()
    # all: geometric means 1.0, 1.414, 0.775: −29.3 % vs global α, +29.1 % vs own α
    assert rows[2].startswith("| all | 2 | 1.000 | 1.414 | 0.775 | -29.3 % (met) | "
                              "+29.1 % (missed by 29.1 pts) | 1 of 2 | 1 of 2 |")
    assert rows[3] == ("| cad | 1 | 0.500 | 1.000 | 0.600 | -50.0 % (met) | -16.7 % (met) "
                       "| 1 of 1 | 1 of 1 |")


@pytest.mark.parametrize("model", [FROZEN, STAGE1], ids=["frozen", "stage1"])
def test_committed_training_stages_add_up(model):
    stages = _script().stages_of(model["training"])
    assert sum(s["rounds"] if "rounds" in s else s["rounds_accepted"] for s in stages) \
        == model["training"]["rounds"]
    assert sum(s["exact_solves"] for s in stages) == model["training"]["exact_solves"]
    assert abs(sum(s["cpu_seconds"] for s in stages) - model["training"]["cpu_seconds"]) < 0.2


def test_the_frozen_model_continues_stage_1():
    """The frozen model (stage 2) has stage 1's split, features, scales and global α; it starts
    where stage 1 ends (its exact value there recomputed: −0.5356 to 1e-4, stage 1's weights
    printed to 4 decimals) and trains lower; 2 rounds more, its cost stage 1's plus its own."""
    assert all(FROZEN[key] == STAGE1[key] for key in ("features", "scales", "eps", "radius",
                                                      "smoothing", "n_params"))
    before, after = STAGE1["training"], FROZEN["training"]
    assert all(after[key] == before[key] for key in ("train", "test", "seed", "global_alpha",
                                                     "global_alpha_value"))
    warm = after["stages"][-1]
    assert abs(warm["start_value"] - before["learned_value"]) < 1e-4
    assert after["learned_value"] == warm["value"] < before["learned_value"]
    assert after["rounds"] == before["rounds"] + warm["rounds_accepted"] == 3
    assert after["cpu_seconds"] == pytest.approx(before["cpu_seconds"] + warm["cpu_seconds"])
    assert all(abs(w) <= 1.5 for w in FROZEN["weights"])
