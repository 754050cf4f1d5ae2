# Stage 3 (config `gallop`): the gallop poses reconstructed with the reference pose's bases
# (Fig 8; the poses table is made by rule `tables`).


if PLAN.gallop:

    rule gallop:
        input:
            unpack(PLAN.gallop_bases),
        output:
            "results/scores/gallop.csv",
        log:
            "results/logs/scores/gallop.log",
        benchmark:
            "results/benchmarks/gallop.tsv"
        priority: PLAN.gallop_priority()
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=3000,
            runtime=60,
        params:
            gallop=PLAN.gallop,
            requests=PLAN.gallop_requests(),
            projections=PLAN.extra_projections,
            measures=PLAN.extra_measures,
        script:
            "../scripts/gallop.py"

    rule gallop_figure:
        input:
            unpack(PLAN.gallop_bases),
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
        benchmark:
            "results/benchmarks/figures/fig8.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=3000,
            runtime=20,
        params:
            gallop=PLAN.gallop,
            projections=PLAN.projections(),
            view=PLAN.gallop_view(),
            measure=PLAN.measure,
            styles=PLAN.panels.styles(),
        script:
            "../scripts/gallop_figure.py"
