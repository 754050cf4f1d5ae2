"""Entry point of rule gallop: every pose reconstructed with the reference pose's bases."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import gallop_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    gallop = sm.params.gallop
    bases = {m: getattr(sm.input, f"basis_{i}") for i, m in enumerate(gallop["methods"])}
    gallop_job(bases, sm.params.requests, gallop["poses"], gallop.get("close_holes", False),
               gallop["k"], sm.params.projections, sm.params.measures, sm.output[0])
