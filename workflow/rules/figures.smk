# Stage 5: figures (PNG + PDF + caption .txt under results/figures/), drawn from cached bases
# and tables: one job per paper figure (Figs 1–7, beyond-*: reconstructions share a colour
# scale per mesh), one job for the error-vs-k and score-bar figures of every mesh.


rule figure:
    input:
        unpack(PLAN.panels.inputs),
    output:
        png=report(
            "results/figures/{fig}.png",
            caption="../report/figure.rst",
            category="Figures",
        ),
        pdf="results/figures/{fig}.pdf",
        caption="results/figures/{fig}.txt",
    log:
        "results/logs/figures/{fig}.log",
    benchmark:
        "results/benchmarks/figures/{fig}.tsv"
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        spec=PLAN.panels.spec,
        measure=PLAN.measure,
        styles=PLAN.panels.styles(),
    script:
        "../scripts/figure.py"


if PLAN.meshes:

    rule mesh_figures:
        input:
            mse="results/tables/mse.csv",
            mse_vs_k="results/tables/mse_vs_k.csv",
        output:
            figure_outputs(
                PLAN.figure_files("mse_vs_k"),
                "../report/mse_vs_k_figure.rst",
                "Figures",
            ),
            figure_outputs(
                PLAN.figure_files("scores"), "../report/scores_figure.rst", "Views"
            ),
        log:
            "results/logs/figures/mesh_figures.log",
        benchmark:
            "results/benchmarks/figures/mesh_figures.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            mse_vs_k=PLAN.figure_files("mse_vs_k"),
            scores=PLAN.figure_files("scores"),
            paper=PLAN.all_paper_numbers(),
            projections=PLAN.projections(),
            measure=PLAN.measure,
            styles=PLAN.panels.styles(),
        script:
            "../scripts/mesh_figures.py"
