"""The (projection, measure) scores each fitted method can fit (issue 18, class 4): plain data,
so the plug-ins declare ``fits=`` without importing the fitting stack at listing time.
:mod:`shaperep.fitting.fitted` says what objective each one is."""

#: tuned-conformal and hamiltonian: score → the objective :func:`~.tuning.tune` minimises.
TUNED_SCORES: dict[tuple[str, str], str] = {
    ("area-optimal", "area"): "area", ("area-optimal", "relative-area"): "area",
    ("metric", "frobenius"): "frobenius", ("metric", "sum-squared"): "frobenius"}
#: fragments: orthonormal in the measure's inner product (areas, or the identity).
FRAGMENT_SCORES: tuple[tuple[str, str], ...] = (
    ("area-optimal", "area"), ("area-optimal", "relative-area"), ("metric", "area"),
    ("metric", "relative-area"), ("metric", "frobenius"), ("metric", "sum-squared"))
