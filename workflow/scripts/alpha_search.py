"""Entry point of rule alpha_search: α*, the sampled (α, error) pairs, the basis at α*."""

from threadpoolctl import threadpool_limits

from shaperep.experiments import alpha_search_job, job_log, method_params

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]), threadpool_limits(sm.threads):
    params = method_params(sm.params.method, sm.params.method_params, sm.params.conventions,
                           sm.params.eps)
    alpha_search_job(sm.input.mesh, sm.params.method, sm.params.k, params,
                     sm.params.settings, sm.params.conventions, sm.output.samples,
                     sm.output.alpha, sm.output.basis, sm.params.solver,
                     label=sm.wildcards.method)
