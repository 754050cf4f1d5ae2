# Stage 7 (config `collections`): every (mesh, method) of a collection is an ordinary mesh /
# basis / α-search / score job; the leaderboard gathers their score rows.


rule leaderboard:
    input:
        collection_score_files(),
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
    log:
        "results/logs/tables/leaderboard.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        files=collection_files_by_name(),
        methods=collection_methods(),
        sources=collection_sources(),
        labels=method_labels(),
    script:
        "../scripts/views.py"


rule leaderboard_figure:
    input:
        scores=collection_inputs,
        board="results/tables/leaderboard.csv",
    output:
        png=report(
            "results/figures/leaderboard_{collection}.png",
            caption="../report/leaderboard_figure.rst",
            category="Leaderboard",
        ),
        pdf="results/figures/leaderboard_{collection}.pdf",
        caption="results/figures/leaderboard_{collection}.txt",
    log:
        "results/logs/figures/leaderboard_{collection}.log",
    conda:
        "../envs/shaperep.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        styles=method_styles(),
    script:
        "../scripts/views.py"
