"""Entry point of rule bench_page: the benchmark's static page."""

from shaperep.harness.benchmark import gather
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    i = sm.input
    gather.page_job(i.board, i.meshes, list(i.figures), list(i.gallery), list(i.viewers),
                        sm.params.labels, sm.params.title, sm.output[0])
