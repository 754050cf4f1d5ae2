"""Entry point of rule gallop_figure: Fig 8, gallop poses reconstructed with one basis."""

import pandas as pd

from shaperep.conventions import get_conventions
from shaperep.experiments import job_log
from shaperep.figures import gallop_figure
from shaperep.mesh import load_mesh

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    gallop, conv = sm.params.gallop, get_conventions(sm.params.conventions)
    close = gallop.get("close_holes", False)
    bases = {m: (getattr(sm.input, f"basis_{i}"), conv.projection_for(sm.params.registry[m]))
             for i, m in enumerate(gallop["methods"])}
    shown = {p.replace("horse_gallop_", "pose "): load_mesh(p, close_holes=close)
             for p in gallop["show"]}
    gallop_figure(pd.read_csv(sm.input.poses), gallop["reference"], shown, bases, gallop["k"],
                  conv.measure, sm.params.view, sm.output.png, sm.output.pdf,
                  sm.output.caption)
