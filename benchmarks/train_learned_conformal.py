"""Train ``learned-conformal`` on a seeded half of the real35 collection and report it on the
held-out half (issue 21, the moonshot).

Run from the repository root (the collection from the mirror):

    SHAPEREP_MESH_DIR=../shared/meshes .venv/bin/python benchmarks/train_learned_conformal.py \\
        --out results/bench            # writes shaperep/data/learned_conformal.json too

Protocol
--------
- Split: the 35 meshes of ``collection/collection.csv``, permuted by
  ``numpy.random.default_rng(SEED)``; the first 17 train, the other 18 are held out.
- Cost cap (a shared 2-core machine; training ≤ ~20 min CPU): every mesh above
  ``MAX_VERTICES`` vertices is decimated with libigl's ``decimate`` (edge collapse) to about
  that many, for training *and* testing, and k = 3 % of n within [20, ``K_MAX``] (the
  benchmark's rule with a lower cap). The learned operator itself does not depend on k or n;
  the benchmark runs it on the full meshes at its own k.
- Score: ∫|S − Ŝ|² da with the area-optimal projection (least squares in the original area),
  the same for every metric here; the objective is the mean over shapes of
  log(score / score of the LBO) at k.
- Global α: the interpolated metric |K|^α g with one α for all training shapes (the same
  shared trust region, one parameter, started at α = 0.4).
- Learned: u = Σ_j w_j f_j / s_j (features of :mod:`shaperep.geometry.features`, s_j their
  pooled area-weighted spread on the training half), started at the global α* (w_1 = α* s_1
  / 2, the rest 0, which *is* the global-α metric), trust region of
  :mod:`shaperep.fitting.shared_tuning` (reduced models of tuning.py, exact re-anchoring).
  The model so far is written to ``OUT/learned_conformal.checkpoint.json`` after every
  accepted round; ``--warm-start`` continues a model's rounds (same split, scales, global α)
  and adds its cost to the recorded one (``training.stages``).
- Held-out report, per category and overall: geometric-mean ratio to the LBO for the learned
  metric, the training-chosen global α and each test shape's own best α (the package's α
  search on that shape), each goal marked met or missed by its measured amount.

Training rewrites the frozen weights, which moves the ``learned-conformal`` rows of
tests/golden/fast.csv, the pose-ceiling table's learned row and the real35 leaderboard: adopt
new weights together with those (the golden rows regenerated, the reason in the commit).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from shaperep.fitting.shared_tuning import SharedResult, TrainingShape, tune_shared
from shaperep.fitting.tuning import Family, exact_score, tuned_conformal
from shaperep.geometry.features import FEATURES, SMOOTHING, raw_features
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.operators import cotan_stiffness, mass_matrix, voronoi_areas
from shaperep.geometry.sources import load_mesh
from shaperep.spectral.eigen import solve_eigenbasis

SEED = 21
MAX_VERTICES = 2500
K_MAX = 75
BOUND = 1.5  # |w_j| ≤ BOUND: u moves at most 1.5 pooled spreads per feature
WEIGHTS = Path(__file__).resolve().parents[1] / "shaperep" / "data" / "learned_conformal.json"
CATEGORIES = Path(__file__).resolve().parents[1] / "shaperep" / "data" / "categories.csv"


def collection() -> list[dict]:
    path = Path(os.environ["SHAPEREP_MESH_DIR"]) / "collection" / "collection.csv"
    with path.open() as handle:
        return list(csv.DictReader(handle))


def split(names: list[str], seed: int = SEED) -> tuple[list[str], list[str]]:
    order = np.random.default_rng(seed).permutation(len(names))
    half = len(names) // 2
    return sorted(names[i] for i in order[:half]), sorted(names[i] for i in order[half:])


def categories(rows: list[dict]) -> dict[str, list[str]]:
    """mesh → categories: shaperep/data/categories.csv when present (the benchmark's), else
    the two derived ones (genus>0, open) from collection.csv."""
    out: dict[str, list[str]] = {r["name"]: [] for r in rows}
    if CATEGORIES.is_file():
        lines = [line for line in CATEGORIES.read_text().splitlines()
                 if line and not line.startswith("#")]
        for row in csv.DictReader(lines):
            out.setdefault(row["mesh"], []).append(row["category"])
        return out
    for r in rows:
        out[r["name"]] += (["genus>0"] if int(r["genus"]) > 0 else []) + (
            ["open"] if int(r["boundary_loops"]) > 0 else [])
    return out


def prepared(name: str, cache: Path) -> Mesh:
    """The collection mesh (largest component), decimated above MAX_VERTICES (cached; a
    cached finer decimation, ``*.v5000.npz``, is decimated further instead of the original)."""
    path = cache / f"{name}.v{MAX_VERTICES}.npz"
    if path.is_file():
        return Mesh.load(path)
    finer = cache / f"{name}.v5000.npz"
    if finer.is_file():
        mesh = Mesh.load(finer)
    else:
        mesh = load_mesh(Path(os.environ["SHAPEREP_MESH_DIR"]) / "collection" / f"{name}.obj",
                         components="largest")
    if mesh.n_vertices > MAX_VERTICES:
        import igl

        v, f, _, _ = igl.decimate(mesh.vertices, mesh.faces, 2 * MAX_VERTICES)
        mesh = Mesh(*_checked(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64),
                              name))
    mesh.save(path)
    return mesh


def _checked(v, f, name):
    from shaperep.geometry.validation import validate

    v, f, _ = validate(v, f, label=f"{name} (decimated)", components="largest")
    return v, f


def k_of(n: int) -> int:
    return int(np.clip(round(0.03 * n), 20, K_MAX))


def learned_family(mesh: Mesh, scales: np.ndarray) -> Family:
    features = raw_features(mesh) / scales
    n, q = features.shape
    return Family("learned-conformal", cotan_stiffness(mesh), voronoi_areas(mesh), features,
                  np.zeros((n, 0)), 0.0, np.ones(n), np.full(q, -BOUND), np.full(q, BOUND),
                  FEATURES)


def lbo_score(mesh: Mesh, k: int) -> float:
    basis = solve_eigenbasis(cotan_stiffness(mesh), mass_matrix(mesh, "voronoi"), k)
    family = tuned_conformal(mesh, 0)
    return exact_score(family, np.zeros(1), basis.eigenvectors, mesh.vertices, "area")


def score_at(family: Family, theta: np.ndarray, mesh: Mesh, k: int) -> float:
    basis = solve_eigenbasis(*family.operators(theta), k)
    return exact_score(family, theta, basis.eigenvectors, mesh.vertices, "area")


def train(names: list[str], cache: Path, rounds: int = 5, warm: dict | None = None,
          checkpoint: Path | None = None, test: list[str] | None = None) -> dict:
    """Global α, then the learned weights (``rounds`` trust-region rounds). With ``warm`` (a
    frozen model of the same split) neither the global α nor the scales are refitted: the
    rounds continue from its weights and its recorded cost is added. ``checkpoint``: the model
    so far is written there after every accepted round (a run stopped for time keeps it)."""
    start, cpu = time.perf_counter(), time.process_time()
    meshes = {name: prepared(name, cache) for name in names}
    ks = {name: k_of(m.n_vertices) for name, m in meshes.items()}
    refs = {name: lbo_score(m, ks[name]) for name, m in meshes.items()}
    print(f"training meshes prepared, LBO references in {time.perf_counter() - start:.0f} s",
          flush=True)
    if warm is not None:
        if warm["training"]["train"] != names:
            raise SystemExit("--warm-start: the committed model was trained on another split")
        scales, before = np.array(warm["scales"]), warm["training"]
        alpha, alpha_value, solves = before["global_alpha"], before["global_alpha_value"], 0
        theta0 = np.array(warm["weights"])
    else:
        raw = {name: raw_features(m) for name, m in meshes.items()}
        scales = np.mean([np.sqrt(voronoi_areas(m) @ raw[name] ** 2 / voronoi_areas(m).sum())
                          for name, m in meshes.items()], axis=0)
        alpha_shapes = [TrainingShape(name, tuned_conformal(m, 0), m.vertices, ks[name],
                                      refs[name]) for name, m in meshes.items()]
        glob = tune_shared(alpha_shapes, np.array([0.4]), np.array([0.0]), np.array([1.0]),
                           max_rounds=4, progress=lambda t: print("global α:", t, flush=True))
        alpha, alpha_value, solves = float(glob.theta[0]), glob.value, glob.solves
        theta0 = np.zeros(len(FEATURES))
        theta0[0] = alpha * scales[0] / 2.0  # the global-α metric itself

    def record(result: SharedResult) -> dict:
        stage = {"rounds_tried": len(result.history) - 1,
                 "rounds_accepted": sum(1 for h in result.history[1:] if h["accepted"]),
                 "start_value": result.history[0]["value"], "value": result.value,
                 "exact_solves": solves + result.solves + len(names),
                 "wall_seconds": round(time.perf_counter() - start, 1),
                 "cpu_seconds": round(time.process_time() - cpu, 1)}
        training = {"seed": SEED, "train": names, "max_vertices": MAX_VERTICES,
                    "k": f"3 % of n within [20, {K_MAX}]", "objective": "mean log(score/LBO), "
                    "area measure, area-optimal projection", "global_alpha": alpha,
                    "global_alpha_value": alpha_value, "learned_value": result.value,
                    "start_value": stage["start_value"], "rounds": stage["rounds_accepted"]}
        training |= {"test": test} if test is not None else {}
        training |= {key: stage[key] for key in ("exact_solves", "wall_seconds", "cpu_seconds")}
        if warm is not None:  # totals over the stages, each stage listed
            training |= {"start_value": before["start_value"],
                         "rounds": before["rounds"] + stage["rounds_accepted"],
                         "stages": [*stages_of(before), {"warm_start": True, **stage}]}
            training |= {key: round(before[key] + stage[key], 1)
                         for key in ("exact_solves", "wall_seconds", "cpu_seconds")}
        return {
            "model": "u = sum_j weights[j] * (feature_j - area-weighted mean) / scales[j]; "
                     "mass diag(a * exp(2u)), cotangent stiffness",
            "features": list(FEATURES), "eps": 1e-2, "radius": 3, "smoothing": SMOOTHING,
            "scales": [float(s) for s in scales],
            "weights": [float(w) for w in result.theta], "n_params": len(FEATURES),
            "training": training,
        }

    def save(result: SharedResult) -> None:
        if checkpoint is not None:
            checkpoint.write_text(json.dumps(record(result), indent=1) + "\n")

    shapes = [TrainingShape(name, learned_family(m, scales), m.vertices, ks[name], refs[name])
              for name, m in meshes.items()]
    learned = tune_shared(shapes, theta0, np.full(len(FEATURES), -BOUND),
                          np.full(len(FEATURES), BOUND), max_rounds=rounds,
                          progress=lambda t: print("learned:", t, flush=True), checkpoint=save)
    return record(learned)


def stages_of(training: dict) -> list[dict]:
    """The stages of a recorded training (a single-stage record is its own stage)."""
    if "stages" in training:
        return training["stages"]
    keys = ("rounds", "start_value", "learned_value", "exact_solves", "wall_seconds",
            "cpu_seconds", "note")
    return [{key: training[key] for key in keys if key in training}]


def evaluate(model: dict, names: list[str], cache: Path, cats: dict[str, list[str]],
             baselines: pd.DataFrame | None = None) -> pd.DataFrame:
    """Held-out rows (mesh, metric); ``baselines``: an earlier report's frame of the same
    split and global α, whose global-α and own-best-α rows are reused (they do not depend on
    the learned weights), so only the learned metric is solved again."""
    from shaperep.spectral.alpha import search_alpha

    scales, weights = np.array(model["scales"]), np.array(model["weights"])
    alpha = model["training"]["global_alpha"]
    rows = []
    for name in names:
        mesh = prepared(name, cache)
        k = k_of(mesh.n_vertices)
        ref = lbo_score(mesh, k)
        interp = tuned_conformal(mesh, 0)
        scores = {"learned": score_at(learned_family(mesh, scales), weights, mesh, k)}
        known = None if baselines is None else baselines[baselines["mesh"] == name]
        if known is not None and len(known) and known["k"].iloc[0] == k:
            own_alpha = float(known["own_alpha"].iloc[0])
            scores |= {m: ref * float(known.loc[known["metric"] == m, "ratio_to_lbo"].iloc[0])
                       for m in ("global_alpha", "own_best_alpha")}
        else:
            own_alpha = search_alpha(mesh, lambda a, f=interp: f.operators(np.array([a])), k,
                                     projection="area-optimal", measure="area",
                                     solve=solve_eigenbasis, xtol=0.02).alpha
            scores |= {"global_alpha": score_at(interp, np.array([alpha]), mesh, k),
                       "own_best_alpha": score_at(interp, np.array([own_alpha]), mesh, k)}
        for metric, value in scores.items():
            rows.append({"mesh": name, "n": mesh.n_vertices, "k": k, "metric": metric,
                         "ratio_to_lbo": value / ref, "log_ratio": float(np.log(value / ref)),
                         "own_alpha": own_alpha,
                         "categories": ";".join(cats.get(name, []))})
        print(f"{name}: n = {mesh.n_vertices}, k = {k}, "
              + ", ".join(f"{m} {v / ref:.3f}" for m, v in scores.items())
              + f" (own α = {own_alpha:.2f})", flush=True)
    return pd.DataFrame(rows)


def goal(change: float, target: float) -> str:
    """``change`` (per cent) against the goal change ≤ ``target`` (per cent): met, or missed by
    how many percentage points."""
    verdict = "met" if change <= target else f"missed by {change - target:.1f} pts"
    return f"{change:+.1f} % ({verdict})"


def report(frame: pd.DataFrame) -> str:
    """The held-out table, overall and per category: geometric-mean ratios to the LBO, the two
    goals (learned ≥ 10 % below the global α; at or below the own best α) marked met or missed
    by their measured amount, and on how many meshes the learned metric meets each per mesh."""
    groups = {"all": frame}
    for cat in sorted({c for cs in frame["categories"].fillna("") for c in cs.split(";") if c}):
        groups[cat] = frame[frame["categories"].fillna("").str.split(";")
                            .map(lambda cs, c=cat: c in cs)]
    lines = ["| held-out group | meshes | learned | global α | own best α | learned vs global α "
             "(goal ≤ −10 %) | learned vs own α (goal ≤ 0 %) | meshes ≥ 10 % below global α "
             "| meshes ≤ own α |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for group, rows in groups.items():
        g = np.exp(rows.groupby("metric")["log_ratio"].mean())  # geometric-mean ratio to LBO
        per = rows.pivot(index="mesh", columns="metric", values="log_ratio")
        below = int((per["learned"] - per["global_alpha"] <= np.log(0.9)).sum())
        at_own = int((per["learned"] <= per["own_best_alpha"]).sum())
        lines.append(f"| {group} | {len(per)} | {g['learned']:.3f} | "
                     f"{g['global_alpha']:.3f} | {g['own_best_alpha']:.3f} | "
                     f"{goal(100 * (g['learned'] / g['global_alpha'] - 1), -10.0)} | "
                     f"{goal(100 * (g['learned'] / g['own_best_alpha'] - 1), 0.0)} | "
                     f"{below} of {len(per)} | {at_own} of {len(per)} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/bench")
    parser.add_argument("--rounds", type=int, default=5,
                        help="trust-region rounds of the learned weights")
    parser.add_argument("--warm-start", action="store_true",
                        help="continue the committed weights' training (same split, scales "
                             "and global α) for --rounds more rounds")
    parser.add_argument("--skip-training", action="store_true",
                        help="evaluate the committed weights (or --weights) only")
    parser.add_argument("--weights", type=Path, default=WEIGHTS,
                        help="the model --skip-training evaluates or --warm-start continues "
                             "(default: the frozen one; e.g. a checkpoint)")
    parser.add_argument("--baselines", type=Path,
                        help="an earlier held-out CSV of the same split and global α: its "
                             "global-α and own-best-α rows are reused, only the learned "
                             "metric is solved")
    parser.add_argument("--report-only", type=Path,
                        help="print the table of an earlier held-out CSV and exit")
    args = parser.parse_args()
    if args.report_only:
        print(report(pd.read_csv(args.report_only)))
        return
    out = Path(args.out)
    cache = out / "learned_meshes"
    cache.mkdir(parents=True, exist_ok=True)
    rows = collection()
    train_names, test_names = split([r["name"] for r in rows])
    print(f"seed {SEED}: train {', '.join(train_names)}\n         test {', '.join(test_names)}",
          flush=True)
    if args.skip_training:
        model = json.loads(args.weights.read_text())
    else:
        warm = json.loads(args.weights.read_text()) if args.warm_start else None
        model = train(train_names, cache, args.rounds, warm,
                      checkpoint=out / "learned_conformal.checkpoint.json", test=test_names)
        WEIGHTS.write_text(json.dumps(model, indent=1) + "\n")
        print(json.dumps(model["training"], indent=1), flush=True)
    baselines = pd.read_csv(args.baselines) if args.baselines else None
    start, cpu = time.perf_counter(), time.process_time()
    frame = evaluate(model, test_names, cache, categories(rows), baselines)
    print(f"held-out report: {time.process_time() - cpu:.0f} s CPU, "
          f"{time.perf_counter() - start:.0f} s wall", flush=True)
    frame.to_csv(out / "learned_conformal_heldout.csv", index=False, float_format="%.6g")
    print(report(frame))


if __name__ == "__main__":
    main()
