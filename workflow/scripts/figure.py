"""Entry point of rule figure: reconstructions and α curves of one mesh (Figs 1–7).

The colour scale comes from the reconstructions of every method drawn in any figure of the mesh
(inputs scale0, …), so all figures of one mesh use the same scale.
"""

from shaperep.geometry.mesh import Mesh
from shaperep.harness.figures import error_scale, reconstruction_figure
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    spec = sm.params.spec
    mesh = Mesh.load(sm.input.mesh)
    panels = [dict(p) for p in spec["panels"]]
    for i, p in enumerate(panels):  # the α curves of one panel: file paths from the inputs
        p["curves"] = [dict(c, samples=getattr(sm.input, f"samples{i}_{j}"),
                            alpha=getattr(sm.input, f"alpha{i}_{j}"))
                       for j, c in enumerate(p.get("curves", []))]
    scale = [(getattr(sm.input, f"scale{i}"), projection)
             for i, projection in enumerate(spec["scale_projections"])]
    reconstruction_figure(mesh, panels, spec["k"], sm.params.measure, spec["view"],
                          spec["title"], sm.output.png, sm.output.pdf, sm.output.caption,
                          sm.params.styles, scale=error_scale(mesh, scale, spec["k"]))
