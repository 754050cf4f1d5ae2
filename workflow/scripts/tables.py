"""Entry point of rule tables: the paper's tables from the score rows and α searches."""

from shaperep.harness import tables
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p, out = sm.params, sm.output
    tables.mse_table(list(sm.input.scores), p.k_of, out.mse)
    tables.mse_vs_k_table(list(sm.input.scores), out.mse_vs_k)
    tables.alpha_curves_table(list(sm.input.samples), list(sm.input.alpha), p.paper,
                              out.alpha_curves)
    poses = None
    if len(sm.input.gallop):
        poses = out.poses
        tables.poses_table(sm.input.gallop[0], poses)
    tables.paper_comparison_table(out.mse, poses, list(sm.input.alpha), p.paper, p.measure,
                                  p.projections, p.extra_projections, out.paper_comparison,
                                  beside=p.beside)
