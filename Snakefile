# The paper (Aflalo & Kimmel 2012) as a DAG: meshes → one job per (mesh, method) (basis or α
# search, scores, views) → tables, figures, report. `snakemake --cores 2` runs
# config/config.yaml (needs the real meshes); `snakemake --cores 2 --configfile
# config/demo.yaml` runs the offline demo. Every request is resolved and checked once, when the
# plan is built (workflow/rules/common.smk).
from snakemake.utils import min_version, validate

min_version("9.0")


# The default is the paper reproduction; a --configfile replaces it (instead of being merged
# into it), so config/demo.yaml runs the demo meshes only. --config KEY=VALUE still overrides.
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/meshes.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/gallop.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/views.smk"
include: "workflow/rules/collections.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/benchmark.smk"


rule all:
    default_target: True
    input:
        PLAN.outputs(BENCH),
