"""The Snakemake workflow: config schema errors are clear, and the demo DAG runs end to end.

The demo run happens in a temporary copy of the workflow files (Snakefile, config/, workflow/),
so it never touches the repository's results/. It uses procedural meshes only (offline).
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
import yaml
from demo_runs import copy_run
from snakemake.exceptions import WorkflowError
from snakemake.utils import update_config, validate

from shaperep import registry
from shaperep.harness.plan import PRIORITY_MESH, PlanError, WorkflowPlan
from shaperep.harness.sensitivity import sensitivity_plan

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def assert_drawn(png: Path) -> np.ndarray:
    """The PNG decodes and is not blank: at least 5 % of its pixels are not background."""
    image = plt.imread(png)[..., :3]
    ink = (np.abs(image - image[0, 0]).sum(axis=2) > 0.1).mean()
    assert ink > 0.05, f"{png.name}: only {ink:.1%} of the pixels are drawn"
    return image


def assert_panels(png: Path, expected: int) -> None:
    """The figure has ``expected`` coloured panels side by side (surfaces coloured by error,
    or curves): columns holding saturated pixels — text and axes are grey — form that many
    runs wider than 2 % of the figure, plus one for the colour bar."""
    image = assert_drawn(png)
    coloured = (image.max(axis=2) - image.min(axis=2) > 0.25).any(axis=0)
    edges = np.flatnonzero(np.diff(np.r_[0, coloured.astype(int), 0]))
    widths = edges[1::2] - edges[::2]
    runs = int((widths > 0.02 * image.shape[1]).sum())
    assert expected <= runs <= expected + 1, f"{png.name}: {runs} coloured column runs"


def load(*names: str) -> dict:
    """A config file, or several merged in order as ``--configfile A B`` merges them."""
    config: dict = {}
    for name in names:
        update_config(config, yaml.safe_load((ROOT / "config" / name).read_text()))
    return config


def workflow_copy(dest: Path) -> Path:
    shutil.copy(ROOT / "Snakefile", dest / "Snakefile")
    shutil.copytree(ROOT / "config", dest / "config")
    shutil.copytree(ROOT / "workflow", dest / "workflow")
    return dest


def run(args: list[str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "SHAPEREP_MESH_DIR"}
    return subprocess.run([*SNAKEMAKE, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.parametrize("names", [("config.yaml",), ("paper.yaml",), ("demo.yaml",),
                                   ("config.yaml", "beyond.yaml")])
def test_shipped_configs_are_valid_and_plan(names):
    config = load(*names)
    validate(config, str(SCHEMA))
    plan = WorkflowPlan(config)
    assert plan.searched()


def test_the_paper_config_is_the_full_config_restricted_to_the_paper():
    """config/paper.yaml (the timed reproduction) runs exactly the metrics the paper prints a
    number for, on the same meshes, k, conventions, numbers and gallop as config/config.yaml —
    so its rows are the full config's rows of those methods (check-paper --subset)."""
    paper, full = load("paper.yaml"), load("config.yaml")
    assert set(paper["methods"]) == {row["method"] for row in paper["paper"]}  # printed ones
    for key, entry in paper["methods"].items():
        assert entry == full["methods"][key]
    for key in ("conventions", "meshes", "paper", "alpha_search", "measures",
                "projections", "mse_vs_k"):
        assert paper[key] == full[key], key
    assert {k: v for k, v in paper["gallop"].items() if k != "methods"} == \
        {k: v for k, v in full["gallop"].items() if k != "methods"}
    assert sorted(paper["figures"]) == [f"fig{i}" for i in range(1, 8)]  # + fig8: the gallop


def test_the_beyond_overlay_adds_the_fitted_bases_to_the_default_run():
    """config/beyond.yaml on top of config/config.yaml: the three per-shape fits on every mesh,
    in the gallop and in their figures; the default run itself has none of them (its
    10-minute goal, docs/performance.md) and is otherwise unchanged by the overlay."""
    fitted = set(load("beyond.yaml")["methods"])
    assert len(fitted) == 3  # fragments, tuned-conformal, hamiltonian (docs/beyond.md)
    default, beyond = WorkflowPlan(load("config.yaml")), WorkflowPlan(
        load("config.yaml", "beyond.yaml"))
    assert not fitted & set(default.methods) and fitted <= set(beyond.methods)
    assert all(registry.get(m).fitted for m in fitted)
    assert set(beyond.methods) - set(default.methods) == fitted
    assert fitted <= set(beyond.gallop["methods"])
    for key in default.methods:
        assert default.request("centaur", key) == beyond.request("centaur", key), key


