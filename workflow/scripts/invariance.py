"""Entry point of rule invariance: the invariance table and its figure."""

import pandas as pd

from shaperep.harness.figures import invariance_figure
from shaperep.harness.joblog import job_log
from shaperep.harness.view_jobs import read_all
from shaperep.io import write_csv

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    table = read_all(list(sm.input))
    write_csv(table, sm.output.table)
    table = pd.read_csv(sm.output.table)  # as a reader of the table sees it
    invariance_figure(table, sm.output.png, sm.output.pdf, sm.output.caption, sm.params.styles)
