# Helpers shared by all stages: the plan (every request resolved and checked once, before any
# job: shaperep.harness.plan), wildcard constraints, file names and input functions.
# Config reaches jobs only through these functions and `params:`.

import sys

from shaperep.errors import ShapeRepError
from shaperep.harness.benchmark.plan import BenchmarkPlan
from shaperep.harness.plan import PRIORITY_MESH, WorkflowPlan

try:
    PLAN = WorkflowPlan(config)
    BENCH = BenchmarkPlan(PLAN, config.get("benchmark"))
except ShapeRepError as exc:
    sys.exit(f"shaperep: error: config: {exc}")

MESHES = list(PLAN.meshes)
METHODS = list(PLAN.methods)
GALLOP = PLAN.gallop
FIGURES = PLAN.figures
# the benchmark's collection runs its own jobs (benchmark.smk), not the leaderboard's
COLLECTIONS = [
    c for c in PLAN.collections if not BENCH.enabled or c != BENCH.collection
]
RATE_DISTORTION = config.get("rate_distortion") or {}
INVARIANCE = config.get("invariance") or {}
# The views of one (mesh, method) of `meshes:` are one `evaluate` job with its scores
# (views.smk), one process start instead of three; `score` (mse.smk) scores the others.
VIEW_OUTPUTS = {
    **({"rd": "results/rd/{mesh}/{method}.csv"} if RATE_DISTORTION else {}),
    **({"invariance": "results/invariance/{mesh}/{method}.csv"} if INVARIANCE else {}),
}
EVALUATED_MESHES = MESHES if VIEW_OUTPUTS else []
SCORED_MESHES = [m for m in PLAN.all_meshes if m not in EVALUATED_MESHES]


def _alternatives(names):
    """Regex alternation, longest first (so `lbo` does not shadow `lbo-barycentric`)."""
    return "|".join(sorted(names, key=len, reverse=True))


wildcard_constraints:
    mesh=_alternatives(PLAN.all_meshes),
    method=_alternatives(PLAN.all_methods),
    tag=r"none|a[0-9]\.[0-9]+",
    fig="|".join(FIGURES) or r"fig[0-9]+",
    collection=_alternatives(COLLECTIONS) or r"[a-z][a-z0-9-]*",


# --------------------------------------------------------------------------- requests


def tag_alpha(tag):
    return None if tag == "none" else float(tag[1:])


def basis_request(wildcards):
    """The request of a fixed-α basis job (the α in the file name)."""
    return PLAN.request(
        wildcards.mesh, wildcards.method, tag_alpha(wildcards.tag)
    ).to_dict()


def basis_priority(wildcards):
    """Longest jobs first (PLAN.priority: expected work of the solve or fit)."""
    return PLAN.priority(wildcards.mesh, wildcards.method, tag_alpha(wildcards.tag))


def search_priority(wildcards):
    return PLAN.priority(wildcards.mesh, wildcards.method)


def configured_request(wildcards):
    """The request of (mesh, method) as configured (α fixed, searched or none)."""
    return PLAN.request(wildcards.mesh, wildcards.method).to_dict()


def score_ks(wildcards):
    return PLAN.mse_vs_k(wildcards.mesh)


def basis_of(wildcards):
    return PLAN.basis_path(wildcards.mesh, wildcards.method)


def mesh_source(wildcards):
    return PLAN.all_meshes[wildcards.mesh]["source"]


def mesh_close_holes(wildcards):
    return bool(PLAN.all_meshes[wildcards.mesh].get("close_holes", False))


def mesh_components(wildcards):
    return PLAN.all_meshes[wildcards.mesh].get("components", "refuse")


# --------------------------------------------------------------------------- file lists


def score_files():
    return [f"results/scores/{m}/{meth}.csv" for m in MESHES for meth in METHODS]


def search_files(kind):
    suffix = {"samples": "samples.csv", "alpha": "alpha.json"}[kind]
    return [f"results/alpha/{m}/{meth}.{suffix}" for m, meth in PLAN.searched()]


def table_files():
    if not MESHES:
        return []
    names = ["mse", "mse_vs_k", "alpha_curves", "paper_comparison"]
    if GALLOP:
        names.append("poses")
    return [f"results/tables/{n}.csv" for n in names]


def figure_files():
    figs = list(FIGURES) + (["fig8"] if GALLOP else [])
    figs += [f"mse_vs_k_{m}" for m in MESHES]
    return [f"results/figures/{f}.{ext}" for f in figs for ext in ("png", "pdf")]


def view_files():
    """Score bars and interactive pages per mesh; rate–distortion and invariance when
    configured."""
    files = [
        f"results/figures/scores_{m}.{ext}" for m in MESHES for ext in ("png", "pdf")
    ]
    files += [f"results/interactive/{m}.html" for m in MESHES]
    if RATE_DISTORTION:
        files.append("results/tables/rate_distortion.csv")
        files += [
            f"results/figures/rate_distortion_{m}.{ext}"
            for m in MESHES
            for ext in ("png", "pdf")
        ]
    if INVARIANCE:
        files += ["results/tables/invariance.csv", "results/figures/invariance.png"]
    return files


def leaderboard_files():
    if not COLLECTIONS:
        return []
    files = ["results/tables/leaderboard.csv", "results/tables/leaderboard.md"]
    return files + [f"results/figures/leaderboard_{c}.png" for c in COLLECTIONS]


def all_outputs():
    return (
        table_files()
        + figure_files()
        + view_files()
        + leaderboard_files()
        + BENCH.outputs()
    )


# --------------------------------------------------------------------------- tables, figures


