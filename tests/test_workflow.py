"""The Snakemake workflow: config schema errors are clear, and the demo DAG runs end to end.

The demo run happens in a temporary copy of the workflow files (Snakefile, config/, workflow/),
so it never touches the repository's results/. It uses procedural meshes only (offline).
"""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def load(name: str) -> dict:
    return yaml.safe_load((ROOT / "config" / name).read_text())


def workflow_copy(dest: Path) -> Path:
    shutil.copy(ROOT / "Snakefile", dest / "Snakefile")
    shutil.copytree(ROOT / "config", dest / "config")
    shutil.copytree(ROOT / "workflow", dest / "workflow")
    return dest


def run(args: list[str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "SHAPEREP_MESH_DIR"}
    return subprocess.run([*SNAKEMAKE, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.parametrize("name", ["config.yaml", "demo.yaml"])
def test_shipped_configs_are_valid(name):
    validate(load(name), str(SCHEMA))


@pytest.mark.parametrize(("change", "fragment"), [
    (lambda c: c["meshes"]["horse"].update(k=0), "0 is less than the minimum of 1"),
    (lambda c: c.update(conventions="printed"), "'printed' is not one of"),
    (lambda c: c["methods"].update(spectral={}), "'method' is a required property"),
    (lambda c: c["methods"].update(x={"method": "spectral"}), "'spectral' is not one of"),
    (lambda c: c["methods"].update(x={"method": 3}), "3 is not of type 'string'"),
    (lambda c: c["methods"].update(x={"method": "lbo", "mass": "full"}),
     "'mass' was unexpected"),
    (lambda c: c["sensitivity"]["choices"]["projection"]["settings"].update(
        bad={"projection": "oblique"}), "'oblique' is not one of"),
    (lambda c: c["methods"]["interpolated"].update(alpha=1.5), "1.5"),
    (lambda c: c.pop("meshes"), "'meshes' is a required property"),
])
def test_bad_config_is_refused_with_a_clear_error(change, fragment):
    config = copy.deepcopy(load("config.yaml"))
    change(config)
    with pytest.raises(WorkflowError) as info:
        validate(config, str(SCHEMA))
    assert fragment in str(info.value)


def test_method_variants_name_a_registry_method():
    config = copy.deepcopy(load("config.yaml"))
    config["methods"]["interpolated-quadric"] = {
        "method": "interpolated", "params": {"estimator": "quadric"}, "alpha": "auto"}
    validate(config, str(SCHEMA))


def test_schema_knows_every_registry_method():
    import methods

    schema = yaml.safe_load(SCHEMA.read_text())
    assert set(schema["definitions"]["registry_name"]["enum"]) == set(methods.registry())


def test_sensitivity_plan_changes_one_choice_at_a_time():
    from shaperep.experiments import sensitivity_plan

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


def test_bad_configfile_fails_the_dry_run(tmp_path):
    workdir = workflow_copy(tmp_path)
    bad = load("demo.yaml")
    bad["meshes"]["barbell"]["k"] = "fifty"
    (workdir / "bad.yaml").write_text(yaml.safe_dump(bad))
    result = run(["-n", "--configfile", "bad.yaml"], workdir)
    assert result.returncode != 0
    assert "'fifty' is not of type 'integer'" in result.stdout + result.stderr


def test_paper_reproduction_plans(tmp_path):
    workdir = workflow_copy(tmp_path)
    result = run(["-n", "--quiet", "rules"], workdir)
    assert result.returncode == 0, result.stderr
    for rule in ("alpha_search", "basis", "gallop", "gallop_figure", "paper_comparison_table"):
        assert rule in result.stdout
    assert "variant_score" not in result.stdout  # the sweep is its own target
    sweep = run(["-n", "--quiet", "rules", "--", "sensitivity"], workdir)
    assert sweep.returncode == 0, sweep.stderr
    for rule in ("basis", "variant_score", "sensitivity_table", "sensitivity_figure"):
        assert rule in sweep.stdout


@pytest.mark.slow
def test_demo_dag_runs_and_is_then_up_to_date(tmp_path):
    workdir = workflow_copy(tmp_path)
    result = run(["--cores", "2", "--configfile", "config/demo.yaml"], workdir)
    assert result.returncode == 0, result.stderr[-3000:]
    tables = workdir / "results" / "tables"
    mse = pd.read_csv(tables / "mse.csv")
    assert set(mse["method"]) == set(load("demo.yaml")["methods"])
    assert {"measure", "projection", "alpha", "k", "mse", "seconds"} <= set(mse.columns)
    assert (mse["mse"] > 0).all()
    variant = mse[mse["method"] == "interpolated-quadric"]
    assert len(variant) and (variant["alpha"] == 0.4).all()
    assert variant["params"].str.contains('"estimator": "quadric"').all()
    curves = pd.read_csv(tables / "alpha_curves.csv")
    assert {"alpha", "mse", "stage", "alpha_star"} <= set(curves.columns)
    # α* is an exact sample
    for _, group in curves.groupby(["mesh", "method"]):
        star = group[(group["alpha"] - group["alpha_star"]).abs() < 1e-12]
        assert (star["stage"] != "approx").any()
    for fig in ("fig1", "fig3", "fig6", "mse_vs_k_barbell"):
        for ext in ("png", "pdf"):
            assert (workdir / "results" / "figures" / f"{fig}.{ext}").stat().st_size > 1000
    logs = list((workdir / "results" / "logs").rglob("*.log"))
    assert len(logs) >= 20
    assert list((workdir / "results" / "benchmarks").rglob("*.tsv"))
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
    assert (workdir / "results" / "figures" / "sensitivity.png").stat().st_size > 1000
    again = run(["-n", "--configfile", "config/demo.yaml"], workdir)
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr
    report = run(["--configfile", "config/demo.yaml", "--report", "results/report.html"],
                 workdir)
    assert report.returncode == 0, report.stdout[-2000:] + report.stderr[-2000:]
    html = (workdir / "results" / "report.html").read_text()
    assert "paper_comparison.csv" in html and "fig6.png" in html


def test_slurm_profile_dry_run(tmp_path):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    result = run(["-n", "--executor", "slurm", "--workflow-profile",
                  "workflow/profiles/slurm"], workflow_copy(tmp_path))
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert "runtime=720" in result.stdout + result.stderr  # the profile's α-search override


def test_bad_mesh_fails_its_job_with_one_line_and_no_traceback(tmp_path):
    """A garbage mesh file: the mesh job fails with the loader's one-line error naming the
    file, Snakemake names the failed rule, and no Python traceback is printed or logged."""
    workdir = workflow_copy(tmp_path)
    (workdir / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    config = load("demo.yaml")
    config["meshes"] = {"broken": {"source": "broken.obj", "k": 10, "close_holes": False}}
    config["figures"] = {}
    config["methods"] = {"lbo": {}}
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
