# Stage 6: the harness's own views beside the paper's, from the (mesh, method) jobs' rows and
# the cached bases: rate–distortion (spectral compression; Draco beside it when DracoPy is
# installed) and invariance, each one job for its table and figures; an interactive page per
# mesh.


if PLAN.rate_distortion:

    rule rate_distortion:
        input:
            rows=PLAN.case_files("rd"),
            codec=PLAN.codec_files(),
        output:
            table=report(
                "results/tables/rate_distortion.csv",
                caption="../report/rate_distortion.rst",
                category="Views",
            ),
            figures=figure_outputs(
                PLAN.figure_files("rate_distortion"),
                "../report/rate_distortion_figure.rst",
                "Views",
            ),
        log:
            "results/logs/tables/rate_distortion.log",
        benchmark:
            "results/benchmarks/tables/rate_distortion.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            files=PLAN.figure_files("rate_distortion"),
            measure=PLAN.measure,
            highlight=PLAN.paper_methods(),
            styles=PLAN.panels.styles(),
        script:
            "../scripts/rate_distortion.py"

    rule codec:
        input:
            mesh="results/meshes/{mesh}.npz",
        output:
            "results/codec/{mesh}/draco.csv",
        log:
            "results/logs/codec/{mesh}/draco.log",
        benchmark:
            "results/benchmarks/codec/{mesh}/draco.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=10,
        params:
            bits=PLAN.rate_distortion.get("draco_bits", []),
            measures=PLAN.measures(),
        script:
            "../scripts/codec.py"


if PLAN.invariance:

    rule invariance:
        input:
            PLAN.case_files("invariance"),
        output:
            table=report(
                "results/tables/invariance.csv",
                caption="../report/invariance.rst",
                category="Views",
            ),
            png=report(
                "results/figures/invariance.png",
                caption="../report/invariance_figure.rst",
                category="Views",
            ),
            pdf="results/figures/invariance.pdf",
            caption="results/figures/invariance.txt",
        log:
            "results/logs/tables/invariance.log",
        benchmark:
            "results/benchmarks/tables/invariance.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            styles=PLAN.panels.styles(),
        script:
            "../scripts/invariance.py"


rule interactive:
    input:
        unpack(PLAN.interactive_inputs),
    output:
        report(
            "results/interactive/{mesh}.html",
            caption="../report/interactive.rst",
            category="Interactive",
        ),
    log:
        "results/logs/interactive/{mesh}.log",
    benchmark:
        "results/benchmarks/interactive/{mesh}.tsv"
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        panels=PLAN.interactive_panels,
        k=PLAN.mesh_k,
        measure=PLAN.measure,
        labels=PLAN.panels.labels(),
    script:
        "../scripts/interactive.py"