def test_solver_jobs_are_prioritised_by_expected_work():
    """The scheduler starts the longest jobs first: meshes, then α searches and fits by
    n·k·solves (centaur before armadillo before horse), then single solves."""
    plan = WorkflowPlan(load("config.yaml", "beyond.yaml"))
    searches = {m: plan.priority(m, "interpolated") for m in ("horse", "armadillo", "centaur")}
    assert searches["centaur"] > searches["armadillo"] > searches["horse"]
    assert plan.priority("horse", "lbo") < searches["horse"]
    assert plan.priority("centaur", "tuned-conformal") > searches["centaur"]
    assert max(plan.priority(m, meth) for m in plan.meshes for meth in plan.methods) < \
        PRIORITY_MESH
    # the gallop job (the tables wait for it) before the figures (priority 0): its work is
    # 24 poses × 5 bases × 0.06 horse solves (n = 8431, k = 300)
    assert plan.gallop_priority() == pytest.approx(24 * 5 * 0.06 * 8431 * 300 / 1e6)
    assert 0 < plan.gallop_priority() < searches["horse"]


@pytest.mark.parametrize(("change", "fragment"), [
    (lambda c: c["meshes"]["horse"].update(k=0), "0 is less than the minimum of 1"),
    (lambda c: c.update(conventions="printed"), "'printed' is not one of"),
    (lambda c: c["methods"].update(x={"method": 3}), "3 is not of type 'string'"),
    (lambda c: c["methods"].update(x={"method": "lbo", "mass": "full"}),
     "'mass' was unexpected"),
    (lambda c: c["sensitivity"]["choices"]["projection"]["settings"].update(
        bad={"projection": "oblique"}), "'oblique' is not one of"),
    (lambda c: c["methods"]["interpolated"].update(alpha=1.5), "1.5"),
    (lambda c: [c.pop(key, None) for key in ("meshes", "collections", "benchmark")],
     "'meshes' is a required property"),
    (lambda c: c["alpha_search"].update(grid=6), "'grid' was unexpected"),
])
def test_bad_config_is_refused_by_the_schema(change, fragment):
    config = copy.deepcopy(load("config.yaml"))
    change(config)
    with pytest.raises(WorkflowError) as info:
        validate(config, str(SCHEMA))
    assert fragment in str(info.value)


@pytest.mark.parametrize(("change", "fragment"), [
    (lambda c: c["methods"].update(spectral={}),
     "methods.spectral: 'spectral' is not a registered method; a variant must say which one"),
    (lambda c: c["methods"].update(x={"method": "spectral"}),
     "methods.x: 'spectral' does not name a registered method"),
    (lambda c: c["methods"]["lbo"].update(params={"mass": "lumpy"}),
     "methods.lbo on mesh 'horse': mass must be one of"),
    (lambda c: c["methods"]["lbo"].update(alpha=0.3), "method 'lbo' has no α parameter"),
    (lambda c: c["methods"]["interpolated"].update(params={"alpha": 0.2}),
     "α given twice: methods.interpolated.params alpha=0.2"),
    (lambda c: c["figures"]["fig1"]["panels"].append("curvature"),
     "figures.fig1.panels: 'curvature' is not in methods"),
    (lambda c: c["figures"]["fig1"].update(mesh="dragon"), "figures.fig1.mesh: 'dragon'"),
    (lambda c: c["figures"]["fig2"]["panels"].append("curve:lbo"),
     "'curve:lbo' draws the α curve of 'lbo', which has no α search on 'horse'"),
    (lambda c: c["paper"][0].update(k=500), "paper[0]: k = 500 but meshes.horse.k = 300"),
    (lambda c: c["paper"][0].update(method="dragon"), "paper[0]: method 'dragon' is not in"),
    (lambda c: c["meshes"]["horse"].pop("mse_vs_k"),
     "mse_vs_k: [400, 500] exceed meshes.horse.k = 300"),
    (lambda c: c["gallop"].update(k=400), "gallop.k = 400 exceeds meshes.horse.k = 300"),
    (lambda c: c["sensitivity"]["quantities"].append({"mesh": "dragon", "method": "lbo"}),
     "mesh 'dragon' is not in meshes or sensitivity.meshes"),
])
def test_config_that_names_what_does_not_exist_is_refused_by_the_plan(change, fragment):
    config = copy.deepcopy(load("config.yaml"))
    change(config)
    validate(config, str(SCHEMA))  # schema-valid: only the plan can tell
    with pytest.raises(PlanError) as info:
        WorkflowPlan(config)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_method_variants_name_a_registry_method():
    config = copy.deepcopy(load("config.yaml"))
    config["methods"]["interpolated-quadric"] = {
        "method": "interpolated", "params": {"estimator": "quadric"}, "alpha": "auto"}
    validate(config, str(SCHEMA))
    plan = WorkflowPlan(config)
    assert plan.request("horse", "interpolated-quadric").method.params["estimator"] == \
        "quadric"
    assert plan.panels.styles()["interpolated-quadric"]["label"].endswith("[interpolated-quadric]")