def mesh_sizes():
    return {m: PLAN.k_of(m) for m in MESHES}


def method_projections():
    return {m: PLAN.projection_of(m) for m in METHODS}


def method_styles():
    return PLAN.styles()


def method_labels():
    return {key: style["label"] for key, style in PLAN.styles().items()}


def paper_numbers(wildcards):
    """{method: the paper's number} for one mesh (in the conventions' measure)."""
    return PLAN.paper_numbers(wildcards.mesh)


def paper_methods(wildcards):
    return list(PLAN.paper_numbers(wildcards.mesh))


def codec_measures(wildcards):
    """The spectral rows' measures: the conventions' and the extra ones."""
    return list(dict.fromkeys([PLAN.measure, *PLAN.extra_measures]))


def rd_files():
    return [
        f"results/rd/{m}/{meth}.csv" for m in MESHES for meth in METHODS
    ] + codec_files()


def codec_files():
    """Draco's rate–distortion rows per mesh, when configured and DracoPy is installed
    (the optional codec extra); without it the figure has the spectral codes only."""
    from shaperep.spectral.codec import available

    if not RATE_DISTORTION.get("draco_bits") or not available():
        return []
    return [f"results/codec/{m}/draco.csv" for m in MESHES]


def invariance_files():
    return [f"results/invariance/{m}/{meth}.csv" for m in MESHES for meth in METHODS]


def mesh_k(wildcards):
    return PLAN.k_of(wildcards.mesh)


def interactive_panels(wildcards):
    """Every configured method's basis on the mesh, with its projection."""
    return [
        {
            "method": meth,
            "basis": PLAN.basis_path(wildcards.mesh, meth),
            "projection": PLAN.projection_of(meth),
        }
        for meth in METHODS
    ]


def interactive_inputs(wildcards):
    files = {"mesh": f"results/meshes/{wildcards.mesh}.npz"}
    for i, panel in enumerate(interactive_panels(wildcards)):
        files[f"basis{i}"] = panel["basis"]
    return files


def invariance_pose(wildcards):
    """A pose of the mesh (same connectivity), for the isometry row, if configured."""
    return (INVARIANCE.get("poses") or {}).get(wildcards.mesh)


def collection_files_by_name():
    return {
        name: [
            f"results/scores/{mesh}/{meth}.csv"
            for mesh in PLAN.collection_members(name)
            for meth in PLAN.collection_methods(name)
        ]
        for name in COLLECTIONS
    }


def collection_score_files():
    return [f for files in collection_files_by_name().values() for f in files]


def collection_inputs(wildcards):
    return collection_files_by_name()[wildcards.collection]


def collection_methods():
    return {name: PLAN.collection_methods(name) for name in COLLECTIONS}


def collection_sources():
    return {key: entry["source"] for key, entry in PLAN.collection_meshes.items()}


def gallop_bases(wildcards):
    """Named inputs basis_0, basis_1, ... in the order of gallop.methods."""
    return {
        f"basis_{i}": PLAN.basis_path(GALLOP["reference"], meth)
        for i, meth in enumerate(GALLOP["methods"])
    }


def gallop_requests():
    if not GALLOP:
        return {}
    return {
        meth: PLAN.request(GALLOP["reference"], meth).to_dict()
        for meth in GALLOP["methods"]
    }


def gallop_view():
    return PLAN.meshes[GALLOP["reference"]].get("view", {}) if GALLOP else {}


def figure_panels(wildcards):
    return PLAN.figure_panels(wildcards.fig)


def figure_inputs(wildcards):
    return PLAN.figure_inputs(wildcards.fig)


def figure_scale_projections(wildcards):
    return PLAN.scale_projections(wildcards.fig)


def figure_mesh_entry(wildcards):
    return PLAN.meshes[FIGURES[wildcards.fig]["mesh"]]


def figure_view(wildcards):
    return figure_mesh_entry(wildcards).get("view", {})


def figure_k(wildcards):
    return int(figure_mesh_entry(wildcards)["k"])


def figure_title(wildcards):
    return FIGURES[wildcards.fig]["title"]


# --------------------------------------------------------------------------- sensitivity


def sens_files():
    return [
        f"results/sensitivity/scores/{m}/{meth}_{tag}.csv"
        for m, meth, tag in PLAN.sweep_cases()
    ]


def sensitivity_outputs():
    return ["results/tables/sensitivity.csv"] + [
        f"results/figures/sensitivity.{ext}" for ext in ("png", "pdf")
    ]


# --------------------------------------------------------------------------- benchmark


def bench_request(wildcards):
    return PLAN.request(wildcards.mesh, wildcards.method).to_dict()


def bench_keep(wildcards):
    return BENCH.keeps_reconstruction(wildcards.mesh, wildcards.method)


def bench_rows():
    return [BENCH.job_rows(m, meth) for m, meth in BENCH.pairs()]


def bench_costs():
    return [BENCH.job_cost(m, meth) for m, meth in BENCH.pairs()]


def bench_mesh_rows(wildcards):
    return [BENCH.job_rows(wildcards.mesh, m) for m in BENCH.gallery_methods()]


def bench_mesh_errors(wildcards):
    return [BENCH.job_errors(wildcards.mesh, m) for m in BENCH.gallery_methods()]


def bench_viewer_errors(wildcards):
    return [BENCH.job_errors(wildcards.mesh, m) for m in BENCH.interactive_methods()]


def bench_view(wildcards):
    """The gallery's view of a mesh: benchmark.view, then its benchmark.views entry."""
    views = BENCH.spec.get("views") or {}
    return {**(BENCH.spec.get("view") or {}), **views.get(mesh_source(wildcards), {})}
