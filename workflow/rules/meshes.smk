# Stage 1: load and validate every configured mesh once (registry, file or procedural).


rule mesh:
    output:
        "results/meshes/{mesh}.npz",
    log:
        "results/logs/meshes/{mesh}.log",
    priority: PRIORITY_MESH
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        source=mesh_source,
        close_holes=mesh_close_holes,
        components=mesh_components,
    script:
        "../scripts/mesh.py"
