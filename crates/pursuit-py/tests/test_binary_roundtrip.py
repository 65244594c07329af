"""The Python envs and players against folders the binary wrote: the same seed gives the same
game, and the same players play it the same way."""

from __future__ import annotations

import numpy as np
from conftest import CONFIGS, run

import pursuit
from pursuit import records


def test_reset_with_a_games_seed_gives_its_start_and_the_greedy_players_replay_it(greedy_folder):
    rec = records.load(greedy_folder)
    env = pursuit.parallel_env(CONFIGS / "e1-default.toml")
    pursuers = pursuit.players.load("greedy", "pursuers")
    evader = pursuit.players.load("greedy", "evader")
    traj = rec.trajectories
    for game in rec.games.itertuples():
        obs, infos = env.reset(seed=int(game.seed))
        assert infos["evader"]["seed"] == game.seed
        rows = traj[traj.game == game.game]
        expected = rows[["x", "y"]].to_numpy().reshape(-1, 3, 2)
        assert np.array_equal(np.array(env.positions), expected[0]), f"game {game.game}: start"
        t = 0
        while env.agents:
            actions = {**pursuers.act(obs), **evader.act(obs)}
            obs, rewards, terms, truncs, _ = env.step(actions)
            t += 1
            assert np.array_equal(np.array(env.positions), expected[t]), f"game {game.game}: step {t}"
        assert t == game.steps
        assert env.outcome().startswith("captured") == bool(game.captured)
        if game.captured:
            assert f"by {game.capturer} " in env.outcome() and f"({game.capture_location})" in env.outcome()


def test_the_vector_envs_first_games_are_the_simulated_set(greedy_folder):
    rec = records.load(greedy_folder)
    n = len(rec.games)
    for threads in (1, 2):
        venv = pursuit.VectorEnv(n, CONFIGS / "e1-default.toml", threads=threads, seed=11, record=True)
        pursuers = pursuit.players.load("greedy", "pursuers")
        evader = pursuit.players.load("greedy", "evader")
        obs, _ = venv.reset()
        assert venv.seeds == [int(s) for s in rec.games.seed], "env i's first game is game i of the set"
        first = {}
        for _ in range(60):
            actions = np.concatenate([pursuers.act(obs), evader.act(obs)], axis=1)
            obs, rewards, terms, truncs, infos = venv.step(actions)
        games = venv.take_games()
        for seed, steps, captured in zip(games.seeds, games.steps, games.captured):
            first.setdefault(seed, (steps, captured))
        for game in rec.games.itertuples():
            assert first[int(game.seed)] == (game.steps, bool(game.captured)), f"game {game.game}, threads {threads}"


def test_learned_players_in_python_play_as_the_binary_plays_them(tiny_run, fresh):
    out = fresh / "learned"
    run("simulate", "--config", str(CONFIGS / "tiny.toml"), "--pursuers", f"learned:{tiny_run}",
        "--evader", "greedy", "--games", "40", "--seed", "5", "--out", str(out))
    rec = records.load(out)
    env = pursuit.parallel_env(CONFIGS / "tiny.toml")
    pursuers = pursuit.players.load(f"learned:{tiny_run}", "pursuers", CONFIGS / "tiny.toml")
    evader = pursuit.players.load("greedy", "evader", CONFIGS / "tiny.toml")
    for game in rec.games.itertuples():
        obs, _ = env.reset(seed=int(game.seed))
        moves = []
        while env.agents:
            actions = {**pursuers.act(obs), **evader.act(obs)}
            moves.append([actions[a] for a in env.possible_agents])
            obs, *_ = env.step(actions)
        names = rec.trajectories[rec.trajectories.game == game.game]["move"].to_numpy().reshape(-1, 3)[:-1]
        assert [[pursuit.MOVES[m] for m in row] for row in moves] == names.tolist(), f"game {game.game}"


def test_the_best_response_evader_outlasts_the_greedy_evader_and_needs_the_round():
    config = CONFIGS / "tiny.toml"
    greedy = pursuit.players.load("greedy", "pursuers", config)
    best = pursuit.players.load("best-response", "evader", config, against="greedy")
    plain = pursuit.players.load("greedy", "evader", config)
    try:
        best.act(np.zeros((1, 3, 6), np.float32))
        raise AssertionError("a best response without rounds must be refused")
    except ValueError as e:
        assert "pass rounds" in str(e)
    lengths = {}
    for name, evader in (("best", best), ("greedy", plain)):
        env = pursuit.parallel_env(config)
        total = 0
        for seed in range(30):
            obs, _ = env.reset(seed=seed)
            while env.agents:
                obs, *_ = env.step({**greedy.act(obs), **evader.act(obs, rounds=env.round)})
            total += env.round
        lengths[name] = total
    assert lengths["best"] > lengths["greedy"], lengths
