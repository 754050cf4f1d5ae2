"""Entry point of rule figure: reconstructions and α curves of one mesh (Figs 1–7).

The colour scale comes from the reconstructions of every method drawn in any figure of the mesh
(inputs scale0, …), so all figures of one mesh use the same scale.
"""

from shaperep.geometry.mesh import Mesh
from shaperep.harness.figures import error_scale, reconstruction_figure
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    mesh = Mesh.load(sm.input.mesh)
    panels = [dict(p) for p in sm.params.panels]
    for i, p in enumerate(panels):  # the α curves of one panel: file paths from the inputs
        p["curves"] = [dict(c, samples=getattr(sm.input, f"samples{i}_{j}"),
                            alpha=getattr(sm.input, f"alpha{i}_{j}"))
                       for j, c in enumerate(p.get("curves", []))]
    scale = [(getattr(sm.input, f"scale{i}"), projection)
             for i, projection in enumerate(sm.params.scale_projections)]
    reconstruction_figure(mesh, panels, sm.params.k, sm.params.measure, sm.params.view,
                          sm.params.title, sm.output.png, sm.output.pdf, sm.output.caption,
                          sm.params.styles, scale=error_scale(mesh, scale, sm.params.k))
