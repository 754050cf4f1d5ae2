"""Entry point of rule sweep_case: one sweep basis under every projection/normalisation."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import sweep_case_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    basis = dict(sm.input.items()).get("basis")  # None: the case solves its own basis
    sweep_case_job({**sm.params.request, "threads": sm.threads}, sm.input.mesh, basis,
                   sm.params.projections, sm.params.normalisations, sm.output[0])
