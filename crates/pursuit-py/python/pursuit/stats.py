"""Numbers over seeds with their uncertainty, by rliable's methods, computed by the crate
(``pursuit::uncertainty``) so that Python, the binary and the report agree.

``scores`` are ``(runs, tasks)``: one row per seed, one column per experiment or quantity (a
1-D array is one task). ``interval(scores, "iqm")`` gives ``(point, low, high)``: the aggregate
(``mean``; ``median`` of the per-task means; ``iqm``, the 25% trimmed mean) and its stratified
bootstrap 95% percentile interval. ``improvement(x, y)`` is the probability that a run of X
beats a run of Y (ties count half), averaged over tasks, with its interval.
"""

from __future__ import annotations

import numpy as np

from pursuit import _native
from pursuit._settings import check_int, check_seed

#: The most bootstrap replicates (the crate's limit).
MAX_REPS = 10_000_000


def _rows(scores) -> list[list[float]]:
    a = np.asarray(scores, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise ValueError(f"scores must be (runs, tasks) or (runs,), got shape {a.shape}")
    return a.tolist()


def interval(scores, aggregate: str = "iqm", reps: int = 50_000, level: float = 0.95, seed: int = 0):
    """``(point, low, high)`` of ``aggregate`` over ``scores``."""
    reps = check_int("reps", reps, 1, MAX_REPS)
    return _native.interval(_rows(scores), aggregate, reps, float(level), check_seed("seed", seed))


def improvement(x, y, reps: int | None = 50_000, level: float = 0.95, seed: int = 0):
    """``(point, low, high)`` of the probability of improvement of X over Y."""
    if reps is not None:
        reps = check_int("reps", reps, 1, MAX_REPS)
    return _native.improvement(_rows(x), _rows(y), reps, float(level), check_seed("seed", seed))
