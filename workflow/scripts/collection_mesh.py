"""Entry point of rule collection_mesh: every method of one collection mesh, scored."""

from shaperep.harness.joblog import job_log
from shaperep.harness.jobs import collection_mesh_job

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]):
    requests = {m: {**r, "threads": sm.threads} for m, r in sm.params.requests.items()}
    collection_mesh_job(sm.wildcards.mesh, sm.params.spec, requests, sm.params.ks,
                        sm.params.projections, sm.params.measures, sm.output[0])
