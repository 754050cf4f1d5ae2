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

from shaperep import registry

README_NAME = "mean-curvature"


def readme_example() -> str:
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## Adding a metric"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


#: The plug-in's name here: the README's, unless a contributor has since shipped the example
#: in methods/ (then the copy is renamed, or the registry would hold the name twice).
EXAMPLE = README_NAME if README_NAME not in registry.names() else f"{README_NAME}-plugin"


def plugin_source() -> str:
    """The README's example, with only its name changed when it is already shipped."""
    return readme_example().replace(f'name="{README_NAME}"', f'name="{EXAMPLE}"')


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory) -> dict[str, str]:
    folder = tmp_path_factory.mktemp("plugins")
    (folder / "mean_curvature_plugin.py").write_text(plugin_source())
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


def test_readme_example_names_itself():
    assert f'name="{README_NAME}"' in readme_example()
    assert f'name="{EXAMPLE}"' in plugin_source()


@pytest.mark.parametrize(("env", "name", "origin"), [
    ("plugin_env", EXAMPLE, "mean_curvature_plugin.py"),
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


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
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


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
def test_entry_point_plugin_plans_in_the_workflow(package_env, tmp_path):
    workdir = _workflow(tmp_path, {"lbo": {}, "lab-metric": {"params": {"mass": "full"}}}, {})
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile",
                           "plugin.yaml"], cwd=workdir, env=package_env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "results/bases/ball/lab-metric_none.npz" in proc.stdout


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
def test_without_the_plugin_the_config_is_refused(tmp_path):
    workdir = _workflow(tmp_path, {"lbo": {}, EXAMPLE: {}}, {})
    env = {k: v for k, v in os.environ.items() if k != "SHAPEREP_METHOD_PATH"}
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile",
                           "plugin.yaml"], cwd=workdir, env=env, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode != 0
    assert f"methods.{EXAMPLE}: '{EXAMPLE}' is not a registered method" in proc.stderr


def test_readme_example_passes_the_core_contracts(tmp_path, monkeypatch, sphere2, sphere3):
    """The README's file, dropped into a plug-in folder, in this process: the operator and
    basis contracts and every property it declares (tests/test_contracts.py's checks)."""
    import test_contracts as contracts

    (tmp_path / "mean_curvature_plugin.py").write_text(plugin_source())
    monkeypatch.setenv("SHAPEREP_METHOD_PATH", str(tmp_path))
    registry.clear_cache()
    try:
        method = registry.get(EXAMPLE)
        assert registry.origin(EXAMPLE).endswith("mean_curvature_plugin.py")
        contracts.test_declarations_are_complete(EXAMPLE)
        contracts.test_stiffness_is_symmetric_psd_and_mass_spd(EXAMPLE, sphere2)
        contracts.test_sparse_basis_is_mass_orthonormal_ascending_and_accurate(EXAMPLE, sphere3)
        contracts.test_rigid_motion_leaves_the_score_unchanged(EXAMPLE, sphere3)
        contracts.test_area_scores_follow_the_beta4_law(EXAMPLE, 1e6, sphere3)
        assert {p.kind for p in method.properties} == {"equals", "scale-invariant"}
        for prop in method.properties:
            contracts.CHECKS[prop.kind](EXAMPLE, prop, sphere3)
    finally:
        registry.clear_cache()


@pytest.mark.slow
@pytest.mark.parametrize("how", ["methods-folder", "package"])
def test_readme_example_needs_no_other_edit(how, tmp_path):
    """A copy of the repository with the README's file added exactly — as
    methods/mean_curvature.py, or as a separate package (module + entry point in the
    ``shaperep.methods`` group) on the path: the tests that enumerate methods (golden table,
    plug-ins, architecture, the contracts over the new method) pass there, unedited; a new
    shipped method is reported by the golden test as 'no golden rows yet' instead of failing."""
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                           check=True).stdout.split()
    if not files:
        pytest.skip("not a git checkout")
    copy = tmp_path / "repo"
    for name in files:
        target = copy / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes((REPO / name).read_bytes())
    (copy / "shaperep" / "methods").symlink_to(copy / "methods")  # as the install maps it
    path = [str(copy)]
    if how == "methods-folder":
        (copy / "methods" / "mean_curvature.py").write_text(readme_example())
        origin = "methods/mean_curvature.py"
        lint = subprocess.run([sys.executable, "-m", "ruff", "check",
                               "methods/mean_curvature.py"], cwd=copy, capture_output=True,
                              text=True, timeout=120)
        assert lint.returncode == 0, lint.stdout  # CI's `ruff check .` stays clean too
    else:
        site = tmp_path / "site"
        (site / "meancurvature-0.1.dist-info").mkdir(parents=True)
        (site / "mean_curvature.py").write_text(readme_example())
        (site / "meancurvature-0.1.dist-info" / "METADATA").write_text(
            "Metadata-Version: 2.1\nName: meancurvature\nVersion: 0.1\n")
        (site / "meancurvature-0.1.dist-info" / "entry_points.txt").write_text(
            f"[shaperep.methods]\n{README_NAME} = mean_curvature:METHOD\n")
        origin = f"entry point {README_NAME} = mean_curvature:METHOD"
        path.append(str(site))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path)}
    proc = subprocess.run([sys.executable, "-m", "shaperep", "methods", "--json"], cwd=copy,
                          env=env, capture_output=True, text=True, timeout=300, check=True)
    listed = {m["name"]: m for m in json.loads(proc.stdout)}
    assert listed[README_NAME]["origin"] == origin
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider",
         "tests/test_golden.py", "-k", "shipped or golden_method",
         "tests/test_plugins.py::test_readme_example_names_itself",
         "tests/test_plugins.py::test_readme_example_passes_the_core_contracts",
         "tests/test_architecture.py"],
        cwd=copy, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert (f"{README_NAME}: no golden rows yet" in proc.stdout) == (how == "methods-folder")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "tests/test_contracts.py", "-k", README_NAME],
                          cwd=copy, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert int(re.search(r"(\d+) passed", proc.stdout).group(1)) >= 7
