"""Many games stepped at once in Rust: ``pursuit.VectorEnv``, a ``gymnasium.vector.VectorEnv``.

Layout (every array is a buffer the env allocates once and overwrites on each step, as
PufferLib and EnvPool do: copy what you keep, or pass ``copy=True``):

========================  ===================================  =======
returned                  shape                                dtype
========================  ===================================  =======
observations              ``(num_envs, n_agents, obs_dim)``    float32
rewards                   ``(num_envs, n_agents)``             float32
terminations              ``(num_envs,)``                      bool
truncations               ``(num_envs,)``                      bool (always False)
actions (given)           ``(num_envs, n_agents)``             integer, 0-4 (0-6 in 3-D)
========================  ===================================  =======

Agents are in agent order along the second axis (``pursuer_0 ... pursuer_{n-1}``, then
``evader``): one env is one joint game, so ``single_observation_space`` is a ``Box`` of
shape ``(n_agents, obs_dim)`` and ``single_action_space`` a ``MultiDiscrete([5] * n_agents)``,
and the rewards have an agents axis.

Games that end reset themselves in the same step (Gymnasium's ``AutoresetMode.SAME_STEP``):
the ended env's row of ``observations`` is the new game's first observation, its last
observation is ``infos["final_obs"]`` (rows valid where ``infos["_final_obs"]``), and its
reward is the ended game's last. As in ``pursuit.ParallelEnv``, the escape after
``max_steps`` is a termination: ``truncations`` is always False.

Seeds: ``reset(seed=S)`` gives env ``i``'s ``k``-th game the seed ``game_seed(S, k *
num_envs + i)``, the same whatever ``threads``; ``env.seeds`` holds the seeds of the current games.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from pursuit import _native
from pursuit._settings import check_int, check_seed, load_rules

#: The most envs of one VectorEnv (the crate's limit).
MAX_ENVS = 1 << 16


class VectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` games of one game variant, stepped in Rust with the GIL released."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        config: Any = None,
        threads: int | None = None,
        seed: int | None = None,
        record: bool = False,
        copy: bool = False,
        **settings: Any,
    ):
        """``num_envs`` games of ``config`` and ``settings`` (see ``pursuit.load_rules``).

        ``threads``: worker threads (1 steps on the calling thread; default every core);
        ``seed``: the master seed of the first ``reset()`` without one (default: the scenario's
        seed); ``record``: keep every finished game for ``take_games()``; ``copy``: return
        copies of the buffers instead of the buffers.
        """
        self.rules = load_rules(config, **settings)
        self.num_envs = check_int("num_envs", num_envs, 1, MAX_ENVS)
        if threads is not None:
            threads = check_int("threads", threads, 1, 1024)
        self._core = _native.VecCore(self.rules, self.num_envs, threads, record)
        self.agents = list(self.rules.agents)
        self.n_agents = len(self.agents)
        lows, highs = zip(*(self.rules.observation_bounds(i) for i in range(self.n_agents)))
        self.single_observation_space = spaces.Box(
            np.array(lows, dtype=np.float32), np.array(highs, dtype=np.float32), dtype=np.float32
        )
        self.single_action_space = spaces.MultiDiscrete([self.rules.n_moves] * self.n_agents)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.copy = copy
        self._seed = self.rules.seed if seed is None else check_seed("seed", seed)
        self._obs = self._core.observations
        self._final = self._core.final_observations
        self._rewards = self._core.rewards
        self._terms = self._core.terminations
        self._truncs = self._core.truncations
        self._started = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts every env afresh (games being played are dropped)."""
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
        if seed is not None:
            self._seed = check_seed("seed", seed)
        self._core.reset(self._seed)
        self._started = True
        obs = self._obs.copy() if self.copy else self._obs
        return obs, {}

    def step(self, actions):
        """One round in every env; ``actions`` is ``(num_envs, n_agents)`` integers 0-4 (floats
        and bools are refused, not cast)."""
        actions = np.asarray(actions)
        top = self.rules.n_moves - 1
        if actions.dtype.kind not in "iu":
            raise TypeError(f"actions must be integers 0-{top}, got an array of {actions.dtype}")
        if actions.shape != (self.num_envs, self.n_agents):
            raise ValueError(f"actions must have shape ({self.num_envs}, {self.n_agents}) (num_envs, n_agents), got {actions.shape}")
        if actions.dtype.kind == "u" and (actions > top).any():
            env, agent = np.argwhere(actions > top)[0]
            raise ValueError(f"actions[{env}, {agent}]: the action of {self.agents[agent]} must be 0 to {top}, got {actions[env, agent]}")
        if actions.dtype != np.int64 or not actions.flags.c_contiguous:
            actions = np.ascontiguousarray(actions, dtype=np.int64)
        self._core.step(actions)
        infos = {"final_obs": self._final, "_final_obs": self._terms}
        if self.copy:
            infos = {k: v.copy() for k, v in infos.items()}
            return self._obs.copy(), self._rewards.copy(), self._terms.copy(), self._truncs.copy(), infos
        return self._obs, self._rewards, self._terms, self._truncs, infos

    def state(self) -> np.ndarray:
        """Every env's global state, ``(num_envs, n_agents * obs_dim)`` (a new array)."""
        return self._core.state()

    @property
    def rounds(self) -> np.ndarray:
        """Rounds played in each env's current game, ``(num_envs,)`` int32 (a buffer)."""
        return self._core.rounds

    @property
    def seeds(self) -> list[int]:
        """The seed of each env's current game."""
        return self._core.seeds

    def take_games(self) -> _native.Games:
        """The games finished since the last call (with ``record=True``), in the order they ended."""
        return self._core.take_games()

    def close_extras(self, **kwargs: Any):
        pass
