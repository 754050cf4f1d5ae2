"""Entry point of rules evaluate and alpha_search: one (mesh, method), its basis (a fixed α or
α searched), its scores and its views."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import evaluate_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    evaluate_job({**sm.params.request, "threads": sm.threads}, sm.input.mesh,
                 dict(sm.output.items()), sm.params.ks, sm.params.projections,
                 sm.params.measures, sm.params.views)
