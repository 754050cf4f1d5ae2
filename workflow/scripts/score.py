"""Entry point of rule score: errors of one cached basis for every configured k."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import score_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    score_job(sm.params.request, sm.input.mesh, sm.input.basis, sm.params.ks,
              sm.params.projections, sm.params.measures, sm.output[0])
