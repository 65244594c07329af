"""The game as a PettingZoo ``ParallelEnv`` (and, through PettingZoo's conversion, an AEC env).

Agents are ``pursuer_0 ... pursuer_{n-1}`` and ``evader``. Observations are ``Box(float32)``
in the crate's layout (``[x_i, y_i, dx_1, dy_1, ...]``: own cell, then every other agent's
offset in agent order, scaled by ``1 / (max(width, height) - 1)``); actions are
``Discrete(5)`` in the crate's move order (0 stay, 1 up (+y), 2 down, 3 left, 4 right). The
global ``state()`` is every observation concatenated in agent order.

**Termination, not truncation.** The game ends at a capture or when ``max_steps`` rounds have
passed; both are the game's own end (the escape pays the evader ``+D_L`` and the pursuers
``-D_L``: a rule of the game, not a cut-off of an endless task), so both set
``terminations`` for every agent and ``truncations`` stays ``False``. A learner that
bootstraps on ``truncations`` only gets the value of the game right this way. PettingZoo's
``max_cycles`` is accepted as another name for ``max_steps``.

**Seeds.** ``reset(seed=S)`` plays the game of seed ``S``: the start ``pursuit simulate``
gives its game of that seed (the ``seed`` column of ``games.csv``). Each ``reset()`` without a
seed plays the next game of the set of master seed ``S``: seeds ``game_seed(S, 1)``,
``game_seed(S, 2)``, ... (a first ``reset()`` with no seed ever given draws ``S`` from the
operating system, as Gymnasium does). ``options={"start": {"pursuers": [[x, y], ...],
"evader": [x, y]}}`` starts from given cells instead (checked as the ``start`` setting is);
other option keys are ignored.
"""

from __future__ import annotations

import functools
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv as _PettingZooParallelEnv
from pettingzoo.utils import parallel_to_aec

from pursuit import _native
from pursuit._settings import MAX_SEED, check_seed, load_rules


class ParallelEnv(_PettingZooParallelEnv):
    """Two (or ``n_pursuers``) pursuers and one evader on a grid, all moving at once."""

    metadata = {
        "name": "pursuit_v1",
        "render_modes": ["human", "ansi", "rgb_array"],
        "render_fps": 4,
        "is_parallelizable": True,
    }

    def __init__(self, config: Any = None, render_mode: str | None = None, record: bool = False, **settings: Any):
        """The game of ``config`` and ``settings`` (see ``pursuit.load_rules``).

        With ``record=True`` every finished game is kept, and ``take_games()`` hands them over
        for ``pursuit.records.write``.
        """
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.rules = load_rules(config, **settings)
        self.render_mode = render_mode
        self.possible_agents = list(self.rules.agents)
        self.agents: list[str] = []
        self._core = _native.Core(self.rules, record)
        self._observation_spaces = {}
        lows, highs = [], []
        for i, agent in enumerate(self.possible_agents):
            low, high = self.rules.observation_bounds(i)
            low, high = np.array(low, dtype=np.float32), np.array(high, dtype=np.float32)
            self._observation_spaces[agent] = spaces.Box(low, high, dtype=np.float32)
            lows.append(low)
            highs.append(high)
        self._action_spaces = {agent: spaces.Discrete(self.rules.n_moves) for agent in self.possible_agents}
        self.state_space = spaces.Box(np.concatenate(lows), np.concatenate(highs), dtype=np.float32)
        self._master: int | None = None
        self._games = 0

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
        if seed is not None:
            self._master, self._games = check_seed("seed", seed), 0
            game = self._master
        else:
            if self._master is None:
                self._master = int(np.random.SeedSequence().entropy) % MAX_SEED
                self._games = 0
            else:
                self._games += 1
            game = self._master if self._games == 0 else _native.game_seed(self._master, self._games)
        start = (options or {}).get("start")
        obs = self._core.reset(game, start)
        self.agents = self.possible_agents[:]
        infos = {agent: {"seed": game} for agent in self.agents}
        return dict(zip(self.agents, obs)), infos

    def step(self, actions: dict[str, int]):
        agents = self.agents
        if not agents:
            raise RuntimeError("step() with no agents: the game has ended (or not started); call reset()")
        try:
            moves = [actions[agent] for agent in agents]
        except KeyError as missing:
            raise ValueError(f"no action for {missing.args[0]}: every agent acts every round") from None
        unknown = [a for a in actions if a not in agents]
        if unknown:
            raise ValueError(f"actions for {unknown}, not agents of this game ({agents})")
        top = self.rules.n_moves - 1
        order = ", ".join(f"{i} {name}" for i, name in enumerate(_native.MOVES_3D[: top + 1]))
        for agent, m in zip(agents, moves):
            a = np.asarray(m)
            if a.ndim != 0 or a.dtype.kind not in "iu":
                raise TypeError(f"the action of {agent} must be an integer 0-{top}, got {type(m).__name__} {m!r}")
            if not 0 <= int(a) <= top:
                raise ValueError(f"the action of {agent} must be 0 to {top} ({order}), got {int(a)}")
        moves = [int(m) for m in moves]
        obs, rewards, done = self._core.step(moves)
        observations = dict(zip(agents, obs))
        reward = dict(zip(agents, rewards))
        terminations = dict.fromkeys(agents, done)
        truncations = dict.fromkeys(agents, False)
        infos = {agent: {} for agent in agents}
        if done:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, reward, terminations, truncations, infos

    def state(self) -> np.ndarray:
        return self._core.state()

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: pass render_mode='ansi', 'rgb_array' or 'human'")
            return None
        if self.render_mode == "rgb_array":
            return self._core.rgb()
        text = self._core.ansi()
        if self.render_mode == "human":
            print(text)
            return None
        return text

    def close(self):
        pass

    @property
    def round(self) -> int:
        """Rounds played in the current game."""
        return self._core.round

    @property
    def positions(self) -> list[tuple[int, int]]:
        """Every agent's cell, in agent order."""
        return self._core.positions

    def outcome(self) -> str:
        """``running``, or how the game ended (``captured by pursuer_1 at step 9 (corner)``)."""
        return self._core.outcome()

    def take_games(self) -> _native.Games:
        """The games finished since the last call (with ``record=True``)."""
        return self._core.take_games()


def parallel_env(config: Any = None, **kwargs: Any) -> ParallelEnv:
    """``ParallelEnv(config, **kwargs)``, PettingZoo's usual constructor."""
    return ParallelEnv(config, **kwargs)


def env(config: Any = None, **kwargs: Any):
    """The AEC form: PettingZoo's ``parallel_to_aec`` of the parallel env (order enforced)."""
    return parallel_to_aec(ParallelEnv(config, **kwargs))


