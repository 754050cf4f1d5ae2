"""Entry point of rule figure: reconstructions and α curves of one mesh (Figs 1–7).

The colour scale comes from the reconstructions of every method drawn in any figure of the mesh
(inputs scale0, …), so all figures of one mesh use the same scale.
"""

from shaperep.conventions import get_conventions
from shaperep.experiments import job_log, read_mesh
from shaperep.figures import error_scale, reconstruction_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    conv = get_conventions(sm.params.conventions)
    mesh = read_mesh(sm.input.mesh)
    panels = [dict(p, projection=conv.projection_for(p.get("registry", p["method"])))
              for p in sm.params.panels]
    for i, p in enumerate(panels):  # the α curves of one panel: file paths from the inputs
        p["curves"] = [dict(c, samples=getattr(sm.input, f"samples{i}_{j}"),
                            alpha=getattr(sm.input, f"alpha{i}_{j}"))
                       for j, c in enumerate(p.get("curves", []))]
    scale = [(getattr(sm.input, f"scale{i}"), conv.projection_for(registry))
             for i, registry in enumerate(sm.params.methods.values())]
    reconstruction_figure(mesh, panels, sm.params.k, conv.measure, sm.params.view,
                          sm.params.title, sm.output.png, sm.output.pdf, sm.output.caption,
                          vmax=error_scale(mesh, scale, sm.params.k))