def test_the_plan_resolves_the_paper_conventions_once():
    plan = WorkflowPlan(load("config.yaml"))
    gl = plan.request("horse", "graph-laplacian")
    assert gl.method.params["variant"] == "random-walk"
    assert gl.evaluation.projection == "unit-columns"
    assert plan.request("horse", "lbo").evaluation.projection == "metric"
    assert plan.measure == "frobenius"
    assert plan.request("armadillo", "equi-affine").method.alpha == 0.3  # the mesh's override
    assert plan.request("horse", "equi-affine").method.alpha == "auto"


def test_sensitivity_plan_changes_one_choice_at_a_time():
    config = load("config.yaml")
    plan = sensitivity_plan(config["sensitivity"], config["paper"])
    assert len({(p["mesh"], p["method"], p["alpha"]) for p in plan}) <= 45  # bases to solve
    horse = [p for p in plan if p["shape"] == "horse" and p["quantity"] == "interpolated@0.4"]
    eps = {p["setting"]: p for p in horse if p["choice"] == "ε"}
    assert eps["1e-2"]["paper_setting"] and eps["1e-2"]["method"] == "interpolated"
    assert eps["1e-3"]["method"] == "interpolated-eps1e-3" and eps["1e-3"]["alpha"] == 0.4
    assert {p["paper"] for p in horse} == {0.3654}
    # restricted choices: mesh version on the horse only, mass matrix on lbo only
    assert {p["shape"] for p in plan if p["choice"] == "mesh version"} == {"horse"}
    assert {p["label"] for p in plan if p["choice"] == "mass matrix"} == {"lbo"}
    centaur = {p["quantity"] for p in plan if p["shape"] == "centaur"}
    assert {"interpolated@0.015", "interpolated@0.47"} <= centaur


def test_defaults_come_from_the_schema():
    """The plan reads a config once, with the schema's defaults: the α search's xtol is the
    library's, an absent view stays off, a present one gets its defaults."""
    from shaperep.harness.plan_checks import SCHEMA, with_defaults
    from shaperep.spectral.alpha import DEFAULT_XTOL

    schema = yaml.safe_load(SCHEMA.read_text())
    config = load("demo.yaml")
    for key in ("alpha_search", "rate_distortion", "projections"):
        config.pop(key)
    config["invariance"] = {}
    filled = with_defaults(config, schema)
    assert filled["alpha_search"]["xtol"] == DEFAULT_XTOL
    assert "rate_distortion" not in filled and filled["projections"] == []
    assert filled["invariance"] == {"k": 50}
    # inside the entries of a mapping and through $ref: every mesh and collection entry
    config["meshes"]["barbell"].pop("close_holes", None)
    filled = with_defaults(config, schema)
    assert filled["meshes"]["barbell"]["close_holes"] is False
    assert filled["meshes"]["barbell"]["components"] == "refuse"
    assert filled["collections"]["shapes"]["components"] == "refuse"
    assert "alpha_search" not in config  # the config itself is left as it was
    plan = WorkflowPlan(config)
    assert plan.request("barbell", "interpolated").method.xtol == DEFAULT_XTOL
    assert plan.view_outputs() == {"invariance":
                                   "results/invariance/{mesh}/{method}_{tag}.csv"}


