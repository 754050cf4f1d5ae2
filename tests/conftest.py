"""Shared fixtures: small procedural meshes (no files), the mirror of real meshes — and the
two test tiers.

``pytest`` runs the **default tier**, what a developer runs on every change (a few minutes on
2 cores, in two pytest-xdist processes): everything except the tests marked ``slow``
(workflow runs and other long ones), those that read the real meshes (marked ``mirror`` or
using the ``mirror`` fixture), those that share the demo run, and of the heaviest
parametrised checks all but a representative (:func:`full_tier_except`); the readers'
fuzzing runs 25 examples per strategy and format. ``pytest --full`` runs the **full tier**
(what CI runs, ``.ci/run``): all of it, fuzzing at the ``ci`` profile's 150 examples
(``HYPOTHESIS_PROFILE`` still chooses another: ``long`` is 7500). The lints (module size,
method lists, docs text) are not tests but a CI step: ``python .ci/lint.py``.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh

REPO = Path(__file__).resolve().parents[1]
#: Fixtures that make a test part of the full tier only.
FULL_TIER_FIXTURES = ("mirror", "demo_run")

try:  # property-based tests (tests/test_fuzz_readers.py): a fixed budget per tier
    from hypothesis import HealthCheck, settings

    _FUZZ = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
    settings.register_profile("dev", max_examples=25, derandomize=True, database=None,
                              **_FUZZ)
    settings.register_profile("ci", max_examples=150, derandomize=True, database=None,
                              **_FUZZ)
    settings.register_profile("long", max_examples=7500, derandomize=False, database=None,
                              print_blob=True, **_FUZZ)
except ImportError:  # hypothesis is in the test extra; without it those tests are skipped
    settings = None


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--full", action="store_true",
                     help="run the full tier: workflow runs, real meshes, the ci fuzzing "
                          "budget (default: the fast tier, tests/conftest.py)")


def pytest_configure(config: pytest.Config) -> None:
    if settings is not None:
        default = "ci" if config.getoption("--full") else "dev"
        settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", default))


def full_tier_except(values, keep) -> list:
    """Parameters for ``pytest.mark.parametrize``: the values in ``keep`` run in both tiers,
    every other one in the full tier only (marked ``slow``) — one representative of a
    parametrised check per change, all of them in CI."""
    slow = pytest.mark.slow
    return [v if v in keep else pytest.param(*(v if isinstance(v, tuple) else (v,)),
                                             marks=slow) for v in values]


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config: pytest.Config) -> None:
    """The default tier runs on two processes (pytest-xdist, in the test extra) unless ``-n``
    is given (``-n 0``: one process); the full tier runs in one, its workflow runs share one
    demo run and use both cores themselves."""
    if (config.pluginmanager.hasplugin("xdist") and not config.getoption("--full")
            and getattr(config.option, "numprocesses", None) is None
            and not os.environ.get("PYTEST_XDIST_WORKER")):
        config.option.numprocesses = min(2, os.cpu_count() or 1)


def full_tier_only(item: pytest.Item) -> bool:
    """True for the tests only ``pytest --full`` runs (module doc)."""
    return (item.get_closest_marker("slow") is not None
            or item.get_closest_marker("mirror") is not None
            or any(f in getattr(item, "fixturenames", ()) for f in FULL_TIER_FIXTURES))


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--full"):
        return
    full = [item for item in items if full_tier_only(item)]
    if full:
        config.hook.pytest_deselected(items=full)
        items[:] = [item for item in items if not full_tier_only(item)]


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
