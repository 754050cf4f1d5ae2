"""Entry point of rule sensitivity_figure: ratio to the paper per choice and shape."""

import pandas as pd

from shaperep.harness.figures import sensitivity_figure
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    sensitivity_figure(pd.read_csv(sm.input[0]), sm.output.png, sm.output.pdf,
                       sm.output.caption)
