"""The real35 benchmark: registry rows and categories against the collection's own table, the
leaderboard statistics on synthetic tables (median ratio, ranks, wins, seeded bootstrap
intervals, skipped and failed rows kept but not ranked), the per-(mesh, method) job's rows,
the benchmark config against the schema and a dry run, the static page in headless Chromium,
and (slow) a 3-mesh benchmark run."""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from browser import headless_page, needs_chromium
from conftest import REPO

from shaperep.geometry import catalog
from shaperep.harness.benchmark import leaderboard
from shaperep.harness.benchmark.job import BENCH_COLUMNS, bench_job, k_levels
from shaperep.harness.benchmark.plan import CATEGORY_NAMES, registry_categories
from shaperep.harness.request import RunRequest

CAD = {"fandisk", "rocker-arm", "wingnut", "hammer", "sword"}  # the collection README's lists
CARTOON = {"spot", "spot-low", "fish", "fish-low", "homer", "stuffedtoy"}


@pytest.fixture(scope="module")
def collection(mirror) -> list[dict[str, str]]:
    with open(mirror / "collection" / "collection.csv") as fh:
        return list(csv.DictReader(fh))


# --------------------------------------------------------------------------- data


def test_registry_rows_match_the_collection_table(collection):
    reg = catalog.registry()
    assert len(collection) == 35
    for row in collection:
        entry = reg[row["name"]]
        assert (entry.file, entry.url, entry.sha256) == (row["file"], row["url"], row["sha256"])
        assert (entry.vertices, entry.faces, entry.scale) == (int(row["vertices"]),
                                                              int(row["faces"]), 1.0)
        assert entry.file == f"collection/{row['name']}.obj"


def test_registry_serves_a_collection_mesh_from_the_mirror(collection):
    path, scale = catalog.fetch_mesh("spot-low")
    assert path.name == "spot-low.obj" and scale == 1.0
    assert catalog.sha256_of(path) == collection[0]["sha256"]


def test_categories_are_derived_from_the_collection_table(collection):
    cats = registry_categories()
    names = {r["name"] for r in collection}
    assert set(cats) <= names
    assert {c for cs in cats.values() for c in cs} == set(CATEGORY_NAMES)
    for row in collection:
        mine = set(cats.get(row["name"], []))
        assert ("genus>0" in mine) == (int(row["genus"]) > 0), row["name"]
        assert ("open" in mine) == (int(row["boundary_loops"]) > 0), row["name"]
        assert ("cad" in mine) == (row["name"] in CAD)
        assert ("cartoon" in mine) == (row["name"] in CARTOON)
        assert len(mine & {"cad", "scan", "cartoon"}) <= 1, row["name"]
    counts = {c: sum(c in cs for cs in cats.values()) for c in CATEGORY_NAMES}
    # genus > 0: torus, skull-low, cow-low, boot, skull, lionstatue, pizza, rocker-arm;
    # open: demosthenes-low, lionstatue, mountain, pizza (the README's four)
    assert counts == {"cad": 5, "scan": 15, "cartoon": 6, "genus>0": 8, "open": 4}


def test_k_levels_clip_to_the_range():
    assert k_levels(829, [0.01, 0.03, 0.1], 20, 500) == [20, 25, 83]
    assert k_levels(49999, [0.01, 0.03, 0.1], 20, 500) == [500, 500, 500]
    assert k_levels(10044, [0.01, 0.03, 0.1], 20, 500) == [100, 301, 500]
    assert k_levels(15, [0.5], 20, 500) == [15]  # never above n


# --------------------------------------------------------------------------- statistics


def synthetic(errors: dict[str, dict[str, float]], status: dict | None = None,
              level: float = 0.1) -> pd.DataFrame:
    rows = []
    for mesh, by_method in errors.items():
        for method, mse in by_method.items():
            state = (status or {}).get((mesh, method), "ok")
            rows.append({"mesh": mesh, "method": method, "k": 10, "level": level,
                         "projection": "metric", "measure": "area",
                         "mse": mse if state == "ok" else None, "status": state,
                         "reason": "" if state == "ok" else f"{state} on purpose",
                         "seconds": 1.0, "n_params": 0, "n_vertices": 100, "alpha": None})
    return pd.DataFrame(rows)


