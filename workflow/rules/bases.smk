# Stage 2: one eigenbasis of size k_max per (mesh, method, fixed α), reused for every
# k ≤ k_max. Bases at a searched α* ("opt") come from the α-search rule in mse.smk.


rule basis:
    input:
        mesh="results/meshes/{mesh}.npz",
    output:
        basis="results/bases/{mesh}/{method}_{tag}.npz",
    log:
        "results/logs/bases/{mesh}/{method}_{tag}.log",
    benchmark:
        "results/benchmarks/bases/{mesh}/{method}_{tag}.tsv"
    priority: basis_priority
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        request=basis_request,
    script:
        "../scripts/basis.py"
