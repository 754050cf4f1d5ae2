# Stage 4: the paper's tables, one job (tidy CSV under results/tables/, columns in
# docs/tables.md): mse, mse_vs_k, alpha_curves, paper_comparison and (with a gallop) poses.


if PLAN.table_outputs():

    rule tables:
        input:
            scores=PLAN.case_files("scores"),
            samples=PLAN.search_files("samples"),
            alpha=PLAN.search_files("alpha"),
            gallop=["results/scores/gallop.csv"] if PLAN.gallop else [],
        output:
            **reported(PLAN.table_outputs(), "Tables"),
        log:
            "results/logs/tables/tables.log",
        benchmark:
            "results/benchmarks/tables/tables.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=10,
        params:
            k_of=PLAN.sizes(),
            paper=PLAN.paper,
            beside=PLAN.beside_paper,
            measure=PLAN.measure,
            projections=PLAN.projections(),
            extra_projections=PLAN.extra_projections,
        script:
            "../scripts/tables.py"