ERRORS = {"a": {"lbo": 1.0, "x": 0.5, "y": 2.0}, "b": {"lbo": 2.0, "x": 3.0, "y": 1.0},
          "c": {"lbo": 1.0, "x": 0.8, "y": 4.0}, "d": {"lbo": 4.0, "x": 2.0, "y": 1.0}}


def test_board_median_ratio_ranks_and_wins():
    board = leaderboard.board(synthetic(ERRORS), ["lbo", "x", "y"], n_boot=200)
    by = board.set_index("method")
    # ratios x: 0.5, 1.5, 0.8, 0.5 → median 0.65; y: 2, 0.5, 4, 0.25 → median 1.25
    assert by.loc["x", "median_ratio"] == pytest.approx(0.65)
    assert by.loc["y", "median_ratio"] == pytest.approx(1.25)
    assert by.loc["lbo", "median_ratio"] == pytest.approx(1.0)
    # ranks x: 1, 3, 1, 2; y: 3, 1, 3, 1; lbo: 2, 2, 2, 3
    assert by.loc["x", "mean_rank"] == pytest.approx(7 / 4)
    assert by.loc["y", "mean_rank"] == pytest.approx(2.0)
    assert by.loc["lbo", "mean_rank"] == pytest.approx(9 / 4)
    assert (by.loc["x", "wins"], by.loc["y", "wins"], by.loc["lbo", "wins"]) == (2, 2, 0)
    assert list(board["method"]) == ["x", "y", "lbo"]
    assert by.loc["lbo", "median_ratio_lo"] == by.loc["lbo", "median_ratio_hi"] == 1.0


def test_bootstrap_intervals_are_seeded_and_bracket_the_estimate():
    rng = np.random.default_rng(7)
    errors = {f"m{i}": {"lbo": 1.0, "x": float(rng.lognormal(-0.2, 0.3)),
                        "y": float(rng.lognormal(0.1, 0.5))} for i in range(25)}
    rows = synthetic(errors)
    first = leaderboard.board(rows, ["lbo", "x", "y"], n_boot=500, seed=3)
    again = leaderboard.board(rows, ["lbo", "x", "y"], n_boot=500, seed=3)
    other = leaderboard.board(rows, ["lbo", "x", "y"], n_boot=500, seed=4)
    pd.testing.assert_frame_equal(first, again)
    assert not np.allclose(first["median_ratio_lo"], other["median_ratio_lo"])
    for _, r in first.iterrows():
        assert r["median_ratio_lo"] <= r["median_ratio"] <= r["median_ratio_hi"]
        assert r["mean_rank_lo"] <= r["mean_rank"] <= r["mean_rank_hi"]
    x = first.set_index("method").loc["x"]
    # the median of 25 lognormal(-0.2, 0.3) ratios: its 95 % interval is about ±0.15 wide
    assert 0.05 < x["median_ratio_hi"] - x["median_ratio_lo"] < 0.5
    same = synthetic({f"m{i}": {"lbo": 2.0, "x": 1.0} for i in range(6)})
    flat = leaderboard.board(same, ["lbo", "x"], n_boot=100).set_index("method").loc["x"]
    assert flat["median_ratio_lo"] == flat["median_ratio_hi"] == 0.5


