"""Collections: expansion into plan meshes (specs, folders, samples, k rules), the leaderboard
arithmetic, and a 200-mesh collection planned by Snakemake."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pandas as pd
import pytest
import yaml
from conftest import REPO
from corpus import sphere, write_obj

from shaperep.errors import ShapeRepError
from shaperep.harness.collections import expand, leaderboard, sources
from shaperep.harness.plan import WorkflowPlan
from shaperep.harness.request import RunRequest


def test_specs_expand_to_unique_readable_keys():
    entries = expand("demo", {"meshes": ["procedural:bumpy-sphere:2",
                                         "procedural:bumpy-sphere:2:0.1", "horse_ref"],
                              "k": 20})
    assert list(entries) == ["demo--bumpy-sphere-2", "demo--bumpy-sphere-2-0-1",
                             "demo--horse-ref"]
    assert all(e["k"] == 20 and e["k_fraction"] is None for e in entries.values())


def test_folder_glob_and_deterministic_sample(tmp_path):
    for i in range(12):
        write_obj(tmp_path / f"m{i:02d}.obj", *sphere())
    (tmp_path / "notes.txt").write_text("not a mesh")
    spec = {"folder": str(tmp_path), "k": 10, "sample": 5, "seed": 3}
    first, again = sources("c", spec), sources("c", spec)
    assert first == again and len(first) == 5 and all(p.endswith(".obj") for p in first)
    assert sources("c", {"folder": str(tmp_path), "glob": "m0*.obj", "k": 10}) == sorted(
        str(tmp_path / f"m0{i}.obj") for i in range(10))
    with pytest.raises(ShapeRepError, match="no mesh files"):
        sources("c", {"folder": str(tmp_path), "glob": "*.ply", "k": 10})


def test_fraction_rule_is_applied_to_each_mesh():
    rule = RunRequest.create("procedural:bumpy-sphere:3", "lbo", 40, k_fraction=0.05,
                             k_min=10).evaluation
    assert rule.for_mesh(642).k == 32
    assert rule.for_mesh(100).k == 10  # the floor
    assert rule.for_mesh(10_000).k == 40  # the cap
    assert rule.for_mesh(642).k_fraction is None


def test_leaderboard_ranks_ratios_and_wins():
    rows = []
    errors = {"a": {"lbo": 1.0, "x": 0.5, "y": 2.0}, "b": {"lbo": 2.0, "x": 3.0, "y": 1.0},
              "c": {"lbo": 1.0, "x": 0.8, "y": 4.0}}
    for mesh, by_method in errors.items():
        for method, mse in by_method.items():
            rows.append({"mesh": mesh, "method": method, "k": 10, "mse": mse, "n_vertices": 42,
                         "measure": "area", "projection": "metric"})
    board, winners = leaderboard(pd.DataFrame(rows), "c1", ["lbo", "x", "y"], {})
    by = board.set_index("method")
    assert by.loc["x", "median_ratio"] == pytest.approx(0.8)
    assert by.loc["y", "median_ratio"] == pytest.approx(2.0)
    assert by.loc["x", "wins"] == 2 and by.loc["y", "wins"] == 1 and by.loc["lbo", "wins"] == 0
    assert by.loc["x", "mean_rank"] == pytest.approx((1 + 3 + 1) / 3)
    assert board["method"].iloc[0] == "x"
    assert dict(zip(winners["mesh"], winners["winner"], strict=True)) == {"a": "x", "b": "y",
                                                                         "c": "x"}


def test_collection_meshes_join_the_plan():
    config = yaml.safe_load((REPO / "config" / "demo.yaml").read_text())
    plan = WorkflowPlan(config)
    members = plan.collection_members("shapes")
    assert len(members) == len(config["collections"]["shapes"]["meshes"])
    request = plan.request(members[0], "interpolated")
    assert request.evaluation.k_fraction == 0.06 and request.evaluation.k == 40
    assert request.method.searches_alpha


def test_two_hundred_meshes_plan_in_a_dry_run(tmp_path):
    """A 200-file folder: every mesh is one job (all its methods); the dry run plans them."""
    folder = tmp_path / "meshes"
    folder.mkdir()
    for i in range(200):
        write_obj(folder / f"shape{i:03d}.obj", *sphere(1, 1.0 + i / 100))
    for name in ("Snakefile",):
        (tmp_path / name).write_text((REPO / name).read_text())
    subprocess.run(["cp", "-r", str(REPO / "workflow"), str(tmp_path)], check=True)
    config = {"conventions": "principled", "methods": {"lbo": {}, "graph-laplacian": {}},
              "collections": {"mine": {"folder": "meshes", "k": {"fraction": 0.2, "min": 5,
                                                                 "max": 10}}}}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(config))
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--quiet", "rules",
                           "--configfile", "c.yaml"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600, env=os.environ)
    seconds = time.perf_counter() - start
    assert proc.returncode == 0, proc.stderr[-2000:]
    counts = dict(line.split()[:2] for line in proc.stdout.splitlines()
                  if len(line.split()) == 2 and line.split()[1].isdigit())
    assert counts == {"collection_mesh": "200", "leaderboard": "1", "all": "1",
                      "total": "202"}, proc.stdout
    print(f"200-mesh dry run: {seconds:.1f} s")  # recorded in docs/performance.md
