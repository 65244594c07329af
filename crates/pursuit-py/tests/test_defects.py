"""Regression tests of the Python package, each named after the defect it pins (issue 25;
``shared/defects-found.md``: C6, C7, W5, W6, W7, W8, U9): what a careless or hostile caller
gets is a clear exception naming the argument and the rule, never a PanicException, a wrapped
value or a silently wrong result."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import CONFIGS

import pursuit
from pursuit import records

TINY = str(CONFIGS / "tiny.toml")


def test_c6_state_and_render_before_reset_are_runtime_errors():
    for mode in (None, "ansi", "rgb_array", "human"):
        env = pursuit.parallel_env(TINY, render_mode=mode)
        with pytest.raises(RuntimeError, match=r"state\(\) before reset\(\)"):
            env.state()
        if mode is not None:
            with pytest.raises(RuntimeError, match=r"render\(\) before reset\(\)"):
                env.render()


@pytest.mark.parametrize("name", ["greedy", "optimal", "random"])
@pytest.mark.parametrize("side", ["pursuers", "evader"])
def test_c7_w6_observations_that_no_game_gives_are_refused(name, side):
    player = pursuit.players.load(name, side, TINY)
    for value, says in [(np.inf, "not a finite number"), (np.nan, "not a finite number"),
                        (1e9, "farther than any game"), (0.37, "not a whole number of cells")]:
        with pytest.raises(ValueError, match=says):
            player.act(np.full((2, 3, 6), value, np.float32))
    # A real observation still plays.
    env = pursuit.parallel_env(TINY)
    obs, _ = env.reset(seed=3)
    assert player.act(np.stack([obs[a] for a in env.possible_agents])).shape == ((2,) if side == "pursuers" else (1,))


def test_c7_a_learned_and_a_best_response_player_refuse_them_too(tiny_run):
    learned = pursuit.players.load(f"learned:{tiny_run}", "pursuers", TINY)
    with pytest.raises(ValueError, match="not a finite number"):
        learned.act(np.full((1, 3, 6), np.inf, np.float32))
    br = pursuit.players.load("best-response", "evader", TINY, against="greedy")
    with pytest.raises(ValueError, match="farther than any game"):
        br.act(np.full((1, 3, 6), 1e9, np.float32), rounds=[0])


def test_w5_float_bool_and_wrapped_actions_are_refused_not_cast():
    env = pursuit.VectorEnv(4, TINY, threads=1)
    env.reset(seed=1)
    for actions in (np.full((4, 3), 1.9), np.ones((4, 3), bool), np.full((4, 3), np.nan)):
        with pytest.raises(TypeError, match="actions must be integers 0-4"):
            env.step(actions)
    with pytest.raises(ValueError, match=r"must be 0 to 4, got 9223372036854775809"):
        env.step(np.full((4, 3), 2**63 + 1, np.uint64))
    with pytest.raises(ValueError, match=r"shape \(4, 3\)"):
        env.step(np.zeros(12, np.int64))
    env.step(np.zeros((4, 3), np.uint8))  # unsigned integers in range are actions


def test_w7_a_trajectories_table_keeps_its_seeds_cells_and_numbering(fresh):
    env = pursuit.parallel_env(TINY, record=True)
    for seed in (5, 6, 7):
        env.reset(seed=seed)
        while env.agents:
            env.step({a: 0 for a in env.agents})
    first = fresh / "first"
    records.write(first, env.take_games(), config=TINY)
    loaded = records.load(first)
    assert loaded.games["seed"].tolist() == [5, 6, 7]
    # Load, then write: the seeds survive (they were all written as 0).
    again = fresh / "again"
    records.write(again, loaded)
    assert records.load(again).games["seed"].tolist() == [5, 6, 7]
    # A table with its seeds given.
    table = fresh / "table"
    records.write(table, loaded.trajectories, config=TINY, seeds=[5, 6, 7])
    assert records.load(table).games["seed"].tolist() == [5, 6, 7]
    with pytest.raises(ValueError, match="3 seeds for 3 games|1 seeds for 3 games"):
        records.write(fresh / "x", loaded.trajectories, config=TINY, seeds=[1])
    # A cell that its moves do not reach is refused (it was ignored: the replay was written).
    moved = loaded.trajectories.copy()
    at = moved.index[(moved["game"] == 0) & (moved["step"] == 1) & (moved["agent"] == "pursuer_0")][0]
    moved.loc[at, "x"] = moved.loc[at, "x"] + 1
    with pytest.raises(ValueError, match="step 1: pursuer_0 is at"):
        records.write(fresh / "y", moved, config=TINY, seeds=[5, 6, 7])
    # Ids 0, 10, 20 are not renumbered silently.
    spaced = loaded.trajectories.assign(game=loaded.trajectories["game"] * 10)
    with pytest.raises(ValueError, match="game ids are 0, 10, 20"):
        records.write(fresh / "z", spaced, config=TINY)
    records.write(fresh / "z", spaced, config=TINY, renumber=True, seeds=[5, 6, 7])
    # A NaN cell is named, not an OverflowError.
    nan = loaded.trajectories.astype({"x": "float64"})
    nan.loc[at, "x"] = np.nan
    with pytest.raises(ValueError, match="x of row .* not an integer"):
        records.write(fresh / "w", nan, config=TINY)


def test_w8_polars_dtypes_do_not_depend_on_the_folders_format(fresh):
    pl = pytest.importorskip("polars")
    env = pursuit.parallel_env(TINY, record=True)
    env.reset(seed=2**63 + 5)
    while env.agents:
        env.step({a: 0 for a in env.agents})
    games = env.take_games()
    with_parquet, csv_only = fresh / "p", fresh / "c"
    records.write(with_parquet, games, config=TINY)
    records.write(csv_only, games, config=TINY, parquet=False)
    a, b = records.load(with_parquet, backend="polars"), records.load(csv_only, backend="polars")
    assert a.games.schema == b.games.schema and a.trajectories.schema == b.trajectories.schema
    assert a.games.schema["seed"] == pl.UInt64 and a.games.schema["steps"] == pl.Int32
    assert a.games["seed"].to_list() == b.games["seed"].to_list() == [2**63 + 5]
    assert a.trajectories.equals(b.trajectories) and a.games.equals(b.games)


def test_u9_arguments_are_named_with_their_rule(fresh):
    cases = [
        (lambda: pursuit.load_rules(width=10**30), ValueError, "width: .* is outside"),
        (lambda: pursuit.load_rules(seed=2**64), ValueError, "seed must be an integer from 0 to 2\\*\\*64 - 1"),
        (lambda: pursuit.load_rules(seed=-1), ValueError, "seed must be an integer"),
        (lambda: pursuit.VectorEnv(4, TINY, seed=-1), ValueError, "seed must be 0 to"),
        (lambda: pursuit.VectorEnv(-2, TINY), ValueError, "num_envs must be 1 to"),
        (lambda: pursuit.VectorEnv(3.7, TINY), TypeError, "num_envs must be an integer"),
        (lambda: pursuit.VectorEnv(2, TINY, threads=0), ValueError, "threads must be 1 to 1024"),
        (lambda: pursuit.stats.interval([0.1, 0.2], "mean", reps=2**63), ValueError, "reps must be 1 to"),
        (lambda: pursuit.stats.interval([0.1, 0.2], "mean", reps=-1), ValueError, "reps must be 1 to"),
        (lambda: pursuit.players.load("random", "evader", TINY, seed=-3), ValueError, "seed must be 0 to"),
        (lambda: pursuit.game_seed(-1, 0), ValueError, "master must be 0 to"),
        (lambda: records.load(CONFIGS / "tiny.toml"), NotADirectoryError, "is a file, not a folder of games"),
    ]
    for make, kind, says in cases:
        with pytest.raises(kind, match=says):
            make()
    # numpy scalars are their values.
    assert pursuit.load_rules(rho=np.float32(0.5), seed=np.uint64(2**64 - 1)).seed == 2**64 - 1
    assert pursuit.load_rules(seed=2**63).seed == 2**63
    env = pursuit.parallel_env(TINY)
    with pytest.raises(TypeError, match="options must be a dict"):
        env.reset(options=[1, 2])
    with pytest.raises(TypeError, match="seed must be an integer"):
        env.reset(seed=1.7)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="not agents of this game"):
        env.step({**{a: 0 for a in env.agents}, "pursuer_9": 0})
    assert isinstance(pursuit.game_seed(3, 4), int)
    _ = pd


def test_structure_an_analysis_written_from_python_is_the_binarys_to_replace(fresh, greedy_folder):
    """The marker records the folder's kind apart from the command (issue 25): an analysis
    written by ``pursuit.analyze`` was refused by ``pursuit analyze --overwrite`` as "written
    by `pursuit python analyze`"."""
    from conftest import run

    out = fresh / "analysis"
    pursuit.analyze(greedy_folder, out)
    run("analyze", str(greedy_folder), "--out", str(out), "--overwrite")
    # And a folder of games from Python is simulate's to replace.
    env = pursuit.parallel_env(TINY, record=True)
    env.reset(seed=1)
    while env.agents:
        env.step({a: 0 for a in env.agents})
    games = fresh / "games"
    records.write(games, env.take_games())
    run("simulate", "--config", TINY, "--games", "3", "--out", str(games), "--overwrite")


def test_c7_the_farthest_observation_accepted_plays_without_overflow():
    """At the bound of what an observation may describe, every player's arithmetic stays in
    range (the review of issue 25: sums of distances overflowed i32 below the first bound)."""
    env = pursuit.parallel_env(TINY, boundary="free")
    for seed in range(100):
        obs, _ = env.reset(seed=seed)
        x = env.positions[0][0]
        if x > 0:
            break
    unit = float(obs["pursuer_0"][0]) / x  # the scale of one cell
    far = 2**21 * unit
    o = np.tile(np.array([far, far, far, far, -far, -far], np.float32), (1, 3, 1))
    for name, side in [("greedy", "pursuers"), ("greedy", "evader"), ("random", "pursuers")]:
        player = pursuit.players.load(name, side, TINY, boundary="free")
        assert player.act(o).shape[0] == 1
