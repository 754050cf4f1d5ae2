"""Entry point of rule basis: one eigenbasis of size k_max."""

from threadpoolctl import threadpool_limits

from shaperep.experiments import basis_job, job_log, method_params

sm = snakemake  # noqa: F821 (injected by Snakemake)
with job_log(sm.log[0]), threadpool_limits(sm.threads):
    params = method_params(sm.params.method, sm.params.method_params, sm.params.conventions,
                           sm.params.eps, sm.params.alpha)
    basis_job(sm.input.mesh, sm.params.method, sm.params.k, params, sm.output.basis,
              sm.params.solver)
