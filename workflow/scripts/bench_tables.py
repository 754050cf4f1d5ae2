"""Entry point of rule bench_tables: the benchmark's scores, leaderboards and mesh table."""

from shaperep.harness.benchmark import gather
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p, out = sm.params, sm.output
    gather.tables_job(list(sm.input), p.costs, p.methods, p.categories, p.labels,
                          p.bootstrap[0], p.bootstrap[1], out.scores, out.board, out.markdown,
                          out.meshes)
