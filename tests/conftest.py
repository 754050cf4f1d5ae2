"""Shared fixtures: small procedural meshes (no files), and the mirror of real meshes."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh

REPO = Path(__file__).resolve().parents[1]

try:  # property-based tests (tests/test_fuzz_readers.py): a fixed budget in CI, more on demand
    from hypothesis import HealthCheck, settings

    _FUZZ = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
    settings.register_profile("ci", max_examples=150, derandomize=True, database=None,
                              **_FUZZ)
    settings.register_profile("long", max_examples=7500, derandomize=False, database=None,
                              print_blob=True, **_FUZZ)
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
except ImportError:  # hypothesis is in the test extra; without it those tests are skipped
    pass
DEFAULT_MIRROR = REPO.parent / "shared" / "meshes"


@pytest.fixture(scope="session")
def sphere3() -> Mesh:
    """Bumpy icosphere, 642 vertices (large enough for the sparse solver)."""
    return load_mesh("procedural:bumpy-sphere:3")


@pytest.fixture(scope="session")
def sphere2() -> Mesh:
    """Bumpy icosphere, 162 vertices (dense solver)."""
    return load_mesh("procedural:bumpy-sphere:2")


@pytest.fixture(scope="session")
def barbell() -> Mesh:
    return load_mesh("procedural:barbell:1")


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory) -> Path:
    """One uninterrupted run of config/demo.yaml in a copy of the repository (≈ 2 min), shared
    read-only by tests/test_workflow.py and tests/test_interrupt.py (tests/demo_runs.py)."""
    from demo_runs import complete_demo, copy_repo, require_workflow

    require_workflow()
    cwd = copy_repo(tmp_path_factory.mktemp("demo-run"))
    complete_demo(cwd)
    return cwd


@pytest.fixture(scope="session")
def mirror() -> Path:
    """The local mesh mirror; tests needing it are skipped when it is absent."""
    path = Path(os.environ.get("SHAPEREP_MESH_DIR", DEFAULT_MIRROR))
    if not (path / "horse" / "horse_ref.obj").is_file():
        pytest.skip(f"no mesh mirror at {path} (set SHAPEREP_MESH_DIR)")
    os.environ["SHAPEREP_MESH_DIR"] = str(path)
    return path
