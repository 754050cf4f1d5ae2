# Stage 2: one job per (mesh, method) of `meshes:`. `evaluate` solves one eigenbasis of size
# k_max at a fixed α (the tag: none or a0.3000), reused for every k ≤ k_max; `alpha_search`
# searches α (the sampled (α, error) pairs, α* and the search's own basis at α*, tag opt).
# Either then writes the basis's score rows for every k, projection and measure, and each
# configured view (rate–distortion, invariance), from the same process.


rule evaluate:
    input:
        mesh="results/meshes/{mesh}.npz",
    output:
        **PLAN.view_outputs(),
        basis="results/bases/{mesh}/{method}_{tag}.npz",
        score="results/scores/{mesh}/{method}_{tag}.csv",
    log:
        "results/logs/evaluate/{mesh}/{method}_{tag}.log",
    benchmark:
        "results/benchmarks/evaluate/{mesh}/{method}_{tag}.tsv"
    wildcard_constraints:
        mesh=alternatives(PLAN.meshes),
    priority: PLAN.job_priority
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        request=PLAN.job_request,
        ks=PLAN.job_ks,
        projections=PLAN.extra_projections,
        measures=PLAN.extra_measures,
        views=PLAN.job_views,
    script:
        "../scripts/evaluate.py"


use rule evaluate as alpha_search with:
    output:
        **PLAN.view_outputs("opt"),
        samples="results/alpha/{mesh}/{method}.samples.csv",
        alpha="results/alpha/{mesh}/{method}.alpha.json",
        basis="results/bases/{mesh}/{method}_opt.npz",
        score="results/scores/{mesh}/{method}_opt.csv",
    log:
        "results/logs/alpha/{mesh}/{method}.log",
    benchmark:
        "results/benchmarks/alpha/{mesh}/{method}.tsv"
    resources:
        mem_mb=4000,
        runtime=360,