def test_failed_and_skipped_rows_are_kept_and_not_ranked():
    status = {("b", "x"): "failed", ("c", "y"): "skipped"}
    rows = synthetic(ERRORS, status)
    by = leaderboard.board(rows, ["lbo", "x", "y"], n_boot=100).set_index("method")
    assert (by.loc["x", "n_ok"], by.loc["x", "n_failed"], by.loc["x", "n_skipped"]) == (3, 1, 0)
    assert (by.loc["y", "n_ok"], by.loc["y", "n_skipped"]) == (3, 1)
    # x on a, c, d: ratios 0.5, 0.8, 0.5; ranks among the ok methods: a 1, c 1 (y skipped), d 2
    assert by.loc["x", "median_ratio"] == pytest.approx(0.5)
    assert by.loc["x", "mean_rank"] == pytest.approx(4 / 3)
    # b: x failed, so y (1.0) beats lbo (2.0) and wins; y wins b and d
    assert by.loc["y", "wins"] == 2 and by.loc["x", "wins"] == 2
    per_mesh = leaderboard.per_mesh(rows, leaderboard.best_projections(rows))
    kept = per_mesh[per_mesh["status"] != "ok"].set_index(["mesh", "method"])
    assert set(kept.index) == {("b", "x"), ("c", "y")}
    assert kept.loc[("b", "x"), "reason"] == "failed on purpose"
    assert len(per_mesh) == 12 - 2 + 2


def test_best_projection_is_chosen_per_method_and_measure():
    rows = synthetic(ERRORS)
    other = rows.assign(projection="area-optimal",
                        mse=rows["mse"] * np.where(rows["method"] == "x", 0.5, 2.0))
    both = pd.concat([rows, other], ignore_index=True)
    best = leaderboard.best_projections(both)
    assert best == {("lbo", "area"): "metric", ("x", "area"): "area-optimal",
                    ("y", "area"): "metric"}
    by = leaderboard.board(both, ["lbo", "x", "y"], n_boot=50).set_index("method")
    assert by.loc["x", "median_ratio"] == pytest.approx(0.325)
    assert by.loc["x", "projection"] == "area-optimal"


def test_boards_cut_by_category_and_markdown():
    rows = synthetic(ERRORS)
    frame = leaderboard.boards(rows, ["lbo", "x", "y"], {"two": ["a", "c"], "none": ["zz"]},
                              n_boot=50)
    assert list(dict.fromkeys(frame["category"])) == ["all", "two"]
    two = frame[frame["category"] == "two"].set_index("method")
    assert two.loc["x", "median_ratio"] == pytest.approx(0.65) and two.loc["x", "wins"] == 2
    text = leaderboard.markdown(frame, {"x": "method X"})
    assert "### two: area, k = 10% of n (2 meshes; error relative to lbo)" in text
    assert "| method X | metric | 2 / 0 / 0 | 0.650 \\[" in text  # cells escaped (io)


def test_a_cut_cluster_is_counted_and_listed():
    rows = synthetic(ERRORS).assign(cluster_cut=False, k_cluster_end=None)
    cut = (rows["mesh"] == "b") & (rows["method"] == "y")
    rows.loc[cut, ["cluster_cut", "k_cluster_end"]] = [True, 12]
    by = leaderboard.board(rows, ["lbo", "x", "y"], n_boot=20).set_index("method")
    assert (by.loc["y", "n_cut"], by.loc["x", "n_cut"]) == (1, 0)
    per_mesh = leaderboard.per_mesh(rows, leaderboard.best_projections(rows))
    assert per_mesh.loc[per_mesh["cluster_cut"] == True, ["mesh", "k_cluster_end"]  # noqa: E712
                        ].values.tolist() == [["b", 12]]


# --------------------------------------------------------------------------- the job


def test_bench_job_rows_levels_and_errors(tmp_path):
    request = RunRequest.create("procedural:bumpy-sphere:3", "lbo", 60, k_fraction=0.08,
                                k_min=10, conventions="principled", label="lbo",
                                mesh_label="s3").to_dict()
    frame = bench_job(request, [0.02, 0.08], 10, ["area-optimal"], ["frobenius"],
                      tmp_path / "rows.csv", tmp_path / "err.npz")
    assert list(frame.columns) == BENCH_COLUMNS
    assert set(frame["status"]) == {"ok"} and set(frame["k"]) == {13, 51}  # 642 vertices
    assert len(frame) == 2 * 2 * 2  # levels × projections × measures
    assert dict(zip(frame["k"], frame["level"], strict=True)) == {13: 0.02, 51: 0.08}
    stored = np.load(tmp_path / "err.npz")
    assert stored["vertex_error"].shape == (642,) and int(stored["k"]) == 51
    assert "reconstructed" not in stored
    metric = frame[(frame["projection"] == "metric") & (frame["measure"] == "area")]
    assert metric["mse"].is_monotonic_decreasing  # more terms, less error (a prefix)
    # clipped levels share one k, and each level still has its rows (every mesh in every board)
    clipped = bench_job(request, [0.01, 0.02, 0.08], 13, [], [], tmp_path / "c.csv",
                        tmp_path / "c.npz")
    assert clipped.groupby("level")["k"].first().to_dict() == {0.01: 13, 0.02: 13, 0.08: 51}
    assert len(clipped) == 3  # one projection and one measure each


