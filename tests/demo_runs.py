"""Demo workflow runs in a copy of the repository, shared by the workflow and interrupt tests.

A run of ``config/demo.yaml`` on 2 cores takes about two minutes, so the uninterrupted one is
made once per test session (the ``demo_run`` fixture of ``conftest.py``) and only read; a test
that changes a run's files works on its own copy (:func:`copy_run`).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DEMO = ["--cores", "2", "--configfile", "config/demo.yaml"]
RUN_TIMEOUT = 900


def require_workflow() -> None:
    if not (REPO / "Snakefile").is_file() or not (REPO / "config" / "demo.yaml").is_file():
        pytest.skip("no Snakefile or config/demo.yaml: the workflow is not in this checkout")
    if shutil.which("git") is None:
        pytest.skip("git is needed to list the repository's files")


def copy_repo(target: Path) -> Path:
    """The tracked and untracked-but-not-ignored files of the repository, without results."""
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others",
                             "--exclude-standard"], cwd=REPO, capture_output=True, check=True)
    for name in listed.stdout.decode().split("\0"):
        if not name or name.startswith(("results/", ".snakemake/")):
            continue
        source = REPO / name
        if source.is_file():
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / name)
    return target


def copy_run(run: Path, target: Path) -> Path:
    """A copy of a finished run (files, times and Snakemake's metadata), to change."""
    shutil.copytree(run, target, symlinks=True, dirs_exist_ok=True)
    return target


def _default_sigint() -> None:
    # a shell starts background jobs with SIGINT ignored and children inherit it; Snakemake
    # stops its jobs with SIGINT, so a run under `pytest &` could not be stopped
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_demo(cwd: Path, *extra: str, **kwargs) -> subprocess.Popen:
    """Snakemake on the demo config in ``cwd`` (its own package first on the path), in its own
    process group so that a test can signal the whole run."""
    env = {**os.environ, "PYTHONPATH": str(cwd)}
    return subprocess.Popen([sys.executable, "-m", "snakemake", *DEMO, *extra], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env, start_new_session=True, preexec_fn=_default_sigint,
                            **kwargs)


def complete_demo(cwd: Path, *extra: str) -> str:
    """A demo run to its end (asserted), its output."""
    proc = start_demo(cwd, *extra)
    try:
        out, _ = proc.communicate(timeout=RUN_TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise
    assert proc.returncode == 0, f"demo run failed in {cwd}:\n{out[-3000:]}"
    return out
