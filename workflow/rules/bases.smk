# Stage 2: one eigenbasis of size k_max per (mesh, method, α), reused for every k ≤ k_max.
# Bases at the searched α* ("opt") come from the α-search rule in mse.smk.


rule basis:
    input:
        mesh="results/meshes/{mesh}.npz",
    output:
        basis="results/bases/{mesh}/{method}_{tag}.npz",
    log:
        "results/logs/bases/{mesh}/{method}_{tag}.log",
    benchmark:
        "results/benchmarks/bases/{mesh}/{method}_{tag}.tsv"
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        method=registry_of,
        k=mesh_k,
        alpha=tag_alpha,
        method_params=method_params,
        conventions=config["conventions"],
        eps=config["eps"],
        solver=config.get("solver"),
    script:
        "../scripts/basis.py"
