"""Entry point of rule sensitivity_summary: the sweep's table and its figure (ratio to the
paper per choice and shape)."""

import pandas as pd

from shaperep.harness.figures import sensitivity_figure
from shaperep.harness.joblog import job_log
from shaperep.harness.tables import sensitivity_table

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    sensitivity_table(list(sm.input), sm.params.entries, sm.output.table)
    sensitivity_figure(pd.read_csv(sm.output.table), sm.output.png, sm.output.pdf,
                       sm.output.caption)
