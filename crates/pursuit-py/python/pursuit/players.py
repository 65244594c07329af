"""The project's players, for a Python agent to meet: scripted, exact and learned.

``load(name, side)`` takes any name ``pursuit simulate --pursuers/--evader`` takes:
``random``, ``greedy``, ``optimal`` (the exact solver's), ``learned:RUN_DIR`` (the actors of a
training run) and ``best-response`` (the exact best response to the fixed player ``against``
of the other side). ``act`` is batched: observations ``(batch, n_agents, obs_dim)`` as
``VectorEnv`` gives them give moves ``(batch, n_moves)``; one game's ``(n_agents, obs_dim)``
gives ``(n_moves,)``; a ``ParallelEnv`` observation dict gives a dict of the side's agents'
moves. The best responses plan to the game's end and need ``rounds`` (``env.rounds`` or
``env.round``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pursuit import _native
from pursuit._settings import check_seed, load_rules


class Player:
    """One side's player: ``act(observations, rounds=None)``."""

    def __init__(self, native: _native.Player, agents: list[str], side: str):
        self._native = native
        self.side = side
        self.name = native.name
        all_agents = list(agents)
        self.all_agents = all_agents
        self.agents = all_agents[:-1] if side == "pursuers" else all_agents[-1:]

    def act(self, observations: Any, rounds: Any = None):
        if isinstance(observations, dict):
            missing = [a for a in self.all_agents if a not in observations]
            if missing:
                raise ValueError(f"observations has no entry for {missing}: give every agent's (an env's observation dict)")
            batch = np.stack([np.asarray(observations[a], dtype=np.float32) for a in self.all_agents])[None]
            moves = self._act(batch, rounds)[0]
            return {a: int(m) for a, m in zip(self.agents, moves)}
        obs = np.asarray(observations, dtype=np.float32)
        if obs.ndim not in (2, 3):
            raise ValueError(f"observations must be (n_agents, obs_dim) or (batch, n_agents, obs_dim), got shape {obs.shape}")
        if obs.ndim == 2:
            return self._act(obs[None], rounds)[0]
        return self._act(obs, rounds)

    def _act(self, obs: np.ndarray, rounds: Any) -> np.ndarray:
        if rounds is not None:
            r = np.asarray(rounds)
            if r.dtype.kind not in "iu" or r.ndim > 1:
                raise TypeError(f"rounds must be an integer or a batch of integers (env.rounds), got {rounds!r}")
            if r.size and (r.min() < 0 or r.max() > 2**31 - 1):
                raise ValueError(f"rounds must be 0 or more rounds played, got {rounds!r}")
            try:
                rounds = np.ascontiguousarray(np.broadcast_to(r.astype(np.int64), (obs.shape[0],)))
            except ValueError:
                raise ValueError(f"rounds has {r.size} entries for a batch of {obs.shape[0]}") from None
        return self._native.act(np.ascontiguousarray(obs, dtype=np.float32), rounds)

    def __repr__(self) -> str:
        return f"Player({self.name!r}, side={self.side!r})"


def load(name: str, side: str, config: Any = None, against: str | None = None, seed: int = 0, **settings: Any) -> Player:
    """The player ``name`` for ``side`` (``"pursuers"`` or ``"evader"``) of the game of
    ``config`` and ``settings``; ``against`` is the fixed player a ``best-response`` answers;
    ``seed`` seeds the ``random`` player."""
    rules = load_rules(config, **settings)
    return Player(_native.Player(rules, name, side, against, check_seed("seed", seed)), rules.agents, side)
