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
    (lambda c: c["methods"].update(spectral={}), "spectral"),
    (lambda c: c["methods"]["interpolated"].update(alpha=1.5), "1.5"),
    (lambda c: c.pop("meshes"), "'meshes' is a required property"),
])
def test_bad_config_is_refused_with_a_clear_error(change, fragment):
    config = copy.deepcopy(load("config.yaml"))
    change(config)
    with pytest.raises(WorkflowError) as info:
        validate(config, str(SCHEMA))
    assert fragment in str(info.value)


def test_bad_configfile_fails_the_dry_run(tmp_path):
    workdir = workflow_copy(tmp_path)
    bad = load("demo.yaml")
    bad["meshes"]["barbell"]["k"] = "fifty"
    (workdir / "bad.yaml").write_text(yaml.safe_dump(bad))
    result = run(["-n", "--configfile", "bad.yaml"], workdir)
    assert result.returncode != 0
    assert "'fifty' is not of type 'integer'" in result.stdout + result.stderr


def test_paper_reproduction_plans(tmp_path):
    result = run(["-n", "--quiet", "rules"], workflow_copy(tmp_path))
    assert result.returncode == 0, result.stderr
    for rule in ("alpha_search", "basis", "gallop", "gallop_figure", "paper_comparison_table"):
        assert rule in result.stdout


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
    curves = pd.read_csv(tables / "alpha_curves.csv")
    assert {"alpha", "mse", "stage", "alpha_star"} <= set(curves.columns)
    for fig in ("fig1", "fig3", "fig6", "mse_vs_k_barbell"):
        for ext in ("png", "pdf"):
            assert (workdir / "results" / "figures" / f"{fig}.{ext}").stat().st_size > 1000
    logs = list((workdir / "results" / "logs").rglob("*.log"))
    assert len(logs) >= 20
    assert list((workdir / "results" / "benchmarks").rglob("*.tsv"))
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
