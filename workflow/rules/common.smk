# The plan (shaperep.harness.plan: every request resolved and checked once, before any job) and
# the wildcard constraints. Rules take their inputs and params from the plan's methods; config
# reaches jobs only through them.

import sys

from snakemake.io import report as in_report

from shaperep.errors import ShapeRepError
from shaperep.harness.benchmark.plan import BenchmarkPlan
from shaperep.harness.plan import PRIORITY_MESH, WorkflowPlan

try:
    PLAN = WorkflowPlan(config)
    BENCH = BenchmarkPlan(PLAN, PLAN.config.get("benchmark"))
except ShapeRepError as exc:
    sys.exit(f"shaperep: error: config: {exc}")

# the benchmark's collection runs its own jobs (benchmark.smk), not the leaderboard's
BOARDS = PLAN.leaderboard_collections(BENCH)


def alternatives(names):
    """Regex alternation, longest first (so `lbo` does not shadow `lbo-barycentric`); a
    pattern matching nothing when there are no names."""
    return "|".join(sorted(names, key=len, reverse=True)) or "(?!)"


def reported(files, category):
    """Named outputs shown in `snakemake --report`, each with its caption
    workflow/report/{name}.rst."""
    return {
        name: in_report(path, caption=f"../report/{name}.rst", category=category)
        for name, path in files.items()
    }


def figure_outputs(files, caption, category):
    """The PNG (in the report), PDF and caption of figures {key: {png, pdf, caption}}."""
    return [
        (
            in_report(f["png"], caption=caption, category=category)
            if ext == "png"
            else f[ext]
        )
        for f in files.values()
        for ext in ("png", "pdf", "caption")
    ]


wildcard_constraints:
    mesh=alternatives(PLAN.all_meshes),
    method=alternatives(PLAN.all_methods),
    tag=r"none|a[0-9]\.[0-9]+",
    fig=alternatives(PLAN.panels.figures),
    collection=alternatives(BOARDS),
