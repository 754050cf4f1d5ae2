"""The workflow's plan: a schema-valid config turned into run requests, checked before any job.

:class:`WorkflowPlan` is built once when the Snakefile is parsed (``workflow/rules/common.smk``).
It resolves every (mesh, method) entry of the config into a
:class:`~shaperep.harness.request.RunRequest` — the convention bundle is resolved here, once —
and checks everything that can be known before a job runs, raising :class:`PlanError` with the
offending config key: method names against the registry (built-in and plug-ins), parameters
and α against each method's declarations, figure panels that name unconfigured meshes or
methods (or α curves of an unsearched method), ``paper`` entries whose k is not the mesh's k,
``mse_vs_k`` values above a mesh's k, the gallop's reference and k, the sensitivity sweep's
references, and (:mod:`~shaperep.harness.plan_checks`) every mesh spec and the invariance
view's poses. What needs the mesh (k ≤ number of vertices) fails its job with one line.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import Any

from shaperep import registry
from shaperep.errors import OptionError, ShapeRepError
from shaperep.geometry import catalog
from shaperep.harness.collections import expand
from shaperep.harness.plan_checks import check_cross_references
from shaperep.harness.request import RunRequest
from shaperep.harness.sensitivity import sensitivity_plan
from shaperep.method import fallback_colour

PRIORITY_MESH = 1000
"""Priority of the mesh jobs: cheap, and every other job waits for one."""
SOLVES_SEARCH = 8
"""Exact solves of an α search, for its priority (:data:`shaperep.spectral.alpha.MAX_REFINE`
+ 5 at most)."""
SOLVES_FIT = 30
"""Solve-equivalents of a fitted method's fit, for its priority (an order of magnitude:
tuned-conformal on the centaur took ≈ 70 basis solves' time in the paper run)."""


class PlanError(ShapeRepError):
    """A config that is schema-valid but names something that does not exist or cannot work."""


def alpha_tag(alpha: float | str | None) -> str:
    """File-name tag of an α: ``none`` (no α), ``opt`` (α search) or ``a0.3000`` (fixed)."""
    if alpha is None:
        return "none"
    if alpha == "auto":
        return "opt"
    return f"a{float(alpha):.4f}"


