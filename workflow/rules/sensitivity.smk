# Stage 8 (target `sensitivity`, not part of `all`): one reconstruction choice at a time away
# from the paper's setting (shaperep.harness.sweep). `sweep_case` scores one basis (a
# configured mesh or a sensitivity mesh, a method key or a sensitivity variant, α from the
# quantity) under every projection and normalisation the sweep names: a configured basis is
# reused, any other is solved in the job; `sensitivity_summary` makes the table and figure.


rule sensitivity:
    input:
        PLAN.sweep.outputs(),


rule sweep_case:
    input:
        unpack(PLAN.sweep.case_inputs),
    output:
        "results/sensitivity/scores/{mesh}/{method}_{tag}.csv",
    log:
        "results/logs/sensitivity/{mesh}/{method}_{tag}.log",
    benchmark:
        "results/benchmarks/sensitivity/{mesh}/{method}_{tag}.tsv"
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        request=PLAN.sweep.case_request,
        projections=PLAN.sweep.projections(),
        normalisations=PLAN.sweep.normalisations(),
    script:
        "../scripts/sweep_case.py"


rule sensitivity_summary:
    input:
        PLAN.sweep.score_files(),
    output:
        table=report(
            "results/tables/sensitivity.csv",
            caption="../report/sensitivity.rst",
            category="Sensitivity",
        ),
        png=report(
            "results/figures/sensitivity.png",
            caption="../report/sensitivity_figure.rst",
            category="Sensitivity",
        ),
        pdf="results/figures/sensitivity.pdf",
        caption="results/figures/sensitivity.txt",
    log:
        "results/logs/tables/sensitivity.log",
    benchmark:
        "results/benchmarks/tables/sensitivity.tsv"
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        entries=PLAN.sweep.entries,
    script:
        "../scripts/sensitivity_summary.py"
