"""Entry point of rule codec: Draco's rate and error at each quantisation level, one mesh."""

from shaperep.harness.joblog import job_log
from shaperep.harness.view_jobs import codec_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    codec_job(sm.input.mesh, sm.wildcards.mesh, sm.params.bits, sm.params.measures,
              sm.output[0])
