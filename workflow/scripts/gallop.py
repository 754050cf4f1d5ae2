"""Entry point of rule gallop: every pose reconstructed with the reference pose's bases."""

from shaperep.experiments import gallop_job, job_log, measures_for

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    gallop = sm.params.gallop
    bases = {m: getattr(sm.input, f"basis_{i}") for i, m in enumerate(gallop["methods"])}
    gallop_job(bases, gallop["poses"], gallop.get("close_holes", False), gallop["k"],
               sm.params.projections, measures_for(sm.params.conventions, sm.params.measures),
               sm.params.conventions, sm.output[0], registry=sm.params.registry)
