"""environment.yml (conda) and pyproject.toml (pip) list the same dependencies."""

import re
import tomllib

import yaml
from conftest import REPO

# PyPI name → conda-forge name where they differ
CONDA_NAMES = {"pyyaml": "pyyaml", "libigl": "libigl"}


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~ \[]", requirement, maxsplit=1)[0].strip().lower()


def test_environment_matches_pyproject():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    pip_names = {CONDA_NAMES.get(_name(r), _name(r)) for r in project["dependencies"]}
    env = yaml.safe_load((REPO / "environment.yml").read_text())
    conda = {_name(d) for d in env["dependencies"] if isinstance(d, str)} - {"python", "pip"}
    assert pip_names == conda
