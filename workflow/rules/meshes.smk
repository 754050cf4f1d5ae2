# Stage 1: load and validate every mesh of `meshes:` and `sensitivity.meshes` once (registry,
# file or procedural); a collection mesh is prepared inside its own job (collections.smk).


rule mesh:
    output:
        "results/meshes/{mesh}.npz",
    log:
        "results/logs/meshes/{mesh}.log",
    benchmark:
        "results/benchmarks/meshes/{mesh}.tsv"
    priority: PRIORITY_MESH
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        spec=PLAN.mesh_spec,
    script:
        "../scripts/mesh.py"
