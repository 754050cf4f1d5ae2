"""The benchmark (config ``benchmark``, docs/benchmark.md): its plan (``plan.py``: the config
section checked, its k levels and categories), the per-(mesh, method) job (``job.py``), the
leaderboard arithmetic (``leaderboard.py``) and the gathering jobs (``gather.py``: tables,
figures, gallery, viewers, page). Its figures are in :mod:`shaperep.harness.figures.benchmark`."""
