"""Entry point of rule bench_job: one (mesh, method) of the benchmark at every k level."""

from shaperep.harness.benchmark.job import run_bench_job
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p, out = sm.params, sm.output
    run_bench_job({**p.request, "threads": sm.threads}, p.levels, p.k_min, p.projections,
                  p.measures, out.rows, out.errors, keep_reconstruction=p.keep)
