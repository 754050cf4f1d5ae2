"""Entry point of the table rules (one function of shaperep.harness.tables per rule)."""

from shaperep.harness import tables
from shaperep.harness.joblog import job_log

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    out = sm.output[0]
    if sm.rule == "mse_table":
        tables.mse_table(list(sm.input), sm.params.k_of, out)
    elif sm.rule == "mse_vs_k_table":
        tables.mse_vs_k_table(list(sm.input), out)
    elif sm.rule == "alpha_curves_table":
        tables.alpha_curves_table(list(sm.input.samples), list(sm.input.alpha),
                                  sm.params.paper, out)
    elif sm.rule == "poses_table":
        tables.poses_table(sm.input[0], out)
    elif sm.rule == "paper_comparison_table":
        poses = sm.input.poses[0] if len(sm.input.poses) else None
        tables.paper_comparison_table(sm.input.mse, poses, list(sm.input.alpha),
                                      sm.params.paper, sm.params.measure,
                                      sm.params.projections, sm.params.extra_projections, out,
                                      beside=sm.params.beside)
    elif sm.rule == "sensitivity_table":
        tables.sensitivity_table(list(sm.input), sm.params.plan, out)
    else:
        raise ValueError(f"no table for rule {sm.rule}")
