"""Fitting: the cores of the fitted methods (docs/beyond.md), which choose a basis for one
shape (or a family of shapes) by minimising its own score — the tuned metrics and their
trust-region tuner (``tuning.py``, ``shared_tuning.py``), the fragment bases (``partition.py``,
``fragments.py``, ``selection.py``), the glue the plug-ins call (``fitted.py``) and the scores
each can fit (``fit_scores.py``, plain data read when the methods are listed, so this package
imports nothing on its own). Built on :mod:`shaperep.spectral`; knows nothing of the registry,
configs or the harness."""
