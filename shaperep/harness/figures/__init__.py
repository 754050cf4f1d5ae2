"""Figures, drawn from cached bases and tables only: one function per kind of figure.

- :func:`reconstruction_figure` (Figs 1–7): reconstructions coloured by the per-vertex error,
  error-vs-α curves; :func:`gallop_figure` (Fig 8); :func:`error_scale` (one colour scale per
  mesh) — in :mod:`.paper`;
- :func:`mse_vs_k_figure`, :func:`score_bars_figure`, :func:`rate_distortion_figure`,
  :func:`invariance_figure`, :func:`leaderboard_figure`: charts of the tables — in :mod:`.charts`;
- :func:`sensitivity_figure` — in :mod:`.sensitivity`.
"""

from shaperep.harness.figures.charts import (
    invariance_figure,
    leaderboard_figure,
    mse_vs_k_figure,
    rate_distortion_figure,
    score_bars_figure,
)
from shaperep.harness.figures.paper import error_scale, gallop_figure, reconstruction_figure
from shaperep.harness.figures.sensitivity import sensitivity_figure

__all__ = ["error_scale", "gallop_figure", "invariance_figure", "leaderboard_figure",
           "mse_vs_k_figure", "rate_distortion_figure", "reconstruction_figure",
           "score_bars_figure", "sensitivity_figure"]
