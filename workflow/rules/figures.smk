# Stage 5: figures (PNG + PDF under results/figures/), drawn from cached bases and tables.


rule figure:
    input:
        unpack(figure_inputs),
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
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        panels=figure_panels,
        scale_projections=figure_scale_projections,
        k=figure_k,
        view=figure_view,
        title=figure_title,
        measure=PLAN.measure,
        styles=method_styles(),
    script:
        "../scripts/figure.py"


rule mse_vs_k_figure:
    input:
        "results/tables/mse_vs_k.csv",
    output:
        png=report(
            "results/figures/mse_vs_k_{mesh}.png",
            caption="../report/mse_vs_k_figure.rst",
            category="Figures",
        ),
        pdf="results/figures/mse_vs_k_{mesh}.pdf",
        caption="results/figures/mse_vs_k_{mesh}.txt",
    log:
        "results/logs/figures/mse_vs_k_{mesh}.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        projections=method_projections(),
        measure=PLAN.measure,
        styles=method_styles(),
    script:
        "../scripts/mse_vs_k_figure.py"


rule gallop_figure:
    input:
        unpack(gallop_bases),
        poses="results/tables/poses.csv",
    output:
        png=report(
            "results/figures/fig8.png",
            caption="../report/fig8.rst",
            category="Figures",
        ),
        pdf="results/figures/fig8.pdf",
        caption="results/figures/fig8.txt",
    log:
        "results/logs/figures/fig8.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        gallop=GALLOP,
        projections=method_projections(),
        view=gallop_view(),
        measure=PLAN.measure,
        styles=method_styles(),
    script:
        "../scripts/gallop_figure.py"
