"""Entry point of rule mesh_figures: error vs k and every method's score at k, per mesh."""

import pandas as pd

from shaperep.harness.figures import mse_vs_k_figure, score_bars_figure
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p = sm.params
    by_k, at_k = pd.read_csv(sm.input.mse_vs_k), pd.read_csv(sm.input.mse)
    for mesh, f in p.mse_vs_k.items():
        mse_vs_k_figure(by_k, mesh, p.measure, p.projections, f["png"], f["pdf"],
                        f["caption"], p.styles)
    for mesh, f in p.scores.items():
        score_bars_figure(at_k, mesh, p.measure, p.projections, p.paper[mesh], f["png"],
                          f["pdf"], f["caption"], p.styles)