def test_bench_job_turns_errors_and_declines_into_rows(tmp_path, monkeypatch):
    request = RunRequest.create("procedural:bumpy-sphere:2", "lbo", 500, k_fraction=0.5,
                                k_min=20, label="lbo", mesh_label="bad").to_dict()
    request["mesh"] = "no-such-mesh-anywhere"
    frame = bench_job(request, [0.5], 20, [], [], tmp_path / "r.csv", tmp_path / "e.npz")
    assert len(frame) == 1 and frame["status"].iloc[0] == "failed"
    assert "no-such-mesh-anywhere" in frame["reason"].iloc[0]
    assert "\n" not in frame["reason"].iloc[0]
    assert str(np.load(tmp_path / "e.npz")["status"]) == "failed"

    from shaperep import registry

    real = registry.get("lbo")

    class Declining:
        def __getattr__(self, name):
            return getattr(real, name)

        def skip_reason(self, mesh, **params):
            return f"{mesh.n_vertices} vertices is too few" if mesh.n_vertices < 200 else None

    monkeypatch.setattr("shaperep.harness.benchmark.job.registry.get", lambda name: Declining())
    request = RunRequest.create("procedural:bumpy-sphere:2", "lbo", 500, k_fraction=0.5,
                                k_min=20, label="lbo", mesh_label="small").to_dict()
    frame = bench_job(request, [0.5], 20, [], [], tmp_path / "s.csv", tmp_path / "s.npz")
    assert frame[["status", "reason"]].values.tolist() == [["skipped",
                                                            "162 vertices is too few"]]
    assert pd.read_csv(tmp_path / "s.csv")["status"].tolist() == ["skipped"]


def test_a_fitted_method_declines_a_mesh_above_its_max_vertices(tmp_path, sphere3):
    """config/benchmark.yaml bounds the fits' cost with max_vertices: a larger mesh is one
    skipped row with the reason, before any fit; 0 (the default) declines nothing."""
    from shaperep import registry

    request = RunRequest.create("procedural:bumpy-sphere:3", "hamiltonian", 60,
                                params={"max_vertices": 600}, k_fraction=0.08, k_min=10,
                                label="hamiltonian", mesh_label="s3").to_dict()
    frame = bench_job(request, [0.08], 10, [], [], tmp_path / "h.csv", tmp_path / "h.npz")
    assert frame[["status", "reason"]].values.tolist() == [
        ["skipped", "642 vertices > max_vertices = 600 (the configured cost bound of this fit)"]]
    limited = [m for m in registry.registry().values()
               if "max_vertices" in {p.name for p in m.parameters}]
    assert len(limited) == 3 and all(m.fitted for m in limited)  # the three expensive fits
    for method in limited:
        assert method.skip_reason(sphere3) is None  # the default, 0: every mesh
        assert method.skip_reason(sphere3, max_vertices=642) is None  # n ≤ max_vertices
        assert "642 vertices" in method.skip_reason(sphere3, max_vertices=641)


# --------------------------------------------------------------------------- workflow


