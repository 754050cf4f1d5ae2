# The workflow profile Snakemake reads by default (profiles/default/ beside the Snakefile;
# `--workflow-profile none` turns it off, and a named profile such as
# workflow/profiles/slurm replaces it).
#
# The greedy scheduler: since Snakemake 9.10 the default is the ILP one, which solves a
# pulp/CBC problem over every ready job at each scheduling round. With this workflow's many
# short jobs that cost more than it saved, measured quiet on 2 cores (docs/performance.md):
# the demo 62-65 s with ILP, 50-53 s greedy (≈ 20 s less CPU); the real35 benchmark spent
# ≈ 7.5 CPU minutes in Snakemake's own process with ILP. Priorities (the plan's expected
# work per job) still order the jobs.
scheduler: greedy
