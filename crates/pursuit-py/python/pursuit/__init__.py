"""pursuit: the pursuit-evasion grid game of Xu and Dang (Scientific Reports 2025) for
multi-agent learning, over the Rust crates of the project.

- ``pursuit.parallel_env(config=None, **settings)``: the game as a PettingZoo ``ParallelEnv``
  (``pursuit.env`` is its AEC form); registered as ``pursuit/Pursuit-v1`` in PettingZoo's
  registries.
- ``pursuit.VectorEnv(num_envs, config=None, threads=None, seed=None)``: many games stepped at
  once in Rust, a ``gymnasium.vector.VectorEnv``.
- ``pursuit.records``: folders of games as DataFrames (``load``), and games played in Python
  written as folders (``write``).
- ``pursuit.players``: the project's scripted, exact and learned players (``load``).
- ``pursuit.analyze(folder)``: the paper's behaviour analysis of a folder of games.
- ``pursuit.exploit(starts, out, pursuers=..., evader=..., learned_br=False)``: exploitability
  against the exact best response, or a learned one (a lower bound), as typed results.
- ``pursuit.stats``: numbers over seeds with bootstrap confidence intervals (rliable's methods).

Settings everywhere are a scenario file (``configs/e1-default.toml``), a dict of ``[game]``
fields, and keyword overrides, checked by the crate's own rules (``load_rules``).
"""

from pursuit import players, records, stats
from pursuit._native import MOVES, RULES_VERSION, Games, Rules
from pursuit._settings import check_seed, load_rules
from pursuit.analysis import Analysis, analyze
from pursuit.env import ParallelEnv, env, parallel_env
from pursuit.exploitability import ExploitResult, SideReport, exploit
from pursuit.vector import VectorEnv

__all__ = [
    "MOVES",
    "RULES_VERSION",
    "Analysis",
    "ExploitResult",
    "Games",
    "ParallelEnv",
    "Rules",
    "VectorEnv",
    "analyze",
    "env",
    "exploit",
    "game_seed",
    "load_rules",
    "parallel_env",
    "players",
    "records",
    "SideReport",
    "stats",
]


def game_seed(master: int, game: int) -> int:
    """The seed of game ``game`` of a set with master seed ``master`` (``pursuit simulate
    --seed MASTER`` gives its game ``g`` this seed)."""
    return _native.game_seed(check_seed("master", master), check_seed("game", game))


def _register() -> None:
    try:
        from pettingzoo import register
    except ImportError:  # a PettingZoo without a registry
        return
    register("parallel", "pursuit/Pursuit-v1", entry_point="pursuit.env:parallel_env")
    register("aec", "pursuit/Pursuit-v1", entry_point="pursuit.env:env")


_register()
