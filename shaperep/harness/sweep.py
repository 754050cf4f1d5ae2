"""The sensitivity sweep of a workflow plan (target ``sensitivity``): its cases, checked.

:class:`Sweep` takes the entries of :func:`shaperep.harness.sensitivity.sensitivity_plan` (one
per (quantity, choice, setting)) and turns each into the request of its basis — a configured
mesh or a ``sensitivity.meshes`` entry, a method key or a ``sensitivity.methods`` variant, α from
the quantity — and the file of its scores. A case whose basis is a configured (mesh, method)'s
reads that basis (the paper's bases are reused); any other case solves its own.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from shaperep import registry
from shaperep.harness.request import RunRequest
from shaperep.harness.sensitivity import sensitivity_plan


class Sweep:
    """The ``sensitivity`` section over a :class:`~shaperep.harness.plan.WorkflowPlan`."""

    def __init__(self, plan: Any, error: type[Exception]):
        self.plan = plan
        spec = plan.config.get("sensitivity") or {}
        self.entries = sensitivity_plan(spec, plan.paper) if spec else []
        for p in self.entries:
            where = f"sensitivity ({p['shape']}, {p['quantity']}, {p['choice']}: {p['setting']})"
            if p["mesh"] not in plan.all_meshes:
                raise error(f"{where}: mesh {p['mesh']!r} is not in meshes or "
                            "sensitivity.meshes")
            if p["method"] not in plan.all_methods:
                raise error(f"{where}: method {p['method']!r} is not in methods or "
                            "sensitivity.methods")
            self.request(p)

    def request(self, entry: Mapping[str, Any]) -> RunRequest:
        """The request of one entry: its mesh and method at the quantity's α."""
        has_alpha = registry.get(self.plan.registry_method(entry["method"])).has_alpha
        return self.plan.request(entry["mesh"], entry["method"],
                                 entry["alpha"] if has_alpha else None)

    def cases(self) -> list[tuple[str, str, str]]:
        """Distinct (mesh, method key, α tag) bases of the sweep, in plan order."""
        from shaperep.harness.plan import alpha_tag

        cases = [(p["mesh"], p["method"], alpha_tag(self.request(p).method.alpha))
                 for p in self.entries]
        return list(dict.fromkeys(cases))

    def score_files(self) -> list[str]:
        return [f"results/sensitivity/scores/{m}/{meth}_{tag}.csv"
                for m, meth, tag in self.cases()]

    def outputs(self) -> list[str]:
        return ["results/tables/sensitivity.csv",
                *(f"results/figures/sensitivity.{ext}" for ext in ("png", "pdf", "txt"))]

    def projections(self) -> list[str]:
        """Projections scored for every sweep basis: the extra ones and any the sweep names."""
        named = [p["projection"] for p in self.entries if p["projection"]]
        return list(dict.fromkeys([*self.plan.extra_projections, *named]))

    def normalisations(self) -> list[str]:
        return list(dict.fromkeys(["none", *(p["normalisation"] for p in self.entries)]))

    # ------------------------------------------------------------------ rule params

    def case_request(self, wildcards: Any) -> dict[str, Any]:
        """The request of the case (mesh, method, tag) of a ``sweep_case`` job."""
        from shaperep.harness.plan import tag_alpha

        return self.plan.request(wildcards.mesh, wildcards.method,
                                 tag_alpha(wildcards.tag)).to_dict()

    def case_inputs(self, wildcards: Any) -> dict[str, str]:
        """The mesh of a case and the configured basis it reuses (none when the case is no
        configured (mesh, method, α): it solves its own)."""
        mesh, method = wildcards.mesh, wildcards.method
        files = {"mesh": f"results/meshes/{mesh}.npz"}
        configured = mesh in self.plan.meshes and method in self.plan.methods
        if configured and self.plan.tag(mesh, method) == wildcards.tag:
            files["basis"] = self.plan.basis_path(mesh, method)
        return files
