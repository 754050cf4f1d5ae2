"""Entry point of rule alpha_search: α*, the sampled (α, error) pairs, the basis at α*."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import alpha_search_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    alpha_search_job({**sm.params.request, "threads": sm.threads}, sm.input.mesh,
                     sm.output.samples, sm.output.alpha, sm.output.basis)
