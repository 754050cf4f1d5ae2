"""Entry point of rule gallop_figure: Fig 8, gallop poses reconstructed with one basis."""

import pandas as pd

from shaperep.geometry.sources import load_mesh
from shaperep.harness.figures import gallop_figure
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    gallop = sm.params.gallop
    close = gallop.get("close_holes", False)
    bases = {m: (getattr(sm.input, f"basis_{i}"), sm.params.projections[m])
             for i, m in enumerate(gallop["methods"])}
    shown = {p.replace("horse_gallop_", "pose "): load_mesh(p, close_holes=close)
             for p in gallop["show"]}
    gallop_figure(pd.read_csv(sm.input.poses), gallop["reference"], shown, bases, gallop["k"],
                  sm.params.measure, sm.params.view, sm.output.png, sm.output.pdf,
                  sm.output.caption, sm.params.styles)
