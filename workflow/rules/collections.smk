# Stage 7 (config `collections`): one job per collection mesh (the mesh prepared once, every
# method of its collection solved or α searched, and scored); the leaderboard gathers their
# score rows into its tables and a figure per collection, in one job.


rule collection_mesh:
    output:
        "results/collections/{collection}/{mesh}.csv",
    log:
        "results/logs/collections/{collection}/{mesh}.log",
    benchmark:
        "results/benchmarks/collections/{collection}/{mesh}.tsv"
    priority: PLAN.collection_priority
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=120,
    params:
        spec=PLAN.mesh_spec,
        requests=PLAN.collection_requests,
        ks=PLAN.job_ks,
        projections=PLAN.extra_projections,
        measures=PLAN.extra_measures,
    script:
        "../scripts/collection_mesh.py"


if BOARDS:

    rule leaderboard:
        input:
            PLAN.board_inputs(BENCH),
        output:
            board=report(
                "results/tables/leaderboard.csv",
                caption="../report/leaderboard.rst",
                category="Leaderboard",
            ),
            winners="results/tables/leaderboard_meshes.csv",
            markdown=report(
                "results/tables/leaderboard.md",
                caption="../report/leaderboard.rst",
                category="Leaderboard",
            ),
            figures=figure_outputs(
                PLAN.board_figures(BENCH),
                "../report/leaderboard_figure.rst",
                "Leaderboard",
            ),
        log:
            "results/logs/tables/leaderboard.log",
        benchmark:
            "results/benchmarks/tables/leaderboard.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=10,
        params:
            files=PLAN.board_files(BENCH),
            methods=PLAN.board_methods(BENCH),
            sources=PLAN.collection_sources(),
            labels=PLAN.panels.labels(),
            figures=PLAN.board_figures(BENCH),
            styles=PLAN.panels.styles(),
        script:
            "../scripts/leaderboard.py"
