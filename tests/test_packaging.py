"""Packaging: environment.yml (conda) and pyproject.toml (pip) agree, the plug-in folder is
installed inside the package, and test-only tools stay out of the runtime dependencies."""

import re
import subprocess
import sys
import tomllib

import yaml
from conftest import REPO

PROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~ \[]", requirement, maxsplit=1)[0].strip().lower()


#: PyPI name → conda-forge name, where they differ
CONDA_NAMES = {"qdldl": "qdldl-python"}


def test_environment_matches_pyproject():
    """Every runtime dependency is in environment.yml: under its conda-forge name, or in the
    environment's pip section (a wheel conda-forge does not have: DracoPy)."""
    pip_names = {CONDA_NAMES.get(_name(r), _name(r)) for r in PROJECT["dependencies"]}
    env = yaml.safe_load((REPO / "environment.yml").read_text())
    conda = {_name(d) for d in env["dependencies"] if isinstance(d, str)} - {"python", "pip"}
    from_pip = {_name(d) for entry in env["dependencies"] if isinstance(entry, dict)
                for d in entry.get("pip", [])}
    assert pip_names == conda | from_pip and not conda & from_pip


def test_test_tools_are_an_extra_not_runtime_dependencies():
    runtime = {_name(r) for r in PROJECT["dependencies"]}
    test_extra = {_name(r) for r in PROJECT["optional-dependencies"]["test"]}
    assert {"pytest", "ruff", "snakefmt"} <= test_extra
    assert not test_extra & runtime


def test_methods_folder_is_installed_as_shaperep_methods(tmp_path):
    """Run from an empty folder, so the repository's own methods/ is not on sys.path."""
    code = ("import importlib.util, shaperep.methods as m; "
            "print(m.__name__, importlib.util.find_spec('methods') is None)")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == ["shaperep.methods", "True"]
