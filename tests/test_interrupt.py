"""Interrupted and repeated demo runs: atomic outputs, --rerun-incomplete, determinism, finiteness.

Each run happens in a temporary copy of the repository (tracked and untracked-but-not-ignored
files, without results/). One run goes through uninterrupted (the session's shared ``demo_run``,
also read by tests/test_workflow.py); a second is stopped with SIGTERM
to its process group a few seconds into its jobs, rerun with ``--rerun-incomplete`` and must
give the same tables.

Determinism claim: every table cell except the wall-time column ``seconds`` is byte-identical
between runs (tables are written with ``%.10g``; BLAS threads are pinned, so the reduction order
is fixed and no tolerance is needed), and the basis arrays in results/bases are bitwise equal.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from demo_runs import RUN_TIMEOUT, complete_demo, copy_repo, require_workflow, start_demo

pytestmark = pytest.mark.slow

TIMING_COLUMNS = {"seconds"}


@pytest.fixture(scope="module")
def uninterrupted(demo_run) -> Path:
    return demo_run


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory) -> tuple[Path, str]:
    """A run stopped (SIGTERM to the process group) once a few jobs have finished, then rerun."""
    require_workflow()
    cwd = copy_repo(tmp_path_factory.mktemp("demo-b"))
    proc = start_demo(cwd)
    log: list[str] = []
    deadline = time.monotonic() + RUN_TIMEOUT
    assert proc.stdout is not None
    for line in proc.stdout:  # bounded: at most until the deadline
        log.append(line)
        if sum("Finished job" in ln for ln in log) >= 4 and "rule " in line:
            time.sleep(1.5)  # the next job is now under way
            break
        if time.monotonic() > deadline:
            break
    os.killpg(proc.pid, signal.SIGTERM)
    try:
        rest, _ = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        rest, _ = proc.communicate()
    first = "".join(log) + (rest or "")
    assert proc.returncode != 0, "the run finished before it could be interrupted"
    assert not (cwd / "results" / "tables" / "mse.csv").exists(), "interrupted too late"
    # no half-written file under a final name: atomic writes leave only complete outputs or none
    leftovers = [p for p in (cwd / "results").rglob(".*") if p.is_file()]
    assert not leftovers or all(p.name.startswith(".snakemake") for p in leftovers), leftovers
    complete_demo(cwd, "--rerun-incomplete")
    return cwd, first


def _tables(cwd: Path) -> dict[str, pd.DataFrame]:
    paths = sorted((cwd / "results" / "tables").glob("*.csv"))
    assert paths, f"no tables under {cwd / 'results' / 'tables'}"
    return {p.name: pd.read_csv(p, dtype=str, keep_default_na=False) for p in paths}


def _assert_same_tables(a: Path, b: Path) -> None:
    left, right = _tables(a), _tables(b)
    assert left.keys() == right.keys()
    for name in left:
        x, y = left[name], right[name]
        assert list(x.columns) == list(y.columns), name
        keep = [c for c in x.columns if c not in TIMING_COLUMNS]
        pd.testing.assert_frame_equal(x[keep], y[keep], check_exact=True, obj=name)


def test_interrupted_run_rerun_equals_uninterrupted(uninterrupted, interrupted):
    cwd, log = interrupted
    assert "Finished job" in log
    _assert_same_tables(uninterrupted, cwd)


def test_two_runs_are_deterministic(uninterrupted, interrupted):
    """Bases bitwise equal; tables checked above (all columns but wall time)."""
    cwd, _ = interrupted
    bases = sorted((uninterrupted / "results" / "bases").rglob("*.npz"))
    assert bases
    for path in bases:
        other = cwd / path.relative_to(uninterrupted)
        with np.load(path) as x, np.load(other) as y:
            for key in ("eigenvalues", "eigenvectors"):
                assert np.array_equal(x[key], y[key]), f"{path.name}: {key} differ"


def test_every_demo_table_value_is_finite(uninterrupted):
    for name, frame in _tables(uninterrupted).items():
        for column in frame.columns:
            for value in frame[column]:
                try:
                    number = float(value)
                except ValueError:
                    continue  # text (names, JSON parameters) or an empty not-applicable cell
                assert math.isfinite(number), f"{name}: {column} = {value}"
        for column in ("mse", "mse_star", "ours", "residual"):
            if column in frame.columns:
                assert (frame[column] != "").all(), f"{name}: empty {column}"
