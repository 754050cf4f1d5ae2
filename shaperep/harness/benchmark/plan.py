"""The benchmark section of a workflow config, planned: which collection, its k levels, its
categories, the gallery and the interactive viewers, with every name checked before any job.

``benchmark: {collection, levels, categories, bootstrap, main, gallery, interactive}`` (see
``workflow/schemas/config.schema.yaml``) turns one collection of the plan into the benchmark:
each of its (mesh, method) pairs is one :func:`shaperep.harness.benchmark.job.bench_job` (instead
of the collection's ordinary basis and score jobs), gathered into the tables, figures and page
of :mod:`shaperep.harness.benchmark.gather` under ``results/benchmark/``.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from functools import cached_property
from importlib import resources
from typing import Any

from shaperep.errors import ShapeRepError

CATEGORY_NAMES = ("cad", "scan", "cartoon", "genus>0", "open")


def registry_categories() -> dict[str, list[str]]:
    """{registry mesh name: its categories} from ``shaperep/data/categories.csv``."""
    text = resources.files("shaperep").joinpath("data/categories.csv").read_text()
    lines = [line for line in text.splitlines() if line and not line.startswith("#")]
    out: dict[str, list[str]] = {}
    for row in csv.DictReader(lines):
        out.setdefault(row["mesh"], []).append(row["category"])
    return out


class BenchmarkPlan:
    """The ``benchmark`` section over a :class:`~shaperep.harness.plan.WorkflowPlan`."""

    def __init__(self, plan: Any, spec: Mapping[str, Any] | None):
        self.plan = plan
        self.spec = dict(spec or {})
        self.enabled = bool(self.spec)
        if not self.enabled:
            return
        self.collection = self.spec["collection"]
        if self.collection not in plan.collections:
            raise ShapeRepError(f"benchmark.collection: {self.collection!r} is not in "
                                f"collections ({', '.join(plan.collections) or 'none'})")
        k = plan.collections[self.collection]["k"]
        if not isinstance(k, Mapping):
            raise ShapeRepError(f"benchmark: collections.{self.collection}.k must be a rule "
                                "{fraction, min, max} (the levels are fractions of n)")
        self.levels = sorted(float(f) for f in self.spec.get("levels", [k["fraction"]]))
        if abs(self.levels[-1] - float(k["fraction"])) > 1e-12:
            raise ShapeRepError(f"benchmark.levels: the largest level {self.levels[-1]} must "
                                f"be collections.{self.collection}.k.fraction "
                                f"({k['fraction']}): one basis at the largest, prefixes for "
                                "the rest")
        self.k_min = int(k.get("min", 1))
        for key in ("gallery", "interactive"):
            for method in (self.spec.get(key) or {}).get("methods", []):
                if method not in self.methods:
                    raise ShapeRepError(f"benchmark.{key}.methods: {method!r} is not a "
                                        f"method of collections.{self.collection}")
        main = self.spec.get("main") or {}
        if main.get("level") is not None and float(main["level"]) not in self.levels:
            raise ShapeRepError(f"benchmark.main.level: {main['level']} is not in "
                                f"benchmark.levels {self.levels}")
        unknown = [m for m in (self.spec.get("interactive") or {}).get("meshes", [])
                   if m not in self.by_name]
        if unknown:
            raise ShapeRepError(f"benchmark.interactive.meshes: {unknown} are not meshes of "
                                f"collections.{self.collection}")

    # ------------------------------------------------------------------ members

    @cached_property
    def meshes(self) -> list[str]:
        return self.plan.collection_members(self.collection) if self.enabled else []

    @cached_property
    def methods(self) -> list[str]:
        return self.plan.collection_methods(self.collection) if self.enabled else []

    @cached_property
    def by_name(self) -> dict[str, str]:
        """{source spec (a registry name): mesh key}."""
        return {self.plan.all_meshes[m]["source"]: m for m in self.meshes}

    def pairs(self) -> list[tuple[str, str]]:
        return [(mesh, method) for mesh in self.meshes for method in self.methods]

    def categories(self) -> dict[str, list[str]]:
        """{category: mesh keys}: the config's ``categories`` mapping (category → source
        names), else the package's data file; categories with no member are left out."""
        given = self.spec.get("categories")
        if isinstance(given, Mapping):
            table = {c: list(names) for c, names in given.items()}
        else:
            table = {}
            for name, cats in registry_categories().items():
                for c in cats:
                    table.setdefault(c, []).append(name)
        out = {}
        for category, names in table.items():
            keys = [self.by_name[n] for n in names if n in self.by_name]
            if keys:
                out[category] = keys
        return out

    # ------------------------------------------------------------------ settings

    @property
    def measure(self) -> str:
        return (self.spec.get("main") or {}).get("measure") or self.plan.measure

    @property
    def level(self) -> float:
        return float((self.spec.get("main") or {}).get("level") or self.levels[-1])

    @property
    def bootstrap(self) -> tuple[int, int]:
        b = self.spec.get("bootstrap") or {}
        return int(b.get("n", 1000)), int(b.get("seed", 0))

    def gallery_methods(self) -> list[str]:
        return list((self.spec.get("gallery") or {}).get("methods") or self.methods)

    def interactive_meshes(self) -> list[str]:
        return [self.by_name[m] for m in (self.spec.get("interactive") or {}).get("meshes", [])]

    def interactive_methods(self) -> list[str]:
        return list((self.spec.get("interactive") or {}).get("methods") or self.methods)

    def keeps_reconstruction(self, mesh: str, method: str) -> bool:
        return mesh in self.interactive_meshes() and method in self.interactive_methods()

    # ------------------------------------------------------------------ files

    @staticmethod
    def job_rows(mesh: str, method: str) -> str:
        return f"results/benchmark/jobs/{mesh}/{method}.csv"

    @staticmethod
    def job_errors(mesh: str, method: str) -> str:
        return f"results/benchmark/jobs/{mesh}/{method}.npz"

    @staticmethod
    def job_cost(mesh: str, method: str) -> str:
        return f"results/benchmarks/benchmark/{mesh}/{method}.tsv"

    def figure_files(self) -> list[str]:
        return [f"results/benchmark/figures/{name}.png" for name in ("ranks", "cost")]

    def gallery_files(self) -> list[str]:
        return [f"results/benchmark/gallery/{mesh}.png" for mesh in self.meshes]

    def viewer_files(self) -> list[str]:
        return [f"results/benchmark/interactive/{mesh}.html"
                for mesh in self.interactive_meshes()]

    def rows(self) -> list[str]:
        return [self.job_rows(m, meth) for m, meth in self.pairs()]

    def costs(self) -> list[str]:
        return [self.job_cost(m, meth) for m, meth in self.pairs()]

    @property
    def title(self) -> str:
        return f"shaperep benchmark: {self.collection}"

    # ------------------------------------------------------------------ rule params
    # Each takes Snakemake's wildcards (any object with the attributes).

    def job_request(self, wildcards: Any) -> dict[str, Any]:
        return self.plan.request(wildcards.mesh, wildcards.method).to_dict()

    def job_priority(self, wildcards: Any) -> float:
        return self.plan.priority(wildcards.mesh, wildcards.method)

    def job_keep(self, wildcards: Any) -> bool:
        """Whether the job keeps its reconstruction (for an interactive viewer)."""
        return self.keeps_reconstruction(wildcards.mesh, wildcards.method)

    def mesh_rows(self, wildcards: Any) -> list[str]:
        return [self.job_rows(wildcards.mesh, m) for m in self.gallery_methods()]

    def mesh_errors(self, wildcards: Any) -> list[str]:
        return [self.job_errors(wildcards.mesh, m) for m in self.gallery_methods()]

    def viewer_errors(self, wildcards: Any) -> list[str]:
        return [self.job_errors(wildcards.mesh, m) for m in self.interactive_methods()]

    def view(self, wildcards: Any) -> dict[str, Any]:
        """The gallery's view of a mesh: benchmark.view, then its benchmark.views entry."""
        views = self.spec.get("views") or {}
        source = self.plan.all_meshes[wildcards.mesh]["source"]
        return {**(self.spec.get("view") or {}), **views.get(source, {})}

    def outputs(self) -> list[str]:
        if not self.enabled:
            return []
        tables = [f"results/benchmark/{n}" for n in ("scores.csv", "leaderboard.csv",
                                                     "leaderboard.md", "meshes.csv")]
        return [*tables, *self.figure_files(), *self.gallery_files(), *self.viewer_files(),
                "results/benchmark/index.html"]
