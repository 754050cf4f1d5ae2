"""Entry point of rule bench_interactive: the benchmark's viewer of one mesh."""

from shaperep.harness.benchmark import gather
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p, spec = sm.params, sm.params.spec
    gather.interactive_job(sm.wildcards.mesh, spec["source"], spec["close_holes"],
                               spec["components"], p.methods, list(sm.input), p.measure,
                               p.labels, sm.output[0])
