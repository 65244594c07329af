"""The game in three dimensions from Python (SPEC section 10): PettingZoo's own tests on 3-D
games, the spaces of seven moves and three coordinates per agent, a vector of 3-D games
recorded, written, loaded with ``z`` and replayed to the same bytes, and learned and exact
players of a 3-D game; a move 5 or 6 of a 2-D game refused."""

from __future__ import annotations

import types

import numpy as np
import pytest
from conftest import run
from gymnasium import spaces
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
    state_test,
)

import pursuit
from pursuit import records

CUBE = {"width": 5, "height": 6, "depth": 4, "max_steps": 30}
GAMES = [
    pytest.param(CUBE, id="cube"),
    pytest.param({**CUBE, "boundary": "free", "evader_speed": 2}, id="free-cube-speed-2"),
    pytest.param(
        {**CUBE, "obstacles": [{"x": 0, "y": 0, "z": 1, "width": 2, "height": 2, "depth": 2}]}, id="cube-with-a-box"
    ),
]


@pytest.mark.parametrize("game", GAMES)
def test_pettingzoos_own_tests_pass_in_3d(game):
    parallel_api_test(pursuit.parallel_env(**game), num_cycles=500)
    api_test(pursuit.env(**game), num_cycles=500)
    parallel_seed_test(lambda: pursuit.parallel_env(**game), num_cycles=300)
    seed_test(lambda: pursuit.env(**game), num_cycles=300)
    state_test(pursuit.env(**game), pursuit.parallel_env(**game), num_cycles=100)


def test_max_cycles_in_3d():
    # The pursuers start in far corners of a 20 x 20 x 20 cube: no capture before max_cycles.
    far = {"width": 20, "height": 20, "depth": 20, "start": {"pursuers": [[0, 0, 0], [19, 19, 19]], "evader": [10, 9, 10]}}
    mod = types.SimpleNamespace(
        parallel_env=lambda **kw: pursuit.parallel_env(**far, **kw), env=lambda **kw: pursuit.env(**far, **kw)
    )
    max_cycles_test(mod)


def test_render_in_3d_draws_the_perspective_view_and_its_projections():
    render_test(lambda render_mode=None: pursuit.env(**CUBE, render_mode=render_mode))
    env = pursuit.parallel_env(**CUBE, render_mode="rgb_array")
    env.reset(seed=1)
    image = env.render()
    # The 3-D figure (pursuit_plot::render::SIZE_3D): the perspective view beside the three
    # projections, with the agents' colours drawn.
    assert image.shape == (900, 1300, 3) and image.dtype == np.uint8
    colours = {tuple(c) for c in image.reshape(-1, 3)[::7]}
    assert (214, 39, 40) in colours and (44, 160, 44) in colours, "pursuer_0 red and the evader green are drawn"


def test_the_spaces_have_seven_moves_and_three_coordinates_per_agent():
    env = pursuit.parallel_env(**CUBE)
    observations, _ = env.reset(seed=3)
    assert env.action_space("pursuer_0") == spaces.Discrete(7)
    assert observations["evader"].shape == (9,)
    assert all(len(p) == 3 for p in env.unwrapped._core.positions)
    flat = pursuit.parallel_env()
    flat.reset(seed=3)
    assert flat.action_space("pursuer_0") == spaces.Discrete(5)
    assert all(len(p) == 2 for p in flat.unwrapped._core.positions), "a 2-D game keeps its (x, y) tuples"
    # A move 5 (ascend) is a move of the cube, not of the plane.
    with pytest.raises(ValueError, match=r"must be 0 to 4 \(0 stay, 1 up, 2 down, 3 left, 4 right\), got 5"):
        flat.step({"pursuer_0": 5, "pursuer_1": 0, "evader": 0})


def test_3d_games_recorded_in_python_load_with_z_and_replay_to_the_same_bytes(fresh):
    venv = pursuit.VectorEnv(8, threads=1, seed=4, record=True, **CUBE)
    assert venv.single_action_space == spaces.MultiDiscrete([7, 7, 7])
    assert venv.single_observation_space.shape == (3, 9)
    rng = np.random.default_rng(0)
    venv.reset()
    for _ in range(80):
        venv.step(rng.integers(0, 7, size=(8, 3)))
    games = venv.take_games()
    assert len(games) > 10
    records.write(fresh / "cube", games, pursuers="numpy-random", evader="numpy-random", seed=4)
    rec = records.load(fresh / "cube")
    traj = rec.trajectories
    assert list(traj.columns) == ["game", "step", "agent", "role", "x", "y", "z", "move"]
    assert str(traj.z.dtype) == "int32" and traj.z.max() > 0, "agents leave the bottom layer"
    assert {"ascend", "descend"} <= set(traj.move.dropna().astype(str))
    assert list(rec.games.capture_location.cat.categories) == ["corner", "edge", "face", "interior"]
    # The binary reads the folder whole and analyses it.
    run("analyze", str(fresh / "cube"), "--out", str(fresh / "analysis"))
    assert "on a 5 x 6 x 4 grid" in (fresh / "analysis" / "analysis.md").read_text()
    # The table goes back to the same games, byte for byte.
    again = records.games_from_trajectories(traj, seeds=rec.games.seed, **CUBE)
    records.write(fresh / "again", again, pursuers="numpy-random", evader="numpy-random", seed=4)
    for name in ("trajectories.csv", "games.csv", "summary.json"):
        assert (fresh / "again" / name).read_bytes() == (fresh / "cube" / name).read_bytes(), name
    pl = pytest.importorskip("polars")
    polars = records.load(fresh / "cube", backend="polars").trajectories
    assert polars.columns == list(traj.columns) and polars["z"].dtype == pl.Int32


def test_learned_and_exact_players_of_a_3d_game(fresh):
    config = fresh / "cube.toml"
    config.write_text('name = "cube"\nseed = 2\n[game]\nwidth = 4\nheight = 3\ndepth = 3\nmax_steps = 12\n')
    out = fresh / "run"
    run("train", "--config", str(config), "--set", "train.episodes=200", "--set", "train.hidden=32", "--out", str(out))
    venv = pursuit.VectorEnv(4, config, threads=1, seed=1)
    obs, _ = venv.reset()
    for name, side in [(f"learned:{out}", "pursuers"), ("optimal", "evader"), ("greedy", "pursuers")]:
        player = pursuit.players.load(name, side, config)
        moves = player.act(obs, rounds=np.zeros(4, dtype=np.int64))
        assert moves.shape == (4, 2 if side == "pursuers" else 1) and moves.min() >= 0 and moves.max() < 7
    with pytest.raises(ValueError, match="trained on a 3-D game and this one is 2-D"):
        pursuit.players.load(f"learned:{out}", "pursuers")
