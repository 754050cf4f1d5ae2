"""Entry point of rule mse_vs_k_figure: error vs k for one shape."""

import pandas as pd

from shaperep.conventions import get_conventions
from shaperep.experiments import job_log
from shaperep.figures import mse_vs_k_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    conv = get_conventions(sm.params.conventions)
    table = pd.read_csv(sm.input[0])
    projections = {m: conv.projection_for(sm.params.registry.get(m, m))
                   for m in table["method"].unique()}
    mse_vs_k_figure(table, sm.wildcards.mesh, conv.measure, projections, sm.output.png,
                    sm.output.pdf, sm.output.caption)
