"""Entry point of rule variant_score: one sweep basis under every projection/normalisation."""

from shaperep.experiments import job_log, measures_for, projections_for, variant_score_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    conventions = sm.params.conventions
    variant_score_job(sm.input.mesh, sm.input.basis, sm.wildcards.method,
                      sm.wildcards.mesh,
                      projections_for(sm.params.method, conventions, sm.params.projections),
                      measures_for(conventions, []), sm.params.normalisations, conventions,
                      sm.output[0])