def test_sweep_cases_reuse_configured_bases_and_solve_the_others():
    """A sweep case at a configured (mesh, method, α) reads that basis; one at another α (the
    configured one searches α) or of a variant solves its own in the job."""
    from types import SimpleNamespace

    plan = WorkflowPlan(load("demo.yaml"))
    cases = plan.sweep.cases()
    assert ("bumpy-sphere", "lbo", "none") in cases
    assert ("bumpy-sphere", "interpolated", "a0.4000") in cases
    inputs = {case: plan.sweep.case_inputs(SimpleNamespace(mesh=case[0], method=case[1],
                                                           tag=case[2])) for case in cases}
    assert inputs[("bumpy-sphere", "lbo", "none")]["basis"] == \
        plan.basis_path("bumpy-sphere", "lbo")
    assert "basis" not in inputs[("bumpy-sphere", "interpolated", "a0.4000")]
    assert all(files["mesh"] == f"results/meshes/{case[0]}.npz"
               for case, files in inputs.items())
    request = plan.sweep.case_request(SimpleNamespace(mesh="bumpy-sphere",
                                                      method="interpolated", tag="a0.4000"))
    assert request["alpha"] == 0.4


@pytest.mark.slow  # runs Snakemake: the full tier (tests/conftest.py)
def test_demo_is_a_job_per_mesh_and_method_not_per_view(tmp_path):
    """The demo's DAG (issue 19): a mesh job per mesh, one job per (mesh, method) for its basis
    or α search, scores and views, one per collection mesh, one per figure of `figures:` and
    interactive page, and one for each kind of table or figure."""
    result = run(["-n", "--quiet", "rules", "--configfile", "config/demo.yaml"],
                 workflow_copy(tmp_path))
    assert result.returncode == 0, result.stderr
    counts = {line.split()[0]: int(line.split()[1]) for line in result.stdout.splitlines()
              if len(line.split()) == 2 and line.split()[1].isdigit()}
    plan = WorkflowPlan(load("demo.yaml"))
    n_searched = len(plan.searched())
    assert counts == {
        "mesh": len(plan.meshes), "alpha_search": n_searched,
        "evaluate": len(plan.meshes) * len(plan.methods) - n_searched,
        "collection_mesh": len(plan.collection_meshes), "figure": len(plan.panels.figures),
        "interactive": len(plan.meshes), "tables": 1, "mesh_figures": 1,
        "rate_distortion": 1, "invariance": 1, "leaderboard": 1, "all": 1,
        "total": sum(v for k, v in counts.items() if k != "total")}
    assert counts["total"] <= 40


@pytest.mark.slow  # runs Snakemake: the full tier (tests/conftest.py)
def test_bad_configfile_fails_the_dry_run(tmp_path):
    workdir = workflow_copy(tmp_path)
    bad = load("demo.yaml")
    bad["meshes"]["barbell"]["k"] = "fifty"
    (workdir / "bad.yaml").write_text(yaml.safe_dump(bad))
    result = run(["-n", "--configfile", "bad.yaml"], workdir)
    assert result.returncode != 0
    assert "'fifty' is not of type 'integer'" in result.stdout + result.stderr


@pytest.mark.slow  # runs Snakemake: the full tier (tests/conftest.py)
def test_plan_error_is_one_line_before_any_job(tmp_path):
    workdir = workflow_copy(tmp_path)
    bad = load("demo.yaml")
    bad["figures"]["fig1"]["panels"].append("lbo-fast")
    (workdir / "bad.yaml").write_text(yaml.safe_dump(bad))
    result = run(["--cores", "1", "--configfile", "bad.yaml"], workdir)
    output = (result.stdout + result.stderr).strip()
    assert result.returncode != 0
    known = ", ".join(sorted(bad["methods"]))
    assert output.splitlines() == ["shaperep: error: config: figures.fig1.panels: 'lbo-fast' "
                                   f"is not in methods ({known})"]
    assert not (workdir / "results").exists()


