# Stage 6 (target `sensitivity`, not part of `all`): one reconstruction choice at a time away
# from the paper's setting. Each sweep basis is an ordinary `basis` job (a configured mesh or a
# sensitivity mesh, a method key or a sensitivity method variant, α from the quantity), so
# the paper's bases are reused; `variant_score` scores one basis under every projection and
# normalisation the sweep names, and the table/figure rules gather them.


rule sensitivity:
    input:
        sensitivity_outputs(),


rule variant_score:
    input:
        mesh="results/meshes/{mesh}.npz",
        basis="results/bases/{mesh}/{method}_{tag}.npz",
    output:
        "results/sensitivity/scores/{mesh}/{method}_{tag}.csv",
    log:
        "results/logs/sensitivity/{mesh}/{method}_{tag}.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        request=basis_request,
        projections=PLAN.sweep_projections(),
        normalisations=PLAN.sweep_normalisations(),
    script:
        "../scripts/variant_score.py"


rule sensitivity_table:
    input:
        sens_files(),
    output:
        report(
            "results/tables/sensitivity.csv",
            caption="../report/sensitivity.rst",
            category="Sensitivity",
        ),
    log:
        "results/logs/tables/sensitivity.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        plan=PLAN.sensitivity_entries,
    script:
        "../scripts/tables.py"


rule sensitivity_figure:
    input:
        "results/tables/sensitivity.csv",
    output:
        png=report(
            "results/figures/sensitivity.png",
            caption="../report/sensitivity_figure.rst",
            category="Sensitivity",
        ),
        pdf="results/figures/sensitivity.pdf",
        caption="results/figures/sensitivity.txt",
    log:
        "results/logs/figures/sensitivity.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/sensitivity_figure.py"
