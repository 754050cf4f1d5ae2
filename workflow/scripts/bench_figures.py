"""Entry point of rule bench_figures: the benchmark's rank and cost figures."""

from shaperep.harness.benchmark import gather
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p = sm.params
    gather.figures_job(sm.input.scores, sm.input.board, p.measure, p.level,
                           dict(sm.output.items()), p.styles)
