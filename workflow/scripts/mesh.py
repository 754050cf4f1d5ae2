"""Entry point of rule mesh: load and validate one configured mesh."""

from shaperep.experiments import job_log, prepare_mesh

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    prepare_mesh(sm.params.source, sm.params.close_holes, sm.output[0], sm.wildcards.mesh)
