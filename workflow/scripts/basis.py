"""Entry point of rule basis: one eigenbasis of size k_max at a fixed α."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import basis_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    basis_job({**sm.params.request, "threads": sm.threads}, sm.input.mesh, sm.output.basis)
