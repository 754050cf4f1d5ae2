"""Entry point of the view rules (per (mesh, method): its scores, rate–distortion and
invariance; the leaderboard, tables and figures).

Matplotlib (``figures``) is imported by the figure rules only: the per-(mesh, method) jobs
start without it.
"""

import pandas as pd

from shaperep.harness import view_jobs as views
from shaperep.harness.joblog import job_log
from shaperep.io import write_csv

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    rule, p, out = sm.rule, sm.params, sm.output
    if rule.endswith("_figure"):
        from shaperep.harness import figures
    if rule == "evaluate":  # one (mesh, method): its scores and each view configured
        from shaperep.harness.jobs import score_job

        score_job(p.request, sm.input.mesh, sm.input.basis, p.ks, p.projections, p.measures,
                  out.score)
        names = set(out.keys())  # a Namedlist: `in out` would look among the paths
        if "rd" in names:
            views.rate_distortion_job(p.request, sm.input.mesh, sm.input.basis, p.ks, p.bits,
                                      p.measures, p.band, out.rd)
        if "invariance" in names:
            views.invariance_job({**p.request, "threads": sm.threads}, sm.input.mesh,
                                 sm.input.basis, p.k, p.pose, out.invariance)
    elif rule == "codec":
        views.codec_job(sm.input.mesh, sm.wildcards.mesh, p.bits, p.measures, out[0])
    elif rule in ("rate_distortion_table", "invariance_table"):
        write_csv(views.read_all(list(sm.input)), out[0])
    elif rule == "rate_distortion_figure":
        figures.rate_distortion_figure(pd.read_csv(sm.input[0]), sm.wildcards.mesh,
                                       p.measure, p.highlight, out.png, out.pdf, out.caption,
                                       p.styles)
    elif rule == "invariance_figure":
        figures.invariance_figure(pd.read_csv(sm.input[0]), out.png, out.pdf, out.caption,
                                  p.styles)
    elif rule == "score_bars_figure":
        figures.score_bars_figure(pd.read_csv(sm.input[0]), sm.wildcards.mesh, p.measure,
                                  p.projections, p.paper, out.png, out.pdf, out.caption,
                                  p.styles)
    elif rule == "interactive":
        from shaperep.geometry.mesh import Mesh
        from shaperep.harness.interactive import interactive_page

        interactive_page(Mesh.load(sm.input.mesh), p.panels, p.k, p.measure, p.labels, out[0])
    elif rule == "leaderboard":
        views.leaderboard_tables(p.files, p.methods, p.sources, p.labels, out.board,
                                 out.winners, out.markdown)
    elif rule == "leaderboard_figure":
        figures.leaderboard_figure(views.read_all(list(sm.input.scores)),
                                   pd.read_csv(sm.input.board), sm.wildcards.collection,
                                   out.png, out.pdf, out.caption, p.styles)
    else:
        raise ValueError(f"no view for rule {rule}")
