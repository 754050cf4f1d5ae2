"""Entry point of rule mesh: load and validate one configured mesh."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import prepare_mesh

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    spec = sm.params.spec
    prepare_mesh(spec["source"], sm.output[0], sm.wildcards.mesh, spec["close_holes"],
                 spec["components"])
