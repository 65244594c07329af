"""Folders of game records (the format of SPEC section 4) as DataFrames, and back.

``load(folder)`` checks the folder whole, as every ``pursuit`` command does (every row,
every move against the rules, every outcome, the summary), then reads its tables:

``trajectories``: one row per game, step (``0..=steps``) and agent

==========  ========================================================  ==============
column      meaning                                                   dtype (pandas)
==========  ========================================================  ==============
game        index of the game in the folder                           int64
step        step, 0 = the start                                       int32
agent       ``pursuer_0`` ... ``evader``                              category
role        ``pursuer`` or ``evader``                                 category
x, y        the agent's cell                                          int32
move        the move chosen at this step; missing on the last step    category
==========  ========================================================  ==============

``games``: one row per game

================  ===================================================  ==============
column            meaning                                              dtype (pandas)
================  ===================================================  ==============
game              index                                                int64
seed              the game's seed (``reset(seed=...)`` replays it)     uint64
steps             rounds played                                        int32
captured          whether the evader was caught                        bool
capturer          the capturing pursuer; missing on an escape          category
capture_location  ``corner``, ``boundary`` or ``interior``; missing     category
================  ===================================================  ==============

With ``backend="polars"`` the same columns come as polars DataFrames (strings for the
category columns). ``write(folder, games)`` writes games played from Python (``take_games()``
of an env, or a ``trajectories`` DataFrame) as a folder that ``pursuit render``, ``pursuit
analyze`` and ``pursuit.analyze`` read.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pursuit import _native
from pursuit._settings import load_rules

MOVES = list(_native.MOVES)
LOCATIONS = ["corner", "boundary", "interior"]

_TRAJECTORY_INTS = {"game": "int64", "step": "int32", "x": "int32", "y": "int32"}
_GAME_INTS = {"game": "int64", "seed": "uint64", "steps": "int32"}


@dataclass
class Records:
    """A folder's tables, how its games were made (``run``) and the game's rules (``game``)."""

    trajectories: Any
    games: Any
    run: dict = field(default_factory=dict)
    game: dict = field(default_factory=dict)


def _categories(game: dict) -> list[str]:
    return [f"pursuer_{i}" for i in range(game["n_pursuers"])] + ["evader"]


def _typed(traj: pd.DataFrame, games: pd.DataFrame, game: dict) -> tuple[pd.DataFrame, pd.DataFrame]:
    agents = _categories(game)
    traj = traj.astype(_TRAJECTORY_INTS)
    traj["agent"] = pd.Categorical(traj["agent"], categories=agents)
    traj["role"] = pd.Categorical(traj["role"], categories=["pursuer", "evader"])
    traj["move"] = pd.Categorical(traj["move"], categories=MOVES)
    games = games.astype(_GAME_INTS)
    games["captured"] = games["captured"].astype(bool)
    games["capturer"] = pd.Categorical(games["capturer"], categories=agents[:-1])
    games["capture_location"] = pd.Categorical(games["capture_location"], categories=LOCATIONS)
    return traj[["game", "step", "agent", "role", "x", "y", "move"]], games[
        ["game", "seed", "steps", "captured", "capturer", "capture_location"]
    ]


def load(folder: str | os.PathLike, backend: str = "pandas") -> Records:
    """The checked tables of the folder of games ``folder`` (Parquet when present, else CSV).

    A folder that breaks the format raises ``ValueError`` naming the file and line, as the
    binary does; a missing or unreadable file, ``OSError``.
    """
    if backend not in ("pandas", "polars"):
        raise ValueError(f"backend must be 'pandas' or 'polars', got {backend!r}")
    run, game = (json.loads(t) for t in _native.check_folder(os.fspath(folder)))
    folder = Path(folder)
    parquet = (folder / "trajectories.parquet").exists() and (folder / "games.parquet").exists()
    if backend == "polars":
        import polars as pl

        if parquet:
            return Records(pl.read_parquet(folder / "trajectories.parquet"), pl.read_parquet(folder / "games.parquet"), run, game)
        return Records(pl.read_csv(folder / "trajectories.csv"), pl.read_csv(folder / "games.csv"), run, game)
    if parquet:
        traj = pd.read_parquet(folder / "trajectories.parquet")
        games = pd.read_parquet(folder / "games.parquet")
    else:
        traj = pd.read_csv(folder / "trajectories.csv", dtype={"move": "string"}, keep_default_na=False, na_values={"move": [""]})
        games = pd.read_csv(
            folder / "games.csv",
            dtype={"capturer": "string", "capture_location": "string"},
            keep_default_na=False,
            na_values={"capturer": [""], "capture_location": [""]},
        )
        games["captured"] = games["captured"].map({"true": True, "false": False, True: True, False: False})
    traj, games = _typed(traj, games, game)
    return Records(traj, games, run, game)


def games_from_trajectories(trajectories: pd.DataFrame, config: Any = None, seeds: Any = None, **settings: Any) -> _native.Games:
    """The games of a ``trajectories`` table (as ``load`` gives it), replayed under the rules
    of ``config`` and ``settings`` from each game's step 0 by its moves; ``seeds`` (one per
    game, in game order) are recorded."""
    rules = load_rules(config, **settings)
    agents = list(rules.agents)
    missing = {"game", "step", "agent", "x", "y", "move"} - set(trajectories.columns)
    if missing:
        raise ValueError(f"trajectories: missing columns {sorted(missing)}")
    out = _native.Games(rules)
    move_index = {m: i for i, m in enumerate(MOVES)}
    order = {a: i for i, a in enumerate(agents)}
    frame = trajectories.assign(_agent=trajectories["agent"].astype(str).map(order))
    if frame["_agent"].isna().any():
        bad = trajectories["agent"][frame["_agent"].isna()].iloc[0]
        raise ValueError(f"trajectories: agent {bad!r} is not one of {agents}")
    frame = frame.sort_values(["game", "step", "_agent"], kind="stable")
    for k, (g, rows) in enumerate(frame.groupby("game", sort=True)):
        n = len(agents)
        if len(rows) % n:
            raise ValueError(f"trajectories: game {g} has {len(rows)} rows, not one per agent and step")
        xy = rows[["x", "y"]].to_numpy(dtype=np.int64).reshape(-1, n, 2)
        names = rows["move"].to_numpy().reshape(-1, n)[:-1]
        try:
            moves = [[move_index[str(m)] for m in row] for row in names]
        except KeyError as bad:
            raise ValueError(f"trajectories: game {g}: move {bad.args[0]!r} is not one of {MOVES}") from None
        seed = 0 if seeds is None else int(seeds[k])
        out.append(xy[0].tolist(), moves, seed)
    return out


def write(
    folder: str | os.PathLike,
    games: Any,
    *,
    pursuers: str = "python",
    evader: str = "python",
    seed: int = 0,
    overwrite: bool = False,
    parquet: bool = True,
    config: Any = None,
) -> dict:
    """Writes ``games`` as the folder ``folder`` and returns its summary.

    ``games`` is what an env's ``take_games()`` gives (or a list of them), or a
    ``trajectories`` DataFrame with the game's ``config``. ``pursuers``, ``evader`` and
    ``seed`` are recorded in ``config.toml`` as how the games were made. The folder is written
    whole or not at all; an existing folder is replaced only with ``overwrite=True`` and only
    if pursuit wrote it.
    """
    if isinstance(games, pd.DataFrame):
        games = games_from_trajectories(games, config)
    sets = list(games) if isinstance(games, (list, tuple)) else [games]
    for s in sets:
        if not isinstance(s, _native.Games):
            raise TypeError(f"games must come from take_games() or be a trajectories DataFrame, not {type(s).__name__}")
    summary = _native.write_folder(os.fspath(folder), sets, pursuers, evader, int(seed), overwrite, parquet)
    return json.loads(summary)
