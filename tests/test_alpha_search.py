"""The bounded α search on functions with a known minimiser."""

import pytest

from shaperep.alpha_search import search_alpha


@pytest.mark.parametrize("target", [0.0, 0.137, 0.4, 0.77, 1.0])
def test_finds_the_minimum_of_a_smooth_function(target):
    result = search_alpha(lambda a: (a - target) ** 2 + 1.0)
    assert result.alpha == pytest.approx(target, abs=5e-3)
    assert result.mse == min(s.mse for s in result.samples)
    assert {s.stage for s in result.samples} <= {"grid", "refine"}


def test_samples_are_unique_and_in_bounds():
    result = search_alpha(lambda a: abs(a - 0.31))
    alphas = [s.alpha for s in result.samples]
    assert len(alphas) == len(set(alphas))
    assert all(0.0 <= a <= 1.0 for a in alphas)