@pytest.mark.slow  # runs Snakemake: the full tier (tests/conftest.py)
def test_paper_reproduction_plans(tmp_path):
    workdir = workflow_copy(tmp_path)
    result = run(["-n", "--quiet", "rules"], workdir)
    assert result.returncode == 0, result.stderr
    for rule in ("alpha_search", "evaluate", "gallop", "gallop_figure", "tables"):
        assert rule in result.stdout
    assert "sweep_case" not in result.stdout  # the sweep is its own target
    sweep = run(["-n", "--quiet", "rules", "--", "sensitivity"], workdir)
    assert sweep.returncode == 0, sweep.stderr
    for rule in ("sweep_case", "sensitivity_summary"):
        assert rule in sweep.stdout


@pytest.mark.slow
def test_demo_dag_runs_and_is_then_up_to_date(demo_run, tmp_path):
    workdir = demo_run  # the session's demo run (tests/demo_runs.py): read only, until below
    tables = workdir / "results" / "tables"
    mse = pd.read_csv(tables / "mse.csv")
    assert set(mse["method"]) == set(load("demo.yaml")["methods"])
    assert {"measure", "projection", "alpha", "k", "mse", "seconds"} <= set(mse.columns)
    assert (mse["mse"] > 0).all()
    variant = mse[mse["method"] == "interpolated-quadric"]
    assert len(variant) and (variant["alpha"] == 0.4).all()
    assert (variant["p_estimator"] == "quadric").all() and "params" not in variant
    curves = pd.read_csv(tables / "alpha_curves.csv")
    assert {"alpha", "mse", "stage", "alpha_star"} <= set(curves.columns)
    # α* is an exact sample
    for _, group in curves.groupby(["mesh", "method"]):
        star = group[(group["alpha"] - group["alpha_star"]).abs() < 1e-12]
        assert (star["stage"] != "approx").any()
    figures = workdir / "results" / "figures"
    for fig, panels in (("fig1", 2), ("fig6", 4)):
        assert_panels(figures / f"{fig}.png", panels)
    for fig in ("fig3", "mse_vs_k_barbell"):
        assert_drawn(figures / f"{fig}.png")
    for fig in ("fig1", "fig3", "fig6", "mse_vs_k_barbell"):
        assert (figures / f"{fig}.pdf").read_bytes().startswith(b"%PDF")
    logs = list((workdir / "results" / "logs").rglob("*.log"))
    assert len(logs) >= 20
    assert list((workdir / "results" / "benchmarks").rglob("*.tsv"))
    # one job and one solve per (mesh, method) of `meshes:`: searched bases come from the α
    # search itself; a collection mesh is one job for all its methods (its bases are scratch)
    plan = WorkflowPlan(load("demo.yaml"))
    pairs = {(m, meth) for m in plan.meshes for meth in plan.methods}
    searched = {pair for pair in pairs if plan.request(*pair).method.searches_alpha}
    fixed = pairs - searched
    bases = workdir / "results" / "bases"
    solved = {(p.parent.name, p.stem.rsplit("_", 1)[0]) for p in bases.rglob("*.npz")}
    assert solved == pairs
    logs = workdir / "results" / "logs"
    assert len(list((logs / "evaluate").rglob("*.log"))) == len(fixed)
    assert len(list((logs / "alpha").rglob("*.log"))) == len(searched)
    for mesh in plan.collection_members("shapes"):
        rows = pd.read_csv(workdir / plan.collection_file(mesh))
        assert set(rows["method"]) == set(plan.collection_methods("shapes"))
        assert set(rows["mesh"]) == {mesh}
    for mesh, method in searched:
        star = json.loads((workdir / "results" / "alpha" / mesh / f"{method}.alpha.json")
                          .read_text())
        # subspace: 5 anchors + ≤ 3 refinements; exact (small meshes): 6 + Brent's steps
        assert star["n_evaluations"] <= (8 if star["engine"] == "subspace" else 16)
    # the views: leaderboard of the demo collection, rate–distortion, invariance, pages
    board = pd.read_csv(tables / "leaderboard.csv")
    assert set(board["method"]) == set(load("demo.yaml")["collections"]["shapes"]["methods"])
    assert (board["n_meshes"] == len(load("demo.yaml")["collections"]["shapes"]["meshes"])).all()
    assert board.loc[board["method"] == "lbo", "median_ratio"].item() == 1.0
    assert "| method |" in (tables / "leaderboard.md").read_text()
    assert_drawn(figures / "leaderboard_shapes.png")
    rd = pd.read_csv(tables / "rate_distortion.csv")
    assert set(rd["method"]) == set(mse["method"]) and (rd["bits_per_vertex"] > 0).all()
    assert_drawn(figures / "rate_distortion_barbell.png")
    inv = pd.read_csv(tables / "invariance.csv")
    assert set(inv["transform"]) == {"scaling", "rigid", "equi-affine"}
    rigid = inv[inv["transform"] == "rigid"]
    fitted = rigid["method"].map(lambda m: registry.get(plan.registry_method(m)).fitted)
    assert (rigid.loc[~fitted, "spectrum_change"] < 1e-8).all()
    assert (rigid.loc[fitted, "score_change"] < 0.15).all()  # refitted: tests/test_invariance.py
    assert_drawn(figures / "invariance.png")
    assert (workdir / "results" / "interactive" / "barbell.html").stat().st_size > 1e6
    # what adds files works on a copy of the run (times and Snakemake's metadata kept)
    workdir = copy_run(demo_run, tmp_path / "run")
    tables = workdir / "results" / "tables"
    sweep = run(["sensitivity", "--cores", "2", "--configfile", "config/demo.yaml"], workdir)
    assert sweep.returncode == 0, sweep.stderr[-3000:]
    sens = pd.read_csv(tables / "sensitivity.csv")
    assert list(sens.columns[:7]) == ["shape", "quantity", "choice", "setting", "value",
                                      "paper", "ratio"]
    assert sens["value"].notna().all() and (sens["value"] > 0).all()
    # unit area scales every error of one mesh by the same 1/√area
    norm = sens[sens["choice"] == "normalisation"].pivot(index="quantity", columns="setting",
                                                          values="value")
    factor = norm["unit area"] / norm["none"]
    assert factor.max() == pytest.approx(factor.min(), rel=1e-8)
    assert_drawn(workdir / "results" / "figures" / "sensitivity.png")
    again = run(["-n", "--configfile", "config/demo.yaml"], workdir)
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr
    report = run(["--configfile", "config/demo.yaml", "--report", "results/report.html"],
                 workdir)
    assert report.returncode == 0, report.stdout[-2000:] + report.stderr[-2000:]
    html = (workdir / "results" / "report.html").read_text()
    for name in ("paper_comparison.csv", "fig6.png", "leaderboard.md", "rate_distortion.csv",
                 "invariance.png", "barbell.html"):
        assert name in html, name