class WorkflowPlan:
    """Requests and file names of one workflow config (see the module docstring)."""

    def __init__(self, config: Mapping[str, Any]):
        self.config = config
        self.sensitivity = config.get("sensitivity") or {}
        self.meshes: dict[str, dict] = dict(config.get("meshes") or {})
        self.collections: dict[str, dict] = dict(config.get("collections") or {})
        self.collection_meshes: dict[str, dict] = {}
        for name, spec in self.collections.items():
            try:
                self.collection_meshes.update(expand(name, spec))
            except ShapeRepError as exc:
                raise PlanError(str(exc)) from None
        self.methods: dict[str, dict] = dict(config["methods"])
        self.all_meshes = {**self.sensitivity.get("meshes", {}), **self.collection_meshes,
                           **self.meshes}
        self.all_methods = {**self.sensitivity.get("methods", {}), **self.methods}
        self.gallop = config.get("gallop") or None
        self.figures: dict[str, dict] = dict(config.get("figures") or {})
        self.extra_projections = list(config.get("projections", []))
        self.extra_measures = list(config.get("measures", []))
        self._requests: dict[tuple[str, str, Any], RunRequest] = {}
        self._check_methods()
        if not self.all_meshes:
            raise PlanError("meshes: no mesh configured (give meshes or collections)")
        check_cross_references(config, self.meshes, self.all_meshes, PlanError)
        for mesh in self.meshes:
            for method in self.methods:
                self.request(mesh, method)
        self._check_collections()
        self._check_mse_vs_k()
        self._check_gallop()
        self._check_paper()
        self._check_figures()
        self.sensitivity_entries = (sensitivity_plan(self.sensitivity, config.get("paper", []))
                                    if self.sensitivity else [])
        self._check_sensitivity()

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
            if "eps" in self.config and "eps" in {p.name for p in plugin.parameters}:
                params.setdefault("eps", self.config["eps"])
            where = f"methods.{method}"
            try:
                self._requests[key] = RunRequest.create(
                    spec["source"], plugin.name, int(spec["k"]), params=params, alpha=alpha,
                    conventions=self.config["conventions"], solver=self.config.get("solver"),
                    threads=1,  # one engine worker per job: rules declare threads: 1
                    k_policy=self.config.get("k_policy", "keep"),
                    close_holes=bool(spec.get("close_holes", False)),
                    components=spec.get("components", "refuse"),
                    k_fraction=spec.get("k_fraction"), k_min=int(spec.get("k_min", 1)),
                    xtol=float(self.config.get("alpha_search", {}).get("xtol", 5e-3)),
                    label=method, mesh_label=mesh)
            except OptionError as exc:  # worded with the config's keys
                raise PlanError(f"{where} on mesh {mesh!r}: " + exc.worded({
                    "alpha": f"meshes.{mesh}.alpha.{method} / {where}.alpha",
                    "params": f"{where}.params", "k": f"meshes.{mesh}.k",
                    "xtol": "alpha_search.xtol", "k_policy": "k_policy"})) from None
            except ShapeRepError as exc:
                raise PlanError(f"{where} on mesh {mesh!r}: {exc}") from None
        return self._requests[key]

    def sweep_request(self, entry: Mapping[str, Any]) -> RunRequest:
        """The request of one sensitivity entry: its mesh and method at the quantity's α."""
        has_alpha = registry.get(self.registry_method(entry["method"])).has_alpha
        return self.request(entry["mesh"], entry["method"],
                            entry["alpha"] if has_alpha else None)

    def tag(self, mesh: str, method: str) -> str:
        return alpha_tag(self.request(mesh, method).method.alpha)

    def basis_path(self, mesh: str, method: str) -> str:
        return f"results/bases/{mesh}/{method}_{self.tag(mesh, method)}.npz"

    def searched(self) -> list[tuple[str, str]]:
        """(mesh, method) pairs with an α search, in config order."""
        return [(m, meth) for m in self.meshes for meth in self.methods
                if self.request(m, meth).method.searches_alpha]

    def priority(self, mesh: str, method: str, alpha: Any = "config") -> float:
        """Scheduling priority of the job solving (mesh, method): its expected work in units of
        10⁶ vertex·pairs (n·k per exact solve, :data:`SOLVES_SEARCH` solves for an α search,
        :data:`SOLVES_FIT` for a fitted method), so the longest jobs start first and both cores
        stay busy to the end. n: the registry's vertex count, else 10·k. Below
        :data:`PRIORITY_MESH`, the mesh jobs' priority (they unblock everything)."""
        request = self.request(mesh, method, alpha)
        entry, k = catalog.registry().get(request.mesh.spec), request.evaluation.k
        n = entry.vertices if entry is not None else 10 * k
        plugin = registry.get(request.method.name)
        solves = SOLVES_FIT if plugin.fitted else \
            SOLVES_SEARCH if request.method.searches_alpha else 1
        return min(solves * n * k / 1e6, PRIORITY_MESH - 1)

    def k_of(self, mesh: str) -> int:
        return int(self.all_meshes[mesh]["k"])

    def mse_vs_k(self, mesh: str) -> list[int]:
        """The k values scored for ``mesh`` (its own ``mse_vs_k``, else the global one)."""
        return [int(k) for k in self.all_meshes[mesh].get("mse_vs_k",
                                                          self.config.get("mse_vs_k", []))]

    def projection_of(self, method: str) -> str:
        """The resolved projection of a method key (it does not depend on the mesh)."""
        return self.request(next(iter(self.all_meshes)), method, None).evaluation.projection

    @cached_property
    def measure(self) -> str:
        """The resolved measure (the convention bundle's, the same for every request)."""
        first = self.request(next(iter(self.all_meshes)), next(iter(self.methods)))
        return first.evaluation.measure

    def paper_numbers(self, mesh: str) -> dict[str, float]:
        """{method key: the paper's number} of ``mesh`` (config ``paper``)."""
        return {p["method"]: float(p["mse"]) for p in self.config.get("paper", [])
                if p["mesh"] == mesh}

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

    # ------------------------------------------------------------------ checks

    def _check_collections(self) -> None:
        for name in self.collections:
            for method in self.collection_methods(name):
                if method not in self.methods:
                    raise PlanError(f"collections.{name}.methods: {method!r} is not in methods")
            clash = set(self.collection_members(name)) & set(self.meshes)
            if clash:
                raise PlanError(f"collections.{name}: mesh keys {sorted(clash)} clash with "
                                "meshes")
        for mesh, method in self.collection_pairs():
            self.request(mesh, method)

    def _check_methods(self) -> None:
        known = registry.names()
        for section, entries in (("methods", self.methods),
                                 ("sensitivity.methods", self.sensitivity.get("methods", {}))):
            for key, entry in entries.items():
                name = entry.get("method", key)
                if name not in known:
                    what = "does not name a registered method" if "method" in entry else \
                        "is not a registered method; a variant must say which one it runs " \
                        "(method: NAME)"
                    raise PlanError(f"{section}.{key}: {name!r} {what} (known: "
                                    f"{', '.join(known)}; see `shaperep methods`)")

    def _check_mse_vs_k(self) -> None:
        for mesh in self.meshes:
            too_big = [k for k in self.mse_vs_k(mesh) if k > self.k_of(mesh)]
            if too_big:
                where = f"meshes.{mesh}.mse_vs_k" if "mse_vs_k" in self.meshes[mesh] \
                    else "mse_vs_k"
                raise PlanError(f"{where}: {too_big} exceed meshes.{mesh}.k = "
                                f"{self.k_of(mesh)} (give {mesh} its own mse_vs_k)")

    def _check_paper(self) -> None:
        for i, entry in enumerate(self.config.get("paper", [])):
            where = f"paper[{i}]"
            mesh, method = entry["mesh"], entry["method"]
            if mesh == "gallop":
                if not self.gallop:
                    raise PlanError(f"{where}: mesh 'gallop' needs a gallop section")
                if method not in self.gallop["methods"]:
                    raise PlanError(f"{where}: {method!r} is not in gallop.methods")
                k = int(self.gallop["k"])
                if int(entry["k"]) != k:
                    raise PlanError(f"{where}: k = {entry['k']} but gallop.k = {k}")
                continue
            if mesh not in self.meshes:
                raise PlanError(f"{where}: mesh {mesh!r} is not in meshes "
                                f"({', '.join(self.meshes)})")
            if method not in self.methods:
                raise PlanError(f"{where}: method {method!r} is not in methods "
                                f"({', '.join(self.methods)})")
            if int(entry["k"]) != self.k_of(mesh):
                raise PlanError(f"{where}: k = {entry['k']} but meshes.{mesh}.k = "
                                f"{self.k_of(mesh)} (the paper's numbers are at the mesh's k)")
        for key, target in (self.config.get("beside_paper") or {}).items():
            for name in (key, target):
                if name not in self.methods:
                    raise PlanError(f"beside_paper: {name!r} is not in methods")

    def _check_gallop(self) -> None:
        if not self.gallop:
            return
        ref = self.gallop["reference"]
        if ref not in self.meshes:
            raise PlanError(f"gallop.reference: {ref!r} is not in meshes")
        for method in self.gallop["methods"]:
            if method not in self.methods:
                raise PlanError(f"gallop.methods: {method!r} is not in methods")
        if int(self.gallop["k"]) > self.k_of(ref):
            raise PlanError(f"gallop.k = {self.gallop['k']} exceeds meshes.{ref}.k = "
                            f"{self.k_of(ref)}")
        missing = [s for s in self.gallop["show"] if s not in self.gallop["poses"]]
        if missing:
            raise PlanError(f"gallop.show: {missing} are not in gallop.poses")

    def _check_figures(self) -> None:
        for fig, spec in self.figures.items():
            where = f"figures.{fig}"
            mesh = spec["mesh"]
            if mesh not in self.meshes:
                raise PlanError(f"{where}.mesh: {mesh!r} is not in meshes "
                                f"({', '.join(self.meshes)})")
            for panel in spec["panels"]:
                curve = panel.startswith("curve:")
                for method in (panel.split(":", 1)[1].split("+") if curve else [panel]):
                    if method not in self.methods:
                        raise PlanError(f"{where}.panels: {method!r} is not in methods "
                                        f"({', '.join(self.methods)})")
                    if curve and not self.request(mesh, method).method.searches_alpha:
                        raise PlanError(f"{where}.panels: {panel!r} draws the α curve of "
                                        f"{method!r}, which has no α search on {mesh!r} "
                                        "(alpha: auto)")

    def _check_sensitivity(self) -> None:
        for p in self.sensitivity_entries:
            where = f"sensitivity ({p['shape']}, {p['quantity']}, {p['choice']}: {p['setting']})"
            if p["mesh"] not in self.all_meshes:
                raise PlanError(f"{where}: mesh {p['mesh']!r} is not in meshes or "
                                "sensitivity.meshes")
            if p["method"] not in self.all_methods:
                raise PlanError(f"{where}: method {p['method']!r} is not in methods or "
                                "sensitivity.methods")
            self.sweep_request(p)

    # ------------------------------------------------------------------ figures

    def styles(self) -> dict[str, dict[str, str]]:
        """Label and colour of every method key, from its method's declaration; a variant
        key (another key for a registry method) gets its key in the label and its own
        colour."""
        out = {}
        for key in self.all_methods:
            method = registry.get(self.registry_method(key))
            if key == method.name:
                out[key] = {"label": method.display_label, "colour": method.display_colour}
            else:
                out[key] = {"label": f"{method.display_label} [{key}]",
                            "colour": fallback_colour(key)}
        return out

    def figure_panels(self, fig: str) -> list[dict[str, Any]]:
        """Panel descriptions for a figure: file paths of its bases / α-search outputs and
        each method's resolved projection."""
        spec = self.figures[fig]
        mesh = spec["mesh"]
        paper = {(p["mesh"], p["method"]): p for p in self.config.get("paper", [])}
        panels = []
        for item in spec["panels"]:
            if item.startswith("curve:"):
                curves = item.split(":", 1)[1].split("+")  # curve:A+B: α curves on one axes
                panels.append({"kind": "curve", "method": curves[0], "curves": [
                    {"method": method,
                     "samples": f"results/alpha/{mesh}/{method}.samples.csv",
                     "alpha": f"results/alpha/{mesh}/{method}.alpha.json",
                     "paper_alpha": paper.get((mesh, method), {}).get("alpha")}
                    for method in curves]})
            else:
                panels.append({"kind": "reconstruction", "method": item,
                               "basis": self.basis_path(mesh, item),
                               "projection": self.projection_of(item),
                               "paper": paper.get((mesh, item), {}).get("mse")})
        return panels

    def scale_methods(self, mesh: str) -> list[str]:
        """Methods drawn in any figure of ``mesh``: their errors set the mesh's colour scale,
        so all figures of one mesh share it."""
        drawn = {p for f in self.figures.values() if f["mesh"] == mesh for p in f["panels"]
                 if not p.startswith("curve:")}
        return [m for m in self.methods if m in drawn]

    def figure_inputs(self, fig: str) -> dict[str, str]:
        mesh = self.figures[fig]["mesh"]
        files = {"mesh": f"results/meshes/{mesh}.npz"}
        for i, method in enumerate(self.scale_methods(mesh)):
            files[f"scale{i}"] = self.basis_path(mesh, method)
        for i, p in enumerate(self.figure_panels(fig)):
            if "basis" in p:
                files[f"basis{i}"] = p["basis"]
            for j, curve in enumerate(p.get("curves", [])):
                files[f"samples{i}_{j}"] = curve["samples"]
                files[f"alpha{i}_{j}"] = curve["alpha"]
        return files

    def scale_projections(self, fig: str) -> list[str]:
        """Projections of the colour-scale bases of ``fig`` (inputs scale0, scale1, ...)."""
        return [self.projection_of(m) for m in self.scale_methods(self.figures[fig]["mesh"])]

    # ------------------------------------------------------------------ sensitivity

    def sweep_cases(self) -> list[tuple[str, str, str]]:
        """Distinct (mesh, method key, α tag) bases of the sweep, in plan order."""
        cases = [(p["mesh"], p["method"], alpha_tag(self.sweep_request(p).method.alpha))
                 for p in self.sensitivity_entries]
        return list(dict.fromkeys(cases))

    def sweep_projections(self) -> list[str]:
        """Projections scored for every sweep basis: the extra ones and any the sweep names."""
        named = [p["projection"] for p in self.sensitivity_entries if p["projection"]]
        return list(dict.fromkeys([*self.extra_projections, *named]))

    def sweep_normalisations(self) -> list[str]:
        return list(dict.fromkeys(["none", *(p["normalisation"]
                                             for p in self.sensitivity_entries)]))
