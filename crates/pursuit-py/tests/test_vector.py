"""The vector env: its layout, its same-step resets, its seeds, and the same games as the
parallel env's, whatever the number of threads."""

from __future__ import annotations

import gymnasium
import numpy as np
from conftest import CONFIGS

import pursuit


def play(venv, steps, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    obs, _ = venv.reset(seed=5)
    out.append(obs.copy())
    for _ in range(steps):
        obs, rewards, terms, truncs, infos = venv.step(rng.integers(0, 5, size=(venv.num_envs, venv.n_agents)))
        out += [obs.copy(), rewards.copy(), terms.copy(), truncs.copy(), infos["final_obs"][terms].copy()]
    return out


def test_the_layout_is_as_documented():
    venv = pursuit.VectorEnv(7, CONFIGS / "tiny.toml", threads=1)
    assert isinstance(venv, gymnasium.vector.VectorEnv)
    assert venv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.SAME_STEP
    obs, infos = venv.reset(seed=1)
    assert obs.shape == (7, 3, 6) and obs.dtype == np.float32
    assert venv.single_observation_space.shape == (3, 6) and venv.observation_space.shape == (7, 3, 6)
    assert venv.observation_space.contains(obs)
    actions = venv.action_space.sample()
    assert actions.shape == (7, 3)
    obs2, rewards, terms, truncs, infos = venv.step(actions)
    assert obs2 is obs, "the observations are the env's buffer, written in place"
    assert rewards.shape == (7, 3) and rewards.dtype == np.float32
    assert terms.shape == truncs.shape == (7,) and terms.dtype == np.bool_ and not truncs.any()
    assert venv.state().shape == (7, 18)
    assert np.array_equal(venv.state(), obs.reshape(7, 18))
    copying = pursuit.VectorEnv(7, CONFIGS / "tiny.toml", threads=1, copy=True)
    first, _ = copying.reset(seed=1)
    again, *_ = copying.step(actions)
    assert again is not first and np.array_equal(again, obs)


def test_the_same_seed_gives_the_same_bytes_on_one_and_two_threads():
    one = play(pursuit.VectorEnv(300, CONFIGS / "e1-default.toml", threads=1), 120)
    two = play(pursuit.VectorEnv(300, CONFIGS / "e1-default.toml", threads=2), 120)
    again = play(pursuit.VectorEnv(300, CONFIGS / "e1-default.toml", threads=2), 120)
    assert len(one) == len(two)
    for a, b, c in zip(one, two, again):
        assert a.tobytes() == b.tobytes() == c.tobytes()
    other = play(pursuit.VectorEnv(300, CONFIGS / "e1-default.toml", threads=1), 120, seed=1)
    assert any(a.tobytes() != b.tobytes() for a, b in zip(one, other))


def test_each_env_plays_the_parallel_envs_games_of_its_seeds_and_resets_in_the_same_step():
    n = 5
    venv = pursuit.VectorEnv(n, CONFIGS / "tiny.toml", threads=1, record=True)
    obs, _ = venv.reset(seed=9)
    envs = [pursuit.parallel_env(CONFIGS / "tiny.toml") for _ in range(n)]
    singles = []
    for i, env in enumerate(envs):
        o, info = env.reset(seed=venv.seeds[i])
        assert venv.seeds[i] == pursuit.game_seed(9, i)
        singles.append(o)
        assert np.array_equal(np.stack(list(o.values())), obs[i])
    games = [1] * n
    rng = np.random.default_rng(4)
    ended_games = 0
    for _ in range(150):
        actions = rng.integers(0, 5, size=(n, 3))
        obs, rewards, terms, truncs, infos = venv.step(actions)
        for i, env in enumerate(envs):
            o, r, t, _, _ = env.step(dict(zip(env.possible_agents, actions[i].tolist())))
            assert np.allclose(list(r.values()), rewards[i]) and list(r.values()) == rewards[i].tolist()
            assert all(t.values()) == terms[i]
            if terms[i]:
                ended_games += 1
                assert np.array_equal(np.stack(list(o.values())), infos["final_obs"][i]), "the last observation is kept"
                # The next game of env i: seed game_seed(9, k * n + i).
                seed = pursuit.game_seed(9, games[i] * n + i)
                games[i] += 1
                o, _ = env.reset(seed=seed)
                assert venv.seeds[i] == seed
                assert venv.rounds[i] == 0
            assert np.array_equal(np.stack(list(o.values())), obs[i])
            assert venv.rounds[i] == env.round
    assert ended_games > 20
    assert len(venv.take_games()) == ended_games and len(venv.take_games()) == 0
