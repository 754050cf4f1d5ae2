"""Entry point of rule bench_gallery: one mesh's reconstructions by every gallery method."""

from shaperep.harness.benchmark import gather
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p, out, spec = sm.params, sm.output, sm.params.spec
    gather.gallery_job(sm.wildcards.mesh, spec["source"], spec["close_holes"],
                           spec["components"], p.methods, list(sm.input.rows),
                           list(sm.input.errors), p.measure, out.png, out.pdf, out.caption,
                           p.styles, p.view)
