"""Entry point of rule variant_score: one sweep basis under every projection/normalisation."""

from shaperep.harness.joblog import job_log
from shaperep.harness.sensitivity import variant_score_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    variant_score_job(sm.params.request, sm.input.mesh, sm.input.basis, sm.params.projections,
                      sm.params.normalisations, sm.output[0])
