"""Settings from Python are checked by the crate's rules, and refused in the command line's words."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS, run

import pursuit

# (keyword settings, the same as --set arguments)
BAD = [
    ({"width": 1}, ["game.width=1"]),
    ({"widht": 8}, ["game.widht=8"]),
    ({"boundary": "round"}, ["game.boundary=round"]),
    ({"n_pursuers": 0}, ["game.n_pursuers=0"]),
    ({"max_steps": 0}, ["game.max_steps=0"]),
    ({"obstacles": [{"x": 40, "y": 0, "width": 1, "height": 1}]}, ["game.obstacles=[{x=40,y=0,width=1,height=1}]"]),
    ({"start": {"pursuers": [[4, 4]], "evader": [4, 4]}}, ["game.start={pursuers=[[4,4]],evader=[4,4]}"]),
]


@pytest.mark.parametrize("settings,sets", BAD, ids=[next(iter(s)) for s, _ in BAD])
def test_a_bad_setting_is_a_value_error_with_the_command_lines_text(settings, sets, tmp_path):
    config = CONFIGS / "e1-default.toml"
    with pytest.raises(ValueError) as raised:
        pursuit.parallel_env(config, **settings)
    args = ["simulate", "--config", str(config), "--games", "1", "--out", str(tmp_path / "x")]
    for s in sets:
        args += ["--set", s]
    proc = run(*args, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: {raised.value}"
    # The vector env and the players take the same settings the same way.
    with pytest.raises(ValueError, match=str(raised.value)[:40].replace("(", r"\(").replace(")", r"\)")):
        pursuit.VectorEnv(2, config, **settings)


def test_settings_come_from_a_file_a_dict_and_keywords():
    env = pursuit.parallel_env(CONFIGS / "tiny.toml", max_steps=7)
    assert env.rules.max_steps == 7 and env.rules.name == "tiny" and env.rules.seed == 7
    env = pursuit.parallel_env({"width": 6, "height": 5, "boundary": "semi"}, n_pursuers=3)
    assert env.possible_agents == ["pursuer_0", "pursuer_1", "pursuer_2", "evader"]
    assert env.observation_space("evader").shape == (8,)
    assert env.rules.config_json().count('"boundary":"semi"') == 1
    with pytest.raises(TypeError, match="config must be"):
        pursuit.parallel_env(42)
    with pytest.raises(ValueError, match="give one of them"):
        pursuit.parallel_env(max_cycles=3, max_steps=4)
    with pytest.raises(ValueError, match="render_mode must be one of"):
        pursuit.parallel_env(render_mode="video")


def test_bad_actions_and_starts_are_refused_before_the_game_moves():
    env = pursuit.parallel_env(CONFIGS / "tiny.toml")
    with pytest.raises(RuntimeError, match="call reset"):
        env.step({})
    env.reset(seed=1)
    before = env.positions
    for actions, says in [
        ({"pursuer_0": 5, "pursuer_1": 0, "evader": 0}, "the action of pursuer_0 must be 0 to 4"),
        ({"pursuer_0": -1, "pursuer_1": 0, "evader": 0}, "got -1"),
        ({"pursuer_0": 0, "pursuer_1": 0}, "no action for evader"),
    ]:
        with pytest.raises(ValueError, match=says):
            env.step(actions)
    assert env.positions == before and env.round == 0
    with pytest.raises(ValueError, match="puts pursuer_0 on \\(4, 0\\), which is not a free cell"):
        env.reset(options={"start": {"pursuers": [[4, 0], [0, 0]], "evader": [2, 2]}})
    with pytest.raises(ValueError, match="options\\[\"start\"\\] must be"):
        env.reset(options={"start": {"pursuers": [[1, 0]]}})
    with pytest.raises(ValueError, match="seed must be"):
        env.reset(seed=-1)
    venv = pursuit.VectorEnv(4, CONFIGS / "tiny.toml", threads=1)
    venv.reset(seed=0)
    buffer = venv.step(np.zeros((4, 3), np.int64))[0]
    snapshot = buffer.copy()
    with pytest.raises(ValueError, match="shape \\(4, 3\\)"):
        venv.step(np.zeros((3, 3), np.int64))
    bad = np.zeros((4, 3), np.int64)
    bad[2, 1] = 9
    with pytest.raises(ValueError, match="actions\\[2, 1\\]: the action of pursuer_1"):
        venv.step(bad)
    assert np.array_equal(buffer, snapshot), "a refused step moves nothing"
    with pytest.raises(ValueError, match="num_envs must be"):
        pursuit.VectorEnv(0)
    with pytest.raises(ValueError, match="threads"):
        pursuit.VectorEnv(2, threads=0)


def test_bad_player_names_are_refused_with_the_known_players():
    with pytest.raises(ValueError, match="unknown player 'smart' \\(known players: random, greedy"):
        pursuit.players.load("smart", "pursuers")
    with pytest.raises(ValueError, match="side must be"):
        pursuit.players.load("greedy", "hunters")
    with pytest.raises(ValueError, match="needs the fixed player"):
        pursuit.players.load("best-response", "evader")
    with pytest.raises(ValueError, match="/no/such/run"):
        pursuit.players.load("learned:/no/such/run", "pursuers")
    greedy = pursuit.players.load("greedy", "pursuers", CONFIGS / "tiny.toml")
    with pytest.raises(ValueError, match="observations must have shape \\(batch, 3, 6\\)"):
        greedy.act(np.zeros((2, 3, 5), np.float32))
    with pytest.raises(ValueError, match="observations\\[0\\]: pursuer_0 would be on \\(4, 0\\), not a cell"):
        greedy.act(np.array([[[1.0, 0, 0, 0, 0, 0]] * 3], np.float32))


def test_a_buffer_made_read_only_is_refused_not_a_crash():
    venv = pursuit.VectorEnv(2, CONFIGS / "tiny.toml", threads=1)
    obs, _ = venv.reset(seed=0)
    obs.flags.writeable = False
    with pytest.raises(RuntimeError, match="must stay writable"):
        venv.step(np.zeros((2, 3), np.int64))


def test_optimal_players_with_random_ties_are_seeded_and_varied():
    # `optimal:random-ties` breaks ties among the optimal moves from the player's seed: the same
    # seed gives the same moves, another seed other moves somewhere.
    tiny = CONFIGS / "tiny.toml"
    env = pursuit.parallel_env(tiny)
    obs = []
    for seed in range(40):
        o, _ = env.reset(seed=seed)
        obs.append(np.stack([o[a] for a in env.possible_agents]))
    obs = np.stack(obs)
    for side in ("pursuers", "evader"):
        one = pursuit.players.load("optimal:random-ties", side, tiny, seed=1)
        same = pursuit.players.load("optimal:random-ties", side, tiny, seed=1)
        other = pursuit.players.load("optimal:random-ties", side, tiny, seed=2)
        a = one.act(obs)
        assert np.array_equal(a, same.act(obs))
        assert not np.array_equal(a, other.act(obs)), side
    with pytest.raises(ValueError, match="the one it takes is random-ties"):
        pursuit.players.load("optimal:random", "pursuers", tiny)
