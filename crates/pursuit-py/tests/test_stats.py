"""The crate's statistics over seeds against rliable's, on the same numbers."""

from __future__ import annotations

import numpy as np
import pytest
from rliable import library as rly
from rliable import metrics

import pursuit
from pursuit import stats

# Replicates of both bootstraps: rliable's loop in Python takes about 1 s per 10,000 here.
REPS = 5_000
AGGREGATES = {"mean": metrics.aggregate_mean, "median": metrics.aggregate_median, "iqm": metrics.aggregate_iqm}


def matrices():
    rng = np.random.default_rng(7)
    return [
        rng.uniform(0, 1, size=(5, 1)),                     # one quantity over 5 seeds
        rng.normal(10, 3, size=(10, 3)),                    # 3 experiments x 10 seeds
        np.round(rng.uniform(0, 1, size=(6, 4)), 1),        # ties
        np.array([[0.998], [0.999], [1.0], [1.0], [0.95]]), # success rates near 1
    ]


@pytest.mark.parametrize("aggregate", sorted(AGGREGATES))
@pytest.mark.parametrize("case", range(4))
def test_points_are_rliables_and_intervals_agree(aggregate, case):
    scores = matrices()[case]
    np.random.seed(0)  # rliable's bootstrap draws from numpy's global generator
    points, intervals = rly.get_interval_estimates({"x": scores}, AGGREGATES[aggregate], reps=REPS)
    point, low, high = stats.interval(scores, aggregate, reps=REPS, seed=1)
    assert point == pytest.approx(float(points["x"]), rel=1e-12, abs=1e-12)
    spread = float(scores.max() - scores.min()) or 1.0
    # Two independent bootstraps of REPS replicates: the ends agree to Monte Carlo error.
    ref_low, ref_high = np.ravel(intervals["x"])
    assert low == pytest.approx(ref_low, abs=0.03 * spread)
    assert high == pytest.approx(ref_high, abs=0.03 * spread)
    assert low <= point <= high


def test_probability_of_improvement_is_rliables():
    rng = np.random.default_rng(3)
    x, y = rng.normal(1.0, 1.0, size=(8, 3)), rng.normal(0.5, 1.0, size=(6, 3))
    expected = metrics.probability_of_improvement(x, y)
    point, _, _ = stats.improvement(x, y, reps=None)
    assert point == pytest.approx(expected, rel=1e-12)
    np.random.seed(0)
    _, intervals = rly.get_interval_estimates({"xy": (x, y)}, metrics.probability_of_improvement, reps=1_500)
    p, low, high = stats.improvement(x, y, reps=1_500)
    assert p == pytest.approx(expected, rel=1e-12)
    ref_low, ref_high = np.ravel(intervals["xy"])
    assert low == pytest.approx(ref_low, abs=0.05)
    assert high == pytest.approx(ref_high, abs=0.05)
    ties = np.array([[1.0], [2.0]])
    assert stats.improvement(ties, ties, reps=None)[0] == metrics.probability_of_improvement(ties, ties) == 0.5


def test_the_same_seed_gives_the_same_interval_and_bad_scores_are_refused():
    s = np.random.default_rng(0).uniform(size=40)
    assert stats.interval(s, "mean", seed=4) == stats.interval(s, "mean", seed=4)
    assert stats.interval(s, "mean", reps=200, seed=4) != stats.interval(s, "mean", reps=200, seed=5)
    with pytest.raises(ValueError, match="task 0 is NaN"):
        stats.interval([1.0, float("nan")], "mean")
    with pytest.raises(ValueError, match="aggregate must be"):
        stats.interval(s, "trimmed")
    with pytest.raises(ValueError, match="same tasks"):
        stats.improvement(np.ones((3, 2)), np.ones((3, 1)), reps=None)
    assert pursuit.stats is stats
