"""The figures of a workflow plan: each configured figure's panels, inputs and colour scale,
and the methods' labels and colours (``figures:`` in the config, rule ``figure``).

A panel is a method's reconstruction (its basis and projection, the paper's number if any) or
``curve:A+B`` — the α curves of searched methods on one axes. All figures of one mesh share a
colour scale: the errors of every method drawn in any of them (:meth:`Panels.scale_methods`).
"""

from __future__ import annotations

from typing import Any

from shaperep import registry
from shaperep.method import fallback_colour


def curve_methods(panel: str) -> list[str] | None:
    """The methods of a ``curve:A+B`` panel (None for a reconstruction panel)."""
    return panel.split(":", 1)[1].split("+") if panel.startswith("curve:") else None


class Panels:
    """``figures:`` over a :class:`~shaperep.harness.plan.WorkflowPlan`, checked."""

    def __init__(self, plan: Any, error: type[Exception]):
        self.plan = plan
        self.figures: dict[str, dict] = dict(plan.config.get("figures") or {})
        for fig, spec in self.figures.items():
            where = f"figures.{fig}"
            mesh = spec["mesh"]
            if mesh not in plan.meshes:
                raise error(f"{where}.mesh: {mesh!r} is not in meshes "
                            f"({', '.join(plan.meshes)})")
            for panel in spec["panels"]:
                curves = curve_methods(panel)
                for method in curves or [panel]:
                    if method not in plan.methods:
                        raise error(f"{where}.panels: {method!r} is not in methods "
                                    f"({', '.join(plan.methods)})")
                    if curves and not plan.request(mesh, method).method.searches_alpha:
                        raise error(f"{where}.panels: {panel!r} draws the α curve of "
                                    f"{method!r}, which has no α search on {mesh!r} "
                                    "(alpha: auto)")

    def styles(self) -> dict[str, dict[str, str]]:
        """Label and colour of every method key, from its method's declaration; a variant
        key (another key for a registry method) gets its key in the label and its own
        colour."""
        out = {}
        for key in self.plan.all_methods:
            method = registry.get(self.plan.registry_method(key))
            if key == method.name:
                out[key] = {"label": method.display_label, "colour": method.display_colour}
            else:
                out[key] = {"label": f"{method.display_label} [{key}]",
                            "colour": fallback_colour(key)}
        return out

    def labels(self) -> dict[str, str]:
        return {key: style["label"] for key, style in self.styles().items()}

    def outputs(self) -> list[str]:
        return [f"results/figures/{fig}.{ext}" for fig in self.figures for ext in ("png", "pdf")]

    def panels(self, fig: str) -> list[dict[str, Any]]:
        """Panel descriptions for a figure: file paths of its bases / α-search outputs and
        each method's resolved projection."""
        spec = self.figures[fig]
        mesh = spec["mesh"]
        paper = {(p["mesh"], p["method"]): p for p in self.plan.paper}
        out = []
        for item in spec["panels"]:
            curves = curve_methods(item)
            if curves:
                out.append({"kind": "curve", "method": curves[0], "curves": [
                    {"method": method,
                     "samples": f"results/alpha/{mesh}/{method}.samples.csv",
                     "alpha": f"results/alpha/{mesh}/{method}.alpha.json",
                     "paper_alpha": paper.get((mesh, method), {}).get("alpha")}
                    for method in curves]})
            else:
                out.append({"kind": "reconstruction", "method": item,
                            "basis": self.plan.basis_path(mesh, item),
                            "projection": self.plan.projection_of(item),
                            "paper": paper.get((mesh, item), {}).get("mse")})
        return out

    def scale_methods(self, mesh: str) -> list[str]:
        """Methods drawn in any figure of ``mesh``: their errors set the mesh's colour scale,
        so all figures of one mesh share it."""
        drawn = {p for f in self.figures.values() if f["mesh"] == mesh for p in f["panels"]
                 if not curve_methods(p)}
        return [m for m in self.plan.methods if m in drawn]

    # ------------------------------------------------------------------ rule params

    def inputs(self, wildcards: Any) -> dict[str, str]:
        """Named inputs of the ``figure`` job: the mesh, the colour-scale bases (scale0, …),
        each panel's basis (basis0, …) or α-search files (samples0_0, alpha0_0, …)."""
        mesh = self.figures[wildcards.fig]["mesh"]
        files = {"mesh": f"results/meshes/{mesh}.npz"}
        for i, method in enumerate(self.scale_methods(mesh)):
            files[f"scale{i}"] = self.plan.basis_path(mesh, method)
        for i, p in enumerate(self.panels(wildcards.fig)):
            if "basis" in p:
                files[f"basis{i}"] = p["basis"]
            for j, curve in enumerate(p.get("curves", [])):
                files[f"samples{i}_{j}"] = curve["samples"]
                files[f"alpha{i}_{j}"] = curve["alpha"]
        return files

    def spec(self, wildcards: Any) -> dict[str, Any]:
        """What the ``figure`` job draws: its panels, the colour scale's projections, k, the
        mesh's view and the title."""
        fig = self.figures[wildcards.fig]
        mesh = self.plan.meshes[fig["mesh"]]
        return {"panels": self.panels(wildcards.fig),
                "scale_projections": [self.plan.projection_of(m)
                                      for m in self.scale_methods(fig["mesh"])],
                "k": int(mesh["k"]), "view": mesh.get("view", {}), "title": fig["title"]}
