# Helpers shared by all stages: names, wildcard constraints, file names and input functions.
# Config reaches jobs only through these functions and `params:`.

MESHES = list(config["meshes"])
METHODS = list(config["methods"])
GALLOP = config.get("gallop") or None
FIGURES = config.get("figures") or {}


wildcard_constraints:
    mesh="|".join(MESHES),
    method="|".join(METHODS),
    tag=r"none|a[0-9]\.[0-9]+",
    fig="|".join(FIGURES) or r"fig[0-9]+",


def alpha_spec(mesh, method):
    """α for (mesh, method): the mesh's override, else the method's (number, "auto", None)."""
    override = config["meshes"][mesh].get("alpha", {})
    return override.get(method, config["methods"][method].get("alpha"))


def alpha_tag(mesh, method):
    """File-name tag of the α: none (no α), opt (α search), or a0.3000 (fixed)."""
    spec = alpha_spec(mesh, method)
    if spec is None:
        return "none"
    if spec == "auto":
        return "opt"
    return f"a{float(spec):.4f}"


def basis_path(mesh, method):
    return f"results/bases/{mesh}/{method}_{alpha_tag(mesh, method)}.npz"


def searched():
    """(mesh, method) pairs with an α search."""
    return [
        (m, meth) for m in MESHES for meth in METHODS if alpha_tag(m, meth) == "opt"
    ]


def mesh_k(wildcards):
    return int(config["meshes"][wildcards.mesh]["k"])


def tag_alpha(wildcards):
    return None if wildcards.tag == "none" else float(wildcards.tag[1:])


def method_params(wildcards):
    return config["methods"][wildcards.method].get("params", {})


def basis_of(wildcards):
    return basis_path(wildcards.mesh, wildcards.method)


def score_files():
    return [f"results/scores/{m}/{meth}.csv" for m in MESHES for meth in METHODS]


def search_files(kind):
    suffix = {"samples": "samples.csv", "alpha": "alpha.json"}[kind]
    return [f"results/alpha/{m}/{meth}.{suffix}" for m, meth in searched()]


def mesh_sizes():
    return {m: int(spec["k"]) for m, spec in config["meshes"].items()}


def gallop_bases(wildcards):
    """Named inputs basis_0, basis_1, ... in the order of gallop.methods."""
    return {
        f"basis_{i}": basis_path(GALLOP["reference"], meth)
        for i, meth in enumerate(GALLOP["methods"])
    }


def figure_panels(fig):
    """Panel descriptions for a figure: file paths of its bases / α-search outputs."""
    spec = FIGURES[fig]
    mesh = spec["mesh"]
    paper = {(p["mesh"], p["method"]): p for p in config.get("paper", [])}
    panels = []
    for item in spec["panels"]:
        if item.startswith("curve:"):
            method = item.split(":", 1)[1]
            panels.append(
                {
                    "kind": "curve",
                    "method": method,
                    "samples": f"results/alpha/{mesh}/{method}.samples.csv",
                    "alpha": f"results/alpha/{mesh}/{method}.alpha.json",
                    "paper_alpha": paper.get((mesh, method), {}).get("alpha"),
                }
            )
        else:
            panels.append(
                {
                    "kind": "reconstruction",
                    "method": item,
                    "basis": basis_path(mesh, item),
                    "paper": paper.get((mesh, item), {}).get("mse"),
                }
            )
    return panels


def scale_methods(mesh):
    """Methods drawn in any figure of ``mesh``: their errors set the mesh's colour scale, so
    all figures of one mesh share it."""
    drawn = [p for f in FIGURES.values() if f["mesh"] == mesh for p in f["panels"]]
    return [m for m in METHODS if m in drawn]


def figure_scale_methods(wildcards):
    return scale_methods(FIGURES[wildcards.fig]["mesh"])


def figure_inputs(wildcards):
    mesh = FIGURES[wildcards.fig]["mesh"]
    files = {"mesh": f"results/meshes/{mesh}.npz"}
    for i, method in enumerate(scale_methods(mesh)):
        files[f"scale{i}"] = basis_path(mesh, method)
    for i, p in enumerate(figure_panels(wildcards.fig)):
        for key in ("basis", "samples", "alpha"):
            if key in p:
                files[f"{key}{i}"] = p[key]
    return files


def figure_params(wildcards):
    return figure_panels(wildcards.fig)


def figure_mesh_spec(wildcards):
    return config["meshes"][FIGURES[wildcards.fig]["mesh"]]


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


def mesh_source(wildcards):
    return config["meshes"][wildcards.mesh]["source"]


def mesh_close_holes(wildcards):
    return bool(config["meshes"][wildcards.mesh].get("close_holes", False))


def mesh_view(wildcards):
    return config["meshes"][wildcards.mesh].get("view", {})


def figure_view(wildcards):
    return config["meshes"][FIGURES[wildcards.fig]["mesh"]].get("view", {})


def figure_k(wildcards):
    return int(config["meshes"][FIGURES[wildcards.fig]["mesh"]]["k"])


def figure_title(wildcards):
    return FIGURES[wildcards.fig]["title"]
