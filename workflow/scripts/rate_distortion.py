"""Entry point of rule rate_distortion: the rate–distortion table and a figure per mesh."""

import pandas as pd

from shaperep.harness.figures import rate_distortion_figure
from shaperep.harness.joblog import job_log
from shaperep.harness.view_jobs import read_all
from shaperep.io import write_csv

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p = sm.params
    table = read_all([*sm.input.rows, *sm.input.codec])
    write_csv(table, sm.output.table)
    table = pd.read_csv(sm.output.table)  # as a reader of the table sees it
    for mesh, f in p.files.items():
        rate_distortion_figure(table, mesh, p.measure, p.highlight[mesh], f["png"], f["pdf"],
                               f["caption"], p.styles)
