"""The workflow's plan: a schema-valid config turned into run requests and file names, checked
before any job.

:class:`WorkflowPlan` is built once when the Snakefile is parsed (``workflow/rules/common.smk``)
and is the only reader of the config: the rules take their inputs and ``params`` from its
methods (those taking ``wildcards`` are called by Snakemake directly). It resolves every
(mesh, method) entry into a :class:`~shaperep.harness.request.RunRequest` — the convention
bundle is resolved here, once — with the schema's defaults
(:func:`~shaperep.harness.plan_checks.with_defaults`), and checks
everything that can be known before a job runs, raising :class:`PlanError` with the offending
config key: method names against the registry, parameters and α against each method's
declarations, ``paper`` entries, ``mse_vs_k``, the gallop and collections
(:mod:`~shaperep.harness.plan_checks`, with every mesh spec and the invariance poses), figure
panels (:mod:`~shaperep.harness.panels`) and the sensitivity sweep
(:mod:`~shaperep.harness.sweep`). What needs the mesh (k ≤ number of vertices) fails its job
with one line.

The jobs: one per (mesh, method) of ``meshes:`` (basis or α search, scores and views), one per
collection mesh (all its methods), then a job per kind of table or figure.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import Any

from shaperep import registry
from shaperep.errors import OptionError, ShapeRepError
from shaperep.harness import plan_checks
from shaperep.harness.collections import expand
from shaperep.harness.panels import Panels
from shaperep.harness.request import RunRequest
from shaperep.harness.schedule import PRIORITY_MESH, SOLVES_POSE, request_priority, work
from shaperep.harness.sweep import Sweep


class PlanError(ShapeRepError):
    """A config that is schema-valid but names something that does not exist or cannot work."""


def alpha_tag(alpha: float | str | None) -> str:
    """File-name tag of an α: ``none`` (no α), ``opt`` (α search) or ``a0.3000`` (fixed)."""
    if alpha is None:
        return "none"
    if alpha == "auto":
        return "opt"
    return f"a{float(alpha):.4f}"


def tag_alpha(tag: str) -> float | None:
    """The fixed α of a file-name tag (``none``: None)."""
    return None if tag == "none" else float(tag[1:])


class WorkflowPlan:
    """Requests, jobs and file names of one workflow config (see the module docstring)."""

    def __init__(self, config: Mapping[str, Any]):
        self.config = config = plan_checks.schema_defaults(config)
        sensitivity = config.get("sensitivity") or {}
        self.meshes: dict[str, dict] = dict(config.get("meshes") or {})
        self.collections: dict[str, dict] = dict(config.get("collections") or {})
        self.collection_meshes: dict[str, dict] = {}
        for name, spec in self.collections.items():
            try:
                self.collection_meshes.update(expand(name, spec))
            except ShapeRepError as exc:
                raise PlanError(str(exc)) from None
        self.methods: dict[str, dict] = dict(config["methods"])
        self.all_meshes = {**sensitivity.get("meshes", {}), **self.collection_meshes,
                           **self.meshes}
        self.all_methods = {**sensitivity.get("methods", {}), **self.methods}
        self.gallop = config.get("gallop") or None
        self.extra_projections = list(config["projections"])
        self.extra_measures = list(config["measures"])
        self.paper = list(config.get("paper", []))
        self.beside_paper = dict(config.get("beside_paper") or {})
        self.rate_distortion = config.get("rate_distortion") or {}
        self.invariance = config.get("invariance") or {}
        self._requests: dict[tuple[str, str, Any], RunRequest] = {}
        plan_checks.check_methods(self, PlanError)
        if not self.all_meshes:
            raise PlanError("meshes: no mesh configured (give meshes or collections)")
        plan_checks.check_cross_references(config, self.meshes, self.all_meshes, PlanError)
        for mesh in self.meshes:
            for method in self.methods:
                self.request(mesh, method)
        plan_checks.check_plan(self, PlanError)
        self.panels = Panels(self, PlanError)
        self.sweep = Sweep(self, PlanError)

    # ------------------------------------------------------------------ requests

    def registry_method(self, key: str) -> str:
        return self.all_methods[key].get("method", key)

    def alpha_spec(self, mesh: str, method: str) -> float | str | None:
        """The configured α of (mesh, method): the mesh's override, else the method's."""
        override = self.all_meshes[mesh].get("alpha", {})
        return override.get(method, self.all_methods[method].get("alpha"))

    def request(self, mesh: str, method: str, alpha: Any = "config") -> RunRequest:
        """The request of (mesh key, method key); ``alpha`` overrides the configured α
        (``None``: the method's default α, if it has one)."""
        alpha = self.alpha_spec(mesh, method) if alpha == "config" else alpha
        key = (mesh, method, alpha)
        if key not in self._requests:
            entry, spec = self.all_methods[method], self.all_meshes[mesh]
            plugin = registry.get(self.registry_method(method))
            params = dict(entry.get("params", {}))
            where = f"methods.{method}"
            try:
                self._requests[key] = RunRequest.create(
                    spec["source"], plugin.name, int(spec["k"]), params=params, alpha=alpha,
                    conventions=self.config["conventions"], solver=self.config.get("solver"),
                    threads=1,  # one engine worker per job: rules declare threads: 1
                    k_policy=self.config["k_policy"],
                    close_holes=bool(spec["close_holes"]), components=spec["components"],
                    k_fraction=spec.get("k_fraction"), k_min=int(spec.get("k_min", 1)),
                    xtol=float(self.config["alpha_search"]["xtol"]),
                    anchors=self.config["alpha_search"]["anchors"],
                    refines=self.config["alpha_search"]["refines"],
                    label=method, mesh_label=mesh)
            except OptionError as exc:  # worded with the config's keys
                raise PlanError(f"{where} on mesh {mesh!r}: " + exc.worded({
                    "alpha": f"meshes.{mesh}.alpha.{method} / {where}.alpha",
                    "params": f"{where}.params", "k": f"meshes.{mesh}.k",
                    "xtol": "alpha_search.xtol", "anchors": "alpha_search.anchors",
                    "refines": "alpha_search.refines", "k_policy": "k_policy"})) from None
            except ShapeRepError as exc:
                raise PlanError(f"{where} on mesh {mesh!r}: {exc}") from None
        return self._requests[key]

    def tag(self, mesh: str, method: str) -> str:
        return alpha_tag(self.request(mesh, method).method.alpha)

    def basis_path(self, mesh: str, method: str) -> str:
        return f"results/bases/{mesh}/{method}_{self.tag(mesh, method)}.npz"

    def case_path(self, kind: str, mesh: str, method: str) -> str:
        """A per-(mesh, method) output of ``meshes:``: ``scores``, ``rd`` or ``invariance``
        (named by the basis's α tag, as the basis)."""
        return f"results/{kind}/{mesh}/{method}_{self.tag(mesh, method)}.csv"

    def searched(self) -> list[tuple[str, str]]:
        """(mesh, method) pairs with an α search, in config order."""
        return [(m, meth) for m in self.meshes for meth in self.methods
                if self.request(m, meth).method.searches_alpha]

    def priority(self, mesh: str, method: str, alpha: Any = "config") -> float:
        """Scheduling priority of the job solving (mesh, method): its expected work
        (:func:`~shaperep.harness.schedule.request_priority`)."""
        return request_priority(self.request(mesh, method, alpha))

    def k_of(self, mesh: str) -> int:
        return int(self.all_meshes[mesh]["k"])

    def sizes(self) -> dict[str, int]:
        """{mesh of ``meshes:``: its k}."""
        return {m: self.k_of(m) for m in self.meshes}

    def mse_vs_k(self, mesh: str) -> list[int]:
        """The k values scored for ``mesh`` (its own ``mse_vs_k``, else the global one)."""
        return [int(k) for k in self.all_meshes[mesh].get("mse_vs_k",
                                                          self.config.get("mse_vs_k", []))]

    def projection_of(self, method: str) -> str:
        """The resolved projection of a method key (it does not depend on the mesh)."""
        return self.request(next(iter(self.all_meshes)), method, None).evaluation.projection

    def projections(self) -> dict[str, str]:
        return {m: self.projection_of(m) for m in self.methods}

    @cached_property
    def measure(self) -> str:
        """The resolved measure (the convention bundle's, the same for every request)."""
        first = self.request(next(iter(self.all_meshes)), next(iter(self.methods)))
        return first.evaluation.measure

    def measures(self) -> list[str]:
        """The rows' measures: the conventions' and the extra ones."""
        return list(dict.fromkeys([self.measure, *self.extra_measures]))

    def paper_numbers(self, mesh: str) -> dict[str, float]:
        """{method key: the paper's number} of ``mesh`` (config ``paper``)."""
        return {p["method"]: float(p["mse"]) for p in self.paper if p["mesh"] == mesh}

    def all_paper_numbers(self) -> dict[str, dict[str, float]]:
        return {m: self.paper_numbers(m) for m in self.meshes}

    def collection_methods(self, name: str) -> list[str]:
        """The method keys a collection runs (default: every configured method)."""
        return list(self.collections[name].get("methods") or self.methods)

    def collection_members(self, name: str) -> list[str]:
        return [key for key, entry in self.collection_meshes.items()
                if entry["collection"] == name]

    def collection_pairs(self) -> list[tuple[str, str]]:
        """(mesh, method) of every collection, in config order."""
        return [(mesh, method) for name in self.collections
                for mesh in self.collection_members(name)
                for method in self.collection_methods(name)]

    # ------------------------------------------------------------------ outputs

    def leaderboard_collections(self, benchmark: Any = None) -> list[str]:
        """The collections on the leaderboard: all but the benchmark's (``benchmark``: a
        :class:`~shaperep.harness.benchmark.plan.BenchmarkPlan`; its collection has its own
        jobs)."""
        bench = benchmark.collection if benchmark is not None and benchmark.enabled else None
        return [c for c in self.collections if c != bench]

    def collection_file(self, mesh: str) -> str:
        """The score rows of every method of one collection mesh (one job)."""
        return f"results/collections/{self.collection_meshes[mesh]['collection']}/{mesh}.csv"

    def view_outputs(self, tag: str = "{tag}") -> dict[str, str]:
        """The views a (mesh, method) job of ``meshes:`` writes beside its scores (file
        patterns; ``tag``: the α tag or its wildcard)."""
        kinds = [k for k, on in (("rd", self.rate_distortion), ("invariance", self.invariance))
                 if on]
        return {kind: f"results/{kind}/{{mesh}}/{{method}}_{tag}.csv" for kind in kinds}

    def case_files(self, kind: str) -> list[str]:
        return [self.case_path(kind, m, meth) for m in self.meshes for meth in self.methods]

    def search_files(self, kind: str) -> list[str]:
        suffix = {"samples": "samples.csv", "alpha": "alpha.json"}[kind]
        return [f"results/alpha/{m}/{meth}.{suffix}" for m, meth in self.searched()]

    def table_outputs(self) -> dict[str, str]:
        """The paper's tables (rule ``tables``), by name."""
        if not self.meshes:
            return {}
        names = ["mse", "mse_vs_k", "alpha_curves", "paper_comparison"]
        return {n: f"results/tables/{n}.csv" for n in names + (["poses"] if self.gallop
                                                                else [])}

    def figure_files(self, kind: str) -> dict[str, dict]:
        """{mesh: {png, pdf, caption}} of a per-mesh figure kind (``mse_vs_k``, ``scores``,
        ``rate_distortion``)."""
        return {m: {ext: f"results/figures/{kind}_{m}.{suffix}" for ext, suffix in
                    (("png", "png"), ("pdf", "pdf"), ("caption", "txt"))}
                for m in self.meshes}

    def codec_files(self) -> list[str]:
        """Draco's rate–distortion rows per mesh, when configured and DracoPy is importable (a
        dependency; an environment without it gets the spectral codes only)."""
        from shaperep.spectral.codec import available

        if not self.rate_distortion.get("draco_bits") or not available():
            return []
        return [f"results/codec/{m}/draco.csv" for m in self.meshes]

    def outputs(self, benchmark: Any = None) -> list[str]:
        """Every target of ``rule all``, the benchmark's (``benchmark``, a
        :class:`~shaperep.harness.benchmark.plan.BenchmarkPlan`) included."""
        files = list(self.table_outputs().values()) + self.panels.outputs()
        if self.gallop:
            files += ["results/figures/fig8.png", "results/figures/fig8.pdf"]
        for kind in ("mse_vs_k", "scores") + (("rate_distortion",) if self.rate_distortion
                                              else ()):
            files += [f[ext] for f in self.figure_files(kind).values() for ext in ("png",
                                                                                   "pdf")]
        files += [f"results/interactive/{m}.html" for m in self.meshes]
        if self.rate_distortion:
            files.append("results/tables/rate_distortion.csv")
        if self.invariance:
            files += ["results/tables/invariance.csv", "results/figures/invariance.png"]
        boards = self.leaderboard_collections(benchmark)
        if boards:
            files += ["results/tables/leaderboard.csv", "results/tables/leaderboard.md"]
            files += [f"results/figures/leaderboard_{c}.png" for c in boards]
        return files + (benchmark.outputs() if benchmark is not None else [])

    def board_files(self, benchmark: Any = None) -> dict[str, list[str]]:
        """{collection on the leaderboard: its meshes' score files}."""
        return {c: [self.collection_file(m) for m in self.collection_members(c)]
                for c in self.leaderboard_collections(benchmark)}

    def board_inputs(self, benchmark: Any = None) -> list[str]:
        return [f for files in self.board_files(benchmark).values() for f in files]

    def board_methods(self, benchmark: Any = None) -> dict[str, list[str]]:
        return {c: self.collection_methods(c) for c in self.leaderboard_collections(benchmark)}

    def board_figures(self, benchmark: Any = None) -> dict[str, dict[str, str]]:
        """{collection: {png, pdf, caption}} of the leaderboard's figures."""
        return {c: {ext: f"results/figures/leaderboard_{c}.{suffix}" for ext, suffix in
                    (("png", "png"), ("pdf", "pdf"), ("caption", "txt"))}
                for c in self.leaderboard_collections(benchmark)}

    def collection_sources(self) -> dict[str, str]:
        return {key: entry["source"] for key, entry in self.collection_meshes.items()}

    def paper_methods(self) -> dict[str, list[str]]:
        """{mesh: the methods the paper gives a number for} (highlighted in figures)."""
        return {m: list(self.paper_numbers(m)) for m in self.meshes}

    # ------------------------------------------------------------------ rule params
    # Each takes Snakemake's wildcards (any object with the attributes).

    def mesh_spec(self, wildcards: Any) -> dict[str, Any]:
        """How a job loads a mesh (``mesh``, ``collection_mesh``): source, close_holes,
        components."""
        entry = self.all_meshes[wildcards.mesh]
        return {"source": entry["source"], "close_holes": bool(entry["close_holes"]),
                "components": entry["components"]}

    def job_request(self, wildcards: Any) -> dict[str, Any]:
        """The request of a (mesh, method) job: at the α of its file-name tag, else as
        configured (α searched)."""
        tag = getattr(wildcards, "tag", None)
        alpha = "config" if tag is None else tag_alpha(tag)
        return self.request(wildcards.mesh, wildcards.method, alpha).to_dict()

    def job_priority(self, wildcards: Any) -> float:
        tag = getattr(wildcards, "tag", None)
        return self.priority(wildcards.mesh, wildcards.method,
                             "config" if tag is None else tag_alpha(tag))

    def job_ks(self, wildcards: Any) -> list[int]:
        return self.mse_vs_k(wildcards.mesh)

    def job_views(self, wildcards: Any) -> dict[str, Any]:
        """The views of a (mesh, method) job of ``meshes:``: rate–distortion's bits and band,
        invariance's k and the mesh's pose (for the isometry row), as configured."""
        views = {}
        if self.rate_distortion:
            views["rd"] = {key: self.rate_distortion[key] for key in ("bits", "band")}
        if self.invariance:
            pose = (self.invariance.get("poses") or {}).get(wildcards.mesh)
            views["invariance"] = {"k": int(self.invariance["k"]), "pose": pose}
        return views

    def collection_priority(self, wildcards: Any) -> float:
        """A collection mesh's job: the expected work of all its methods (:meth:`priority`)."""
        name = self.collection_meshes[wildcards.mesh]["collection"]
        work = sum(self.priority(wildcards.mesh, m) for m in self.collection_methods(name))
        return min(work, PRIORITY_MESH - 1)

    def collection_requests(self, wildcards: Any) -> dict[str, dict[str, Any]]:
        """{method key: request} of a collection mesh's job."""
        name = self.collection_meshes[wildcards.mesh]["collection"]
        return {m: self.request(wildcards.mesh, m).to_dict()
                for m in self.collection_methods(name)}

    def interactive_inputs(self, wildcards: Any) -> dict[str, str]:
        files = {"mesh": f"results/meshes/{wildcards.mesh}.npz"}
        for i, meth in enumerate(self.methods):
            files[f"basis{i}"] = self.basis_path(wildcards.mesh, meth)
        return files

    def interactive_panels(self, wildcards: Any) -> list[dict[str, str]]:
        """Every configured method's basis on the mesh, with its projection."""
        return [{"method": meth, "basis": self.basis_path(wildcards.mesh, meth),
                 "projection": self.projection_of(meth)} for meth in self.methods]

    def mesh_k(self, wildcards: Any) -> int:
        return self.k_of(wildcards.mesh)

    def gallop_bases(self, wildcards: Any = None) -> dict[str, str]:
        """Named inputs basis_0, basis_1, ... in the order of gallop.methods."""
        return {f"basis_{i}": self.basis_path(self.gallop["reference"], meth)
                for i, meth in enumerate(self.gallop["methods"])}

    def gallop_requests(self) -> dict[str, dict[str, Any]]:
        return {meth: self.request(self.gallop["reference"], meth).to_dict()
                for meth in self.gallop["methods"]} if self.gallop else {}

    def gallop_priority(self) -> float:
        """poses × bases × :data:`SOLVES_POSE` reference solves (the tables wait for it)."""
        g = self.gallop
        return work(self.request(g["reference"], g["methods"][0]),
                    len(g["poses"]) * len(g["methods"]) * SOLVES_POSE) if g else 0.0

    def gallop_view(self) -> dict[str, Any]:
        return self.meshes[self.gallop["reference"]].get("view", {}) if self.gallop else {}
