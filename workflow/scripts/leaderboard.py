"""Entry point of rule leaderboard: the board of every collection and a figure of each."""

import pandas as pd

from shaperep.harness.figures import leaderboard_figure
from shaperep.harness.joblog import job_log
from shaperep.harness.view_jobs import leaderboard_tables, read_all

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    p, out = sm.params, sm.output
    leaderboard_tables(p.files, p.methods, p.sources, p.labels, out.board, out.winners,
                       out.markdown)
    board = pd.read_csv(out.board)
    for collection, f in p.figures.items():
        leaderboard_figure(read_all(p.files[collection]), board, collection, f["png"],
                           f["pdf"], f["caption"], p.styles)
