# Stage 9 (config `benchmark`): one cached job per (mesh, method) of the benchmark collection —
# basis at the largest k level, every level from its prefix, a declined or failing mesh kept as
# a row with its reason — then its tables (per category and overall), figures, gallery,
# interactive viewers and one static page, all under results/benchmark/.


if BENCH.enabled:

    rule bench_job:
        output:
            rows="results/benchmark/jobs/{mesh}/{method}.csv",
            errors="results/benchmark/jobs/{mesh}/{method}.npz",
        log:
            "results/logs/benchmark/{mesh}/{method}.log",
        benchmark:
            "results/benchmarks/benchmark/{mesh}/{method}.tsv"
        priority: BENCH.job_priority
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=4000,
            runtime=240,
        params:
            request=BENCH.job_request,
            levels=BENCH.levels,
            k_min=BENCH.k_min,
            projections=PLAN.extra_projections,
            measures=PLAN.extra_measures,
            keep=BENCH.job_keep,
        script:
            "../scripts/bench_job.py"

    rule bench_tables:
        input:
            BENCH.rows(),
        output:
            scores="results/benchmark/scores.csv",
            board=report(
                "results/benchmark/leaderboard.csv",
                caption="../report/benchmark.rst",
                category="Benchmark",
            ),
            markdown=report(
                "results/benchmark/leaderboard.md",
                caption="../report/benchmark.rst",
                category="Benchmark",
            ),
            meshes="results/benchmark/meshes.csv",
        log:
            "results/logs/benchmark/tables.log",
        benchmark:
            "results/benchmarks/benchmark/tables.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=10,
        params:
            costs=BENCH.costs(),
            methods=BENCH.methods,
            categories=BENCH.categories(),
            labels=PLAN.panels.labels(),
            bootstrap=BENCH.bootstrap,
        script:
            "../scripts/bench_tables.py"

    rule bench_figures:
        input:
            scores="results/benchmark/scores.csv",
            board="results/benchmark/leaderboard.csv",
        output:
            rank_png=report(
                "results/benchmark/figures/ranks.png",
                caption="../report/benchmark_figure.rst",
                category="Benchmark",
            ),
            rank_pdf="results/benchmark/figures/ranks.pdf",
            rank_txt="results/benchmark/figures/ranks.txt",
            cost_png=report(
                "results/benchmark/figures/cost.png",
                caption="../report/benchmark_figure.rst",
                category="Benchmark",
            ),
            cost_pdf="results/benchmark/figures/cost.pdf",
            cost_txt="results/benchmark/figures/cost.txt",
        log:
            "results/logs/benchmark/figures.log",
        benchmark:
            "results/benchmarks/benchmark/figures.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=10,
        params:
            measure=BENCH.measure,
            level=BENCH.level,
            styles=PLAN.panels.styles(),
        script:
            "../scripts/bench_figures.py"

    # a mesh's gallery and viewer run as soon as its jobs are done (priority PRIORITY_MESH, above
    # every bench_job's): a ready job left waiting costs Snakemake a stat of each of its inputs
    # in every scheduling round (most of its own CPU in the first cold run: docs/benchmark.md)
    rule bench_gallery:
        input:
            rows=BENCH.mesh_rows,
            errors=BENCH.mesh_errors,
        output:
            png="results/benchmark/gallery/{mesh}.png",
            pdf="results/benchmark/gallery/{mesh}.pdf",
            caption="results/benchmark/gallery/{mesh}.txt",
        log:
            "results/logs/benchmark/gallery/{mesh}.log",
        benchmark:
            "results/benchmarks/benchmark/gallery/{mesh}.tsv"
        priority: PRIORITY_MESH
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=3000,
            runtime=20,
        params:
            spec=PLAN.mesh_spec,
            methods=BENCH.gallery_methods(),
            measure=BENCH.measure,
            styles=PLAN.panels.styles(),
            view=BENCH.view,
        script:
            "../scripts/bench_gallery.py"

    rule bench_interactive:
        input:
            BENCH.viewer_errors,
        output:
            "results/benchmark/interactive/{mesh}.html",
        log:
            "results/logs/benchmark/interactive/{mesh}.log",
        benchmark:
            "results/benchmarks/benchmark/interactive/{mesh}.tsv"
        priority: PRIORITY_MESH
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=3000,
            runtime=10,
        params:
            spec=PLAN.mesh_spec,
            methods=BENCH.interactive_methods(),
            measure=BENCH.measure,
            labels=PLAN.panels.labels(),
        script:
            "../scripts/bench_interactive.py"

    rule bench_page:
        input:
            board="results/benchmark/leaderboard.csv",
            meshes="results/benchmark/meshes.csv",
            figures=BENCH.figure_files(),
            gallery=BENCH.gallery_files(),
            viewers=BENCH.viewer_files(),
        output:
            report(
                "results/benchmark/index.html",
                caption="../report/benchmark.rst",
                category="Benchmark",
            ),
        log:
            "results/logs/benchmark/page.log",
        benchmark:
            "results/benchmarks/benchmark/page.tsv"
        conda:
            "../envs/shaperep.yaml"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            labels=PLAN.panels.labels(),
            title=BENCH.title,
        script:
            "../scripts/bench_page.py"