def test_benchmark_config_is_schema_valid_and_complete():
    from snakemake.utils import validate

    for name in ("benchmark.yaml",):  # config.yaml names it; running it takes hours
        config = yaml.safe_load((REPO / "config" / name).read_text())
        validate(config, str(REPO / "workflow" / "schemas" / "config.schema.yaml"))
        spec = config["collections"]["real35"]
        assert len(spec["meshes"]) == 35 and set(spec["meshes"]) <= set(catalog.registry())
        # k capped at 100 and the reduced α search: the cost goal (docs/benchmark.md)
        assert spec["k"] == {"fraction": 0.10, "min": 20, "max": 100}
        assert config["alpha_search"] == {"xtol": 0.02, "anchors": 3, "refines": 1}
        assert config["benchmark"]["levels"] == [0.01, 0.03, 0.10]
    bench = yaml.safe_load((REPO / "config" / "benchmark.yaml").read_text())
    from shaperep import registry

    assert set(bench["methods"]) == set(registry.names())  # every registered method
    assert {"area", "frobenius"} <= set(bench["measures"])


def copy_workflow(target: Path) -> Path:
    (target / "Snakefile").write_text((REPO / "Snakefile").read_text())
    shutil.copytree(REPO / "workflow", target / "workflow")
    shutil.copytree(REPO / "config", target / "config")
    return target


def test_benchmark_dry_run_plans_one_job_per_mesh_and_method(tmp_path):
    cwd = copy_workflow(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--quiet", "rules",
                           "--configfile", "config/benchmark.yaml"], cwd=cwd,
                          capture_output=True, text=True, timeout=600, env=os.environ)
    assert proc.returncode == 0, proc.stderr[-2000:]
    counts = dict(line.split()[:2] for line in proc.stdout.splitlines()
                  if len(line.split()) == 2 and line.split()[0].startswith("bench_")
                  and line.split()[1].isdigit())
    n_methods = len(yaml.safe_load((REPO / "config" / "benchmark.yaml").read_text())["methods"])
    assert counts == {"bench_job": str(35 * n_methods), "bench_gallery": "35",
                      "bench_interactive": "3",
                      "bench_tables": "1", "bench_figures": "1", "bench_page": "1"}, proc.stdout



@pytest.fixture(scope="module")
def page_file(tmp_path_factory, sphere3):
    """The static page from a synthetic board, real figures, a gallery and a viewer of a
    642-vertex sphere (lbo and the graph Laplacian at k = 30)."""
    from shaperep.harness.benchmark import gather
    from shaperep.harness.figures.benchmark import cost_figure, gallery_figure, rank_figure
    from shaperep.harness.interactive import reconstruction_page
    from shaperep.harness.run import solve
    from shaperep.spectral.projection import Projector

    folder = tmp_path_factory.mktemp("bench-page")
    (folder / "figures").mkdir()
    rows = synthetic(ERRORS, {("b", "x"): "failed"})
    frame = leaderboard.boards(rows, ["lbo", "x", "y"], {"two": ["a", "c"]}, n_boot=50)
    frame.to_csv(folder / "leaderboard.csv", index=False)
    leaderboard.per_mesh(rows, leaderboard.best_projections(rows)).to_csv(
        folder / "meshes.csv", index=False)
    styles = {"x": {"label": "method X", "colour": "tab:red"}}
    figs = [folder / "figures" / "ranks.png", folder / "figures" / "cost.png"]
    rank_figure(frame, "area", 0.1, figs[0], folder / "r.pdf", folder / "r.txt", styles)
    points = pd.DataFrame({"mesh": list("abab"), "method": ["x", "x", "y", "y"],
                           "ratio": [0.5, 0.8, 2.0, 1.1], "seconds": [3.0, 5.0, 1.0, 2.0],
                           "max_rss": [150.0, 180.0, 120.0, 130.0]})
    cost_figure(points, "area", 0.1, figs[1], folder / "c.pdf", folder / "c.txt", styles)
    recons, panels = [], []
    for method in ("lbo", "graph-laplacian"):
        basis = solve(RunRequest.create("procedural:bumpy-sphere:3", method, 30), sphere3)
        r = Projector(sphere3, basis, "metric").reconstruct(30)
        recons.append((method, r.reconstructed, r.vertex_error, r.measure("area", sphere3)))
        panels.append({"method": method, "status": "ok", "k": 30,
                       "vertex_error": r.vertex_error, "mse": recons[-1][3]})
    panels.append({"method": "x", "status": "failed", "reason": "band(s) still fail"})
    gallery = folder / "gallery.png"
    gallery_figure(sphere3, panels, "area", gallery, folder / "g.pdf", folder / "g.txt", {})
    viewer = folder / "viewer.html"
    reconstruction_page(sphere3, recons, 30, "area", viewer)
    out = folder / "index.html"
    gather.page_job(str(folder / "leaderboard.csv"), str(folder / "meshes.csv"),
                        [str(f) for f in figs], [str(gallery)], [str(viewer)],
                        {"x": "method X"}, "test benchmark", str(out))
    return out


