# Helpers shared by all stages: the plan (every request resolved and checked once, before any
# job: shaperep.harness.plan), wildcard constraints, file names and input functions.
# Config reaches jobs only through these functions and `params:`.

import sys

from shaperep.errors import ShapeRepError
from shaperep.harness.plan import WorkflowPlan

try:
    PLAN = WorkflowPlan(config)
except ShapeRepError as exc:
    sys.exit(f"shaperep: error: config: {exc}")

MESHES = list(PLAN.meshes)
METHODS = list(PLAN.methods)
GALLOP = PLAN.gallop
FIGURES = PLAN.figures


def _alternatives(names):
    """Regex alternation, longest first (so `lbo` does not shadow `lbo-barycentric`)."""
    return "|".join(sorted(names, key=len, reverse=True))


wildcard_constraints:
    mesh=_alternatives(PLAN.all_meshes),
    method=_alternatives(PLAN.all_methods),
    tag=r"none|a[0-9]\.[0-9]+",
    fig="|".join(FIGURES) or r"fig[0-9]+",


# --------------------------------------------------------------------------- requests


def tag_alpha(tag):
    return None if tag == "none" else float(tag[1:])


def basis_request(wildcards):
    """The request of a fixed-α basis job (the α in the file name)."""
    return PLAN.request(
        wildcards.mesh, wildcards.method, tag_alpha(wildcards.tag)
    ).to_dict()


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
    names = ["mse", "mse_vs_k", "alpha_curves", "paper_comparison"]
    if GALLOP:
        names.append("poses")
    return [f"results/tables/{n}.csv" for n in names]


def figure_files():
    figs = list(FIGURES) + (["fig8"] if GALLOP else [])
    figs += [f"mse_vs_k_{m}" for m in MESHES]
    return [f"results/figures/{f}.{ext}" for f in figs for ext in ("png", "pdf")]


def all_outputs():
    return table_files() + figure_files()


# --------------------------------------------------------------------------- tables, figures


def mesh_sizes():
    return {m: PLAN.k_of(m) for m in MESHES}


def method_projections():
    return {m: PLAN.projection_of(m) for m in METHODS}


def method_styles():
    return PLAN.styles()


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
