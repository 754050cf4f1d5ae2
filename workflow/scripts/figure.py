"""Entry point of rule figure: reconstructions and α curves of one mesh (Figs 1–7)."""

from shaperep.conventions import get_conventions
from shaperep.experiments import job_log, read_mesh
from shaperep.figures import reconstruction_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    conv = get_conventions(sm.params.conventions)
    panels = [dict(p, projection=conv.projection_for(p["method"])) for p in sm.params.panels]
    reconstruction_figure(read_mesh(sm.input.mesh), panels, sm.params.k, conv.measure,
                          sm.params.view, sm.params.title, sm.output.png, sm.output.pdf,
                          sm.output.caption)
