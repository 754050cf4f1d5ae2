# Helpers shared by all stages: names, wildcard constraints, file names and input functions.
# Config reaches jobs only through these functions and `params:`.

from shaperep.experiments import sensitivity_plan

MESHES = list(config["meshes"])
METHODS = list(config["methods"])
GALLOP = config.get("gallop") or None
FIGURES = config.get("figures") or {}
# The sensitivity sweep (the `sensitivity` target): its extra meshes and method variants are
# built by the same rules as the paper's, but only requested by the sweep.
SENSITIVITY = config.get("sensitivity") or {}
SENS_MESHES = SENSITIVITY.get("meshes", {})
SENS_METHODS = SENSITIVITY.get("methods", {})
ALL_MESHES = {**SENS_MESHES, **config["meshes"]}
ALL_METHODS = {**SENS_METHODS, **config["methods"]}
SENS_PLAN = (
    sensitivity_plan(SENSITIVITY, config.get("paper", [])) if SENSITIVITY else []
)


def _alternatives(names):
    """Regex alternation, longest first (so `lbo` does not shadow `lbo-barycentric`)."""
    return "|".join(sorted(names, key=len, reverse=True))


wildcard_constraints:
    mesh=_alternatives(ALL_MESHES),
    method=_alternatives(ALL_METHODS),
    tag=r"none|a[0-9]\.[0-9]+",
    fig="|".join(FIGURES) or r"fig[0-9]+",


def registry_method(key):
    """The registry method of a `methods` entry (or a sensitivity variant): `method`, else the
    key itself."""
    return ALL_METHODS[key].get("method", key)


def registry_of(wildcards):
    return registry_method(wildcards.method)


def registry_map(keys=None):
    """{method key: registry method} for ``keys`` (default: every configured key)."""
    return {
        key: registry_method(key) for key in (ALL_METHODS if keys is None else keys)
    }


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
    return int(ALL_MESHES[wildcards.mesh]["k"])


def tag_alpha(wildcards):
    return None if wildcards.tag == "none" else float(wildcards.tag[1:])


def method_params(wildcards):
    return ALL_METHODS[wildcards.method].get("params", {})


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
            # curve:A+B draws the α curves of A and B on one axes
            curves = item.split(":", 1)[1].split("+")
            panels.append(
                {
                    "kind": "curve",
                    "method": curves[0],
                    "curves": [
                        {
                            "method": method,
                            "registry": registry_method(method),
                            "samples": f"results/alpha/{mesh}/{method}.samples.csv",
                            "alpha": f"results/alpha/{mesh}/{method}.alpha.json",
                            "paper_alpha": paper.get((mesh, method), {}).get("alpha"),
                        }
                        for method in curves
                    ],
                }
            )
        else:
            panels.append(
                {
                    "kind": "reconstruction",
                    "method": item,
                    "registry": registry_method(item),
                    "basis": basis_path(mesh, item),
                    "paper": paper.get((mesh, item), {}).get("mse"),
                }
            )
    return panels


def scale_methods(mesh):
    """Methods drawn in any figure of ``mesh``: their errors set the mesh's colour scale, so
    all figures of one mesh share it."""
    drawn = [p for f in FIGURES.values() if f["mesh"] == mesh for p in f["panels"]]
    drawn = [p for p in drawn if not p.startswith("curve:")]
    return [m for m in METHODS if m in drawn]


def figure_scale_methods(wildcards):
    return registry_map(scale_methods(FIGURES[wildcards.fig]["mesh"]))


def figure_inputs(wildcards):
    mesh = FIGURES[wildcards.fig]["mesh"]
    files = {"mesh": f"results/meshes/{mesh}.npz"}
    for i, method in enumerate(scale_methods(mesh)):
        files[f"scale{i}"] = basis_path(mesh, method)
    for i, p in enumerate(figure_panels(wildcards.fig)):
        if "basis" in p:
            files[f"basis{i}"] = p["basis"]
        for j, curve in enumerate(p.get("curves", [])):
            files[f"samples{i}_{j}"] = curve["samples"]
            files[f"alpha{i}_{j}"] = curve["alpha"]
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
    return ALL_MESHES[wildcards.mesh]["source"]


def mesh_close_holes(wildcards):
    return bool(ALL_MESHES[wildcards.mesh].get("close_holes", False))


def mesh_view(wildcards):
    return ALL_MESHES[wildcards.mesh].get("view", {})


# --------------------------------------------------------------------------- sensitivity


def sens_tag(alpha):
    return "none" if alpha is None else f"a{float(alpha):.4f}"


def sens_cases():
    """Distinct (mesh, method key, α tag) bases of the sweep, in plan order."""
    cases = [(p["mesh"], p["method"], sens_tag(p["alpha"])) for p in SENS_PLAN]
    return list(dict.fromkeys(cases))


def sens_score_files():
    return [
        f"results/sensitivity/scores/{m}/{meth}_{tag}.csv"
        for m, meth, tag in sens_cases()
    ]


def sens_projections():
    """Projections scored for every sweep basis: the extra ones and any the sweep names."""
    named = [p["projection"] for p in SENS_PLAN if p["projection"]]
    return list(dict.fromkeys([*config.get("projections", []), *named]))


def sens_normalisations():
    return list(dict.fromkeys(["none", *(p["normalisation"] for p in SENS_PLAN)]))


def sensitivity_outputs():
    return ["results/tables/sensitivity.csv"] + [
        f"results/figures/sensitivity.{ext}" for ext in ("png", "pdf")
    ]


def figure_view(wildcards):
    return config["meshes"][FIGURES[wildcards.fig]["mesh"]].get("view", {})


def figure_k(wildcards):
    return int(config["meshes"][FIGURES[wildcards.fig]["mesh"]]["k"])


def figure_title(wildcards):
    return FIGURES[wildcards.fig]["title"]