@pytest.mark.slow  # runs Snakemake: the full tier (tests/conftest.py)
def test_slurm_profile_dry_run(tmp_path):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    result = run(["-n", "--executor", "slurm", "--workflow-profile",
                  "workflow/profiles/slurm"], workflow_copy(tmp_path))
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert "runtime=720" in result.stdout + result.stderr  # the profile's α-search override


@pytest.mark.slow  # runs Snakemake: the full tier (tests/conftest.py)
def test_bad_mesh_fails_its_job_with_one_line_and_no_traceback(tmp_path):
    """A garbage mesh file: the mesh job fails with the loader's one-line error naming the
    file, Snakemake names the failed rule, and no Python traceback is printed or logged."""
    workdir = workflow_copy(tmp_path)
    (workdir / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    config = load("demo.yaml")
    config["meshes"] = {"broken": {"source": "broken.obj", "k": 10, "close_holes": False,
                                  "mse_vs_k": [5, 10]}}
    config["figures"] = {}
    config["sensitivity"] = None
    config["methods"] = {"lbo": {}}
    config.pop("collections")
    (workdir / "bad_mesh.yaml").write_text(yaml.safe_dump(config))
    result = run(["results/meshes/broken.npz", "--cores", "1", "--configfile",
                  "bad_mesh.yaml"], workdir)
    output = result.stdout + result.stderr
    assert result.returncode != 0
    assert "Error in rule mesh" in output
    errors = [line for line in output.splitlines() if line.startswith("shaperep: error:")]
    assert len(errors) == 1 and "broken.obj" in errors[0], output
    assert "Traceback" not in output
    log = (workdir / "results" / "logs").rglob("*.log")
    assert all("Traceback" not in p.read_text() for p in log)
