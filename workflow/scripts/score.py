"""Entry point of rule score: errors of one cached basis for every configured k."""

from shaperep.experiments import job_log, measures_for, projections_for, score_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    method, conventions = sm.wildcards.method, sm.params.conventions
    score_job(sm.input.mesh, sm.input.basis, method, sm.wildcards.mesh, sm.params.ks,
              projections_for(sm.params.method, conventions, sm.params.projections),
              measures_for(conventions, sm.params.measures), conventions, sm.output[0])
