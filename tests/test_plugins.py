"""A new metric is one file, and a lab's metric is one pip package: both show up in
`shaperep methods`, are scored by `shaperep mse`, pass every contract test and appear in the
workflow's tables and figures with only a config line.

The file is the README's example ("Adding a metric"), copied into a temporary plug-in folder
(``SHAPEREP_METHOD_PATH``); the package is a throw-away distribution with an entry point in
the ``shaperep.methods`` group, put on ``PYTHONPATH``.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from conftest import REPO

EXAMPLE = "mean-curvature"


def readme_example() -> str:
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## Adding a metric"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory) -> dict[str, str]:
    folder = tmp_path_factory.mktemp("plugins")
    (folder / "mean_curvature.py").write_text(readme_example())
    return {**os.environ, "SHAPEREP_METHOD_PATH": str(folder)}


@pytest.fixture(scope="module")
def package_env(tmp_path_factory) -> dict[str, str]:
    """A distribution 'labmetric' installed by hand: module + dist-info with entry points."""
    site = tmp_path_factory.mktemp("site")
    (site / "labmetric.py").write_text('''"""A lab's metric shipped as its own package."""
from shaperep import Method, Parameter, intrinsic
from shaperep.geometry.operators import cotan_stiffness, mass_matrix


def operator(mesh, mass):
    return 2.0 * cotan_stiffness(mesh), mass_matrix(mesh, mass)


LAB = Method(name="lab-metric", description="twice the LBO (a lab's plug-in)",
             operator=operator, label="lab metric",
             parameters=(Parameter("mass", "voronoi", "mass", choices=("voronoi", "full")),),
             properties=(intrinsic(),))
''')
    info = site / "labmetric-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: labmetric\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[shaperep.methods]\nlab = labmetric:LAB\n")
    return {**os.environ, "PYTHONPATH": str(site)}


def shaperep(env, *args) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", "shaperep", *args], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc


def test_readme_example_is_not_shipped():
    assert f'name="{EXAMPLE}"' in readme_example()
    assert all(EXAMPLE not in p.read_text() for p in (REPO / "methods").glob("*.py"))


@pytest.mark.parametrize(("env", "name", "origin"), [
    ("plugin_env", EXAMPLE, "mean_curvature.py"),
    ("package_env", "lab-metric", "entry point lab = labmetric:LAB"),
])
def test_plugin_is_listed_and_scored(env, name, origin, request):
    env = request.getfixturevalue(env)
    listed = {m["name"]: m for m in json.loads(shaperep(env, "methods", "--json").stdout)}
    assert listed[name]["origin"].endswith(origin)
    row = json.loads(shaperep(env, "mse", "procedural:bumpy-sphere:3", "--method", name,
                              "--k", "20", "--json").stdout)
    assert row["method"] == name and 0 < row["mse"] < float("inf")


@pytest.mark.parametrize(("env", "name"), [("plugin_env", EXAMPLE),
                                           ("package_env", "lab-metric")])
def test_plugin_passes_every_contract_test(env, name, request):
    env = request.getfixturevalue(env)
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           str(REPO / "tests" / "test_contracts.py"), "-k", name],
                          env=env, capture_output=True, text=True, timeout=600, cwd=REPO)
    assert proc.returncode == 0, proc.stdout[-3000:]
    passed = int(re.search(r"(\d+) passed", proc.stdout).group(1))
    assert passed >= 7  # the operator, basis and invariance contracts, and its properties


def _workflow(tmp_path: Path, methods: dict, figures: dict) -> Path:
    for name in ("Snakefile",):
        (tmp_path / name).write_text((REPO / name).read_text())
    subprocess.run(["cp", "-r", str(REPO / "workflow"), str(tmp_path / "workflow")], check=True)
    config = {"conventions": "principled", "meshes": {"ball": {
        "source": "procedural:bumpy-sphere:3", "k": 20}}, "methods": methods,
        "mse_vs_k": [10, 20], "figures": figures}
    (tmp_path / "plugin.yaml").write_text(yaml.safe_dump(config))
    return tmp_path


def test_a_config_line_puts_the_plugin_in_tables_and_figures(plugin_env, tmp_path):
    workdir = _workflow(tmp_path, {"lbo": {}, EXAMPLE: {"alpha": "auto"}}, {
        "fig1": {"mesh": "ball", "title": "plug-in", "panels": ["lbo", EXAMPLE,
                                                               f"curve:{EXAMPLE}"]}})
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile",
                           "plugin.yaml"], cwd=workdir, env=plugin_env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    mse = pd.read_csv(workdir / "results" / "tables" / "mse.csv")
    assert set(mse["method"]) == {"lbo", EXAMPLE}
    caption = (workdir / "results" / "figures" / "fig1.txt").read_text()
    assert "mean curvature H²" in caption  # the label the plug-in declares
    assert (workdir / "results" / "figures" / "mse_vs_k_ball.png").is_file()


def test_entry_point_plugin_plans_in_the_workflow(package_env, tmp_path):
    workdir = _workflow(tmp_path, {"lbo": {}, "lab-metric": {"params": {"mass": "full"}}}, {})
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile",
                           "plugin.yaml"], cwd=workdir, env=package_env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "results/bases/ball/lab-metric_none.npz" in proc.stdout


def test_without_the_plugin_the_config_is_refused(tmp_path):
    workdir = _workflow(tmp_path, {"lbo": {}, EXAMPLE: {}}, {})
    env = {k: v for k, v in os.environ.items() if k != "SHAPEREP_METHOD_PATH"}
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile",
                           "plugin.yaml"], cwd=workdir, env=env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode != 0
    assert f"methods.{EXAMPLE}: '{EXAMPLE}' is not a registered method" in proc.stderr