def test_page_has_every_table_figure_and_reason(page_file):
    text = page_file.read_text()
    assert text.count('<table class="board">') == 2  # all and two (one measure, one level)
    assert 'src="figures/ranks.png"' in text and 'src="viewer.html"' in text
    assert "failed on purpose" in text
    assert str(page_file.parent) not in text  # relative links only: the folder can be published


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
@needs_chromium
def test_page_renders_in_headless_chromium(page_file):
    with headless_page(page_file, 1200, 900) as (page, errors):
        page.locator("iframe").first.scroll_into_view_if_needed()
        frame = page.frame_locator("iframe").first
        frame.locator("#shaperep-mesh canvas").first.wait_for(timeout=60000)
        page.evaluate("() => Promise.all([...document.images].map(i => i.decode()))")
        widths = page.evaluate("() => [...document.images].map(i => i.naturalWidth)")
        rows = page.locator("table.board tr").count()
    assert errors == []
    assert len(widths) == 3 and min(widths) > 300  # ranks, cost, gallery: all decoded
    assert rows == 2 * (1 + 3)  # header + three methods, two boards


TINY = """# a 3-mesh benchmark config (the slow test's), in the config files' own form
conventions: principled
solver: null
measures: [area, frobenius]
projections: [metric, area-optimal]
methods: {graph-laplacian: {}, lbo: {}, interpolated: {alpha: auto}}
alpha_search: {xtol: 0.05}
collections:
  tiny: {meshes: [spot-low, fish-low, torus], k: {fraction: 0.03, min: 20, max: 60}}
benchmark:
  collection: tiny
  levels: [0.01, 0.03]
  bootstrap: {n: 200}
  interactive: {meshes: [spot-low], methods: [lbo, interpolated]}
  view: {elev: 15, azim: -60, vertical_axis: y}
"""


@pytest.mark.slow
def test_tiny_benchmark_run(tmp_path, mirror):
    """Three small real meshes, three methods: every output, one row set per (mesh, method).
    About 70 s on 2 cores at load ≈ 4, 200 s at load ≈ 12."""
    cwd = copy_workflow(tmp_path)
    (cwd / "tiny.yaml").write_text(TINY)
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--quiet",
                           "--configfile", "tiny.yaml"], cwd=cwd, capture_output=True,
                          text=True, timeout=1200, env=os.environ)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = cwd / "results" / "benchmark"
    scores = pd.read_csv(out / "scores.csv")
    assert set(scores["status"]) == {"ok"}
    assert scores.groupby(["mesh", "method"]).ngroups == 9
    spot = scores[(scores["mesh"] == "tiny--spot-low")]
    assert sorted(spot["k"].unique()) == [20, 25]  # 829 vertices: 1 % → 20 (floor), 3 % → 25
    assert (scores["job_seconds"] > 0).all() and (scores["job_max_rss"] > 0).all()
    assert (scores["job_cpu_seconds"] > 0).all()
    board = pd.read_csv(out / "leaderboard.csv")
    assert set(board["category"]) == {"all", "cartoon", "genus>0"}
    lbo = board[board["method"] == "lbo"]
    assert np.allclose(lbo["median_ratio"], 1.0)
    for name in ("index.html", "figures/ranks.png", "figures/cost.png",
                 "gallery/tiny--torus.png", "interactive/tiny--spot-low.html"):
        assert (out / name).stat().st_size > 1000, name
