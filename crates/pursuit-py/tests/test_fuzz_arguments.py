"""Fuzzing the Python package's arguments: random calls of every entry point with values
from a pool of hostile ones (huge, negative and fractional numbers, NaN and infinity, numpy
scalars of every kind, bools, strings, None, lists, dicts, arrays of the wrong shape or dtype).
Whatever the call, it returns, or raises ValueError, TypeError, RuntimeError or an OSError
with a message: never a PanicException, an OverflowError, an IndexError, an AttributeError,
and never an abort of the interpreter (issue 25, U9: the hostile user's inputs reached these).

``PURSUIT_FUZZ_CASES`` calls (default 600), from a fixed seed (``PURSUIT_FUZZ_SEED``)."""

from __future__ import annotations

import os
import random

import numpy as np
import pytest
from conftest import CONFIGS

import pursuit
from pursuit import records

TINY = str(CONFIGS / "tiny.toml")
ALLOWED = (ValueError, TypeError, RuntimeError, OSError)

VALUES = [
    0, 1, 3, -1, -(2**70), 2**63, 2**64, 2**64 - 1, 10**30, 1.7, -0.5, float("nan"), float("inf"),
    np.int8(-3), np.uint64(2**64 - 1), np.float32(0.5), np.float64("nan"), np.bool_(True), True, False,
    None, "", "7", "free", "../../etc", [1, 2], [], {"a": 1}, {}, (), np.zeros(3), np.full((2, 3, 6), np.inf, np.float32),
]

GAME_KEYS = ["width", "height", "max_steps", "n_pursuers", "boundary", "rho", "d_l", "capture_radius",
             "evader_speed", "pursuer_speed", "seed", "obstacles", "start", "max_cycles", "nonsense"]


def _call(rng: random.Random, tmp):
    v = lambda: rng.choice(VALUES)  # noqa: E731
    which = rng.randrange(11)
    if which == 0:
        pursuit.load_rules(TINY, **{rng.choice(GAME_KEYS): v()})
    elif which == 1:
        env = pursuit.parallel_env(TINY)
        env.reset(seed=v(), options=rng.choice([None, v(), {"start": v()}]))
        env.step({a: v() for a in env.agents})
    elif which == 2:
        env = pursuit.VectorEnv(v(), TINY, threads=rng.choice([None, v()]), seed=rng.choice([None, v()]))
        env.reset(seed=rng.choice([None, v()]))
        env.step(rng.choice([v(), np.zeros((env.num_envs, 3), np.float64), np.full((env.num_envs, 3), 9), np.zeros(2)]))
    elif which == 3:
        p = pursuit.players.load(rng.choice(["greedy", "random", "optimal", "best-response", v()]),
                                 rng.choice(["pursuers", "evader", v()]), TINY, against=rng.choice([None, "greedy", v()]),
                                 seed=v())
        p.act(rng.choice([v(), np.full((1, 3, 6), rng.choice([0.37, 1e12, -1e12, np.nan]), np.float32)]), rounds=rng.choice([None, v()]))
    elif which == 4:
        pursuit.stats.interval(rng.choice([v(), [0.1, 0.2], [[1.0], [np.nan]]]), rng.choice(["mean", "iqm", v()]),
                               reps=v(), level=v(), seed=v())
    elif which == 5:
        pursuit.stats.improvement([0.1, 0.2], rng.choice([v(), [0.3]]), reps=rng.choice([None, v()]), level=v(), seed=v())
    elif which == 6:
        pursuit.game_seed(v(), v())
    elif which == 7:
        env = pursuit.parallel_env(TINY, record=True)
        env.reset(seed=1)
        while env.agents:
            env.step({a: 0 for a in env.agents})
        records.write(tmp / f"w{rng.randrange(10**9)}", env.take_games(), seed=v(), overwrite=rng.choice([False, v()]),
                      parquet=rng.choice([True, v()]))
    elif which == 8:
        records.load(rng.choice([tmp, TINY, "/nonexistent", v()]), backend=rng.choice(["pandas", "polars", v()]))
    elif which == 9:
        pursuit.parallel_env(TINY, render_mode=rng.choice([None, "ansi", v()])).render()
    else:
        rules = pursuit.load_rules(TINY)
        games = pursuit.Games(rules)
        games.append(rng.choice([v(), [[0, 0], [1, 0], [3, 3]]]), rng.choice([v(), [[0, 0, 0]]]), rng.choice([0, v()]))


def test_random_calls_return_or_raise_a_documented_exception(tmp_path):
    cases = int(os.environ.get("PURSUIT_FUZZ_CASES", "600"))
    rng = random.Random(int(os.environ.get("PURSUIT_FUZZ_SEED", "20261218")))
    outcomes = {"returned": 0, "refused": 0}
    for k in range(cases):
        try:
            _call(rng, tmp_path)
            outcomes["returned"] += 1
        except ALLOWED as e:
            assert str(e), f"case {k}: {type(e).__name__} without a message"
            outcomes["refused"] += 1
        except BaseException as e:  # noqa: BLE001 - what must never escape
            import traceback

            pytest.fail(f"case {k}: {type(e).__name__}: {e}\n{traceback.format_exc()}")
    print(f"fuzzed {cases} calls: {outcomes}")
    assert outcomes["returned"] > 0 and outcomes["refused"] > 0
