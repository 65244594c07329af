"""A Python policy plays the game in the vector env, its games go through the paper's analysis.

The pursuers here are a few lines of numpy (each moves along the axis where the evader is
farther, read off its own observation); the evader is the project's greedy evader, loaded as a
player. Thousands of games are played at once in Rust, recorded, written as a folder of
games, and analysed (actions, behaviours, strategies), all in one process:

    pip install ./crates/pursuit-py
    python3 examples/python_policy.py --out out/python-policy

Open out/python-policy/games/analysis/analysis.md for the analysis; `pursuit render
out/python-policy/games --game 0` draws a game.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import pursuit

STAY, UP, DOWN, LEFT, RIGHT = range(5)


def chase(observations: np.ndarray, n_pursuers: int) -> np.ndarray:
    """Each pursuer steps towards the evader along the axis where it is farther.

    ``observations`` is ``(num_envs, n_agents, obs_dim)``; a pursuer's offset to the evader
    is the last pair of its observation. Returns ``(num_envs, n_pursuers)`` moves.
    """
    offset = observations[:, :n_pursuers, -2:]
    dx, dy = offset[..., 0], offset[..., 1]
    along_x = np.abs(dx) >= np.abs(dy)
    return np.where(along_x, np.where(dx > 0, RIGHT, LEFT), np.where(dy > 0, UP, DOWN)).astype(np.int64)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/python-policy"), help="output folder")
    parser.add_argument("--games", type=int, default=5000, help="games to play")
    parser.add_argument("--config", default=None, help="scenario file (default: the paper's game)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    t0 = time.perf_counter()
    venv = pursuit.VectorEnv(512, args.config, seed=args.seed, record=True)
    evader = pursuit.players.load("greedy", "evader", args.config)
    n_pursuers = venv.n_agents - 1
    obs, _ = venv.reset()
    games = pursuit.Games(venv.rules)
    while len(games) < args.games:
        actions = np.concatenate([chase(obs, n_pursuers), evader.act(obs)], axis=1)
        obs, rewards, terminations, truncations, infos = venv.step(actions)
        games.extend(venv.take_games())
    played = time.perf_counter() - t0
    summary = pursuit.records.write(
        args.out / "games", games, pursuers="python:chase", evader="greedy", seed=args.seed, overwrite=True
    )
    analysis = pursuit.analyze(args.out / "games", overwrite=True)
    head = analysis.headline
    print(f"{summary['games']} games played in {played:.2f} s: success {summary['success_rate']:.1%}, "
          f"mean capture {summary['mean_capture_steps'] or float('nan'):.2f} steps")
    if head.get("k"):
        print(f"K = {head['k']} strategies: " + "; ".join(head["strategies"]))
    print(f"analysis in {analysis.seconds:.1f} s -> {analysis.out / 'analysis.md'}; "
          f"total {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
