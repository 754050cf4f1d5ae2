"""Entry point of rule mse_vs_k_figure: error vs k for one shape."""

import pandas as pd

from shaperep.harness.figures import mse_vs_k_figure
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    mse_vs_k_figure(pd.read_csv(sm.input[0]), sm.wildcards.mesh, sm.params.measure,
                    sm.params.projections, sm.output.png, sm.output.pdf, sm.output.caption,
                    sm.params.styles)
