# Stage 1: load and validate every configured mesh once (registry, file or procedural).


rule mesh:
    output:
        "results/meshes/{mesh}.npz",
    params:
        source=mesh_source,
        close_holes=mesh_close_holes,
    log:
        "results/logs/meshes/{mesh}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/shaperep.yaml"
    script:
        "../scripts/mesh.py"
