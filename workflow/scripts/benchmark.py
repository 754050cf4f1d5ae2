"""Entry point of the benchmark rules (workflow/rules/benchmark.smk)."""

from shaperep.harness.benchmark import gather as benchviews
from shaperep.harness.benchmark.job import bench_job
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    rule, p, out = sm.rule, sm.params, sm.output
    if rule == "bench_job":
        bench_job({**p.request, "threads": sm.threads}, p.levels, p.k_min, p.projections,
                  p.measures, out.rows, out.errors, keep_reconstruction=p.keep)
    elif rule == "bench_tables":
        benchviews.tables_job(list(sm.input), p.costs, p.methods, p.categories, p.labels,
                              p.bootstrap[0], p.bootstrap[1], out.scores, out.board,
                              out.markdown, out.meshes)
    elif rule == "bench_figures":
        benchviews.figures_job(sm.input.scores, sm.input.board, p.measure, p.level,
                               dict(out.items()), p.styles)
    elif rule == "bench_gallery":
        benchviews.gallery_job(sm.wildcards.mesh, p.source, p.close_holes, p.components,
                               p.methods, list(sm.input.rows), list(sm.input.errors),
                               p.measure, out.png, out.pdf, out.caption, p.styles, p.view)
    elif rule == "bench_interactive":
        benchviews.interactive_job(sm.wildcards.mesh, p.source, p.close_holes, p.components,
                                   p.methods, list(sm.input), p.measure, p.labels, out[0])
    elif rule == "bench_page":
        benchviews.page_job(sm.input.board, sm.input.meshes, list(sm.input.figures),
                            list(sm.input.gallery), list(sm.input.viewers), p.labels, p.title,
                            out[0])
    else:
        raise ValueError(f"no benchmark job for rule {rule}")
