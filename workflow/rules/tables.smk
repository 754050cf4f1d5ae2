# Stage 4: the paper's tables (tidy CSV under results/tables/, columns in workflow/README.md).


rule mse_table:
    input:
        score_files(),
    output:
        report(
            "results/tables/mse.csv",
            caption="../report/mse.rst",
            category="Tables",
        ),
    log:
        "results/logs/tables/mse.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        k_of=mesh_sizes(),
    script:
        "../scripts/tables.py"


rule mse_vs_k_table:
    input:
        score_files(),
    output:
        report(
            "results/tables/mse_vs_k.csv",
            caption="../report/mse_vs_k.rst",
            category="Tables",
        ),
    log:
        "results/logs/tables/mse_vs_k.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/tables.py"


rule alpha_curves_table:
    input:
        samples=search_files("samples"),
        alpha=search_files("alpha"),
    output:
        report(
            "results/tables/alpha_curves.csv",
            caption="../report/alpha_curves.rst",
            category="Tables",
        ),
    log:
        "results/logs/tables/alpha_curves.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        paper=config.get("paper", []),
    script:
        "../scripts/tables.py"


rule poses_table:
    input:
        "results/scores/gallop.csv",
    output:
        report(
            "results/tables/poses.csv",
            caption="../report/poses.rst",
            category="Tables",
        ),
    log:
        "results/logs/tables/poses.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/tables.py"


rule paper_comparison_table:
    input:
        mse="results/tables/mse.csv",
        poses=["results/tables/poses.csv"] if GALLOP else [],
        alpha=search_files("alpha"),
    output:
        report(
            "results/tables/paper_comparison.csv",
            caption="../report/paper_comparison.rst",
            category="Tables",
        ),
    log:
        "results/logs/tables/paper_comparison.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        paper=config.get("paper", []),
        beside=config.get("beside_paper", {}),
        measure=PLAN.measure,
        projections=method_projections(),
        extra_projections=PLAN.extra_projections,
    script:
        "../scripts/tables.py"
