"""Entry point of rule interactive: every method's reconstruction of one mesh on one page."""

from shaperep.geometry.mesh import Mesh
from shaperep.harness.interactive import interactive_page
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p = sm.params
    interactive_page(Mesh.load(sm.input.mesh), p.panels, p.k, p.measure, p.labels,
                     sm.output[0])
