# Workflow profile for a SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake --executor slurm --workflow-profile workflow/profiles/slurm
# Per-rule threads/mem_mb/runtime come from the rules; the values here override them for
# the cluster (larger meshes get more memory and time). Set your account/partition below or
# with --default-resources slurm_account=... slurm_partition=...
executor: slurm
jobs: 40
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  mem_mb: 2000
  runtime: 30
  # slurm_account: "my_account"
  # slurm_partition: "standard"
set-threads:
  evaluate: 2
  alpha_search: 2
  collection_mesh: 2
  bench_job: 2
set-resources:
  # one (mesh, method): its basis (or α search), scores and views
  evaluate:
    mem_mb: 8000
    runtime: 120
  alpha_search:
    mem_mb: 8000
    runtime: 720
  # one collection mesh: every method of its collection
  collection_mesh:
    mem_mb: 8000
    runtime: 240
  gallop:
    mem_mb: 4000
    runtime: 60
  # the benchmark (config/benchmark.yaml): one job per (mesh, method), 35 × 11 = 385; a
  # 50 000-vertex mesh at k = 500 with an α search or a fit is the longest
  bench_job:
    mem_mb: 8000
    runtime: 240
  bench_gallery:
    mem_mb: 4000
    runtime: 30
