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
z           the cell's layer, only in a 3-D game (``depth`` above 1)   int32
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
                  on an escape (3-D: corner, edge, face, interior)
================  ===================================================  ==============

With ``backend="polars"`` the same columns come as polars DataFrames with the same integer
dtypes whichever tables the folder has (strings for the category columns).
``write(folder, games)`` writes games played from Python (``take_games()`` of an env, the
``Records`` that ``load`` gives, or a ``trajectories`` DataFrame with its ``seeds``) as a folder
that ``pursuit render``, ``pursuit analyze`` and ``pursuit.analyze`` read. A table is replayed
under the rules from each game's start by its moves, and every cell it gives must be where the
moves take the agent; the games keep their seeds.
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
from pursuit._settings import check_seed, load_rules

MOVES = list(_native.MOVES)
LOCATIONS = ["corner", "boundary", "interior"]
#: The moves and capture locations of a 3-D game (``depth`` above 1): the plane's five moves,
#: then ``ascend`` (+z) and ``descend`` (-z); a capture in a corner, on an edge or a face, or in
#: the interior. Its trajectories have a ``z`` column after ``y``.
MOVES_3D = list(_native.MOVES_3D)
LOCATIONS_3D = ["corner", "edge", "face", "interior"]

_TRAJECTORY_INTS = {"game": "int64", "step": "int32", "x": "int32", "y": "int32"}


def _three(game: dict) -> bool:
    return game.get("depth", 1) > 1


def _trajectory_ints(game: dict) -> dict:
    return {**_TRAJECTORY_INTS, "z": "int32"} if _three(game) else _TRAJECTORY_INTS
_GAME_INTS = {"game": "int64", "seed": "uint64", "steps": "int32"}


def _polars_typed(traj, games, game):
    """The documented dtypes for polars frames, whether they came from CSV or Parquet."""
    import polars as pl

    ints = {"int64": pl.Int64, "int32": pl.Int32, "uint64": pl.UInt64}
    traj = traj.with_columns([pl.col(c).cast(ints[t]) for c, t in _trajectory_ints(game).items()])
    games = games.with_columns([pl.col(c).cast(ints[t]) for c, t in _GAME_INTS.items()] + [pl.col("captured").cast(pl.Boolean)])
    strings = {"agent", "role", "move", "capturer", "capture_location"}
    traj = traj.with_columns([pl.col(c).cast(pl.Utf8) for c in traj.columns if c in strings])
    games = games.with_columns([pl.col(c).cast(pl.Utf8) for c in games.columns if c in strings])
    return traj, games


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
    three = _three(game)
    traj = traj.astype(_trajectory_ints(game))
    traj["agent"] = pd.Categorical(traj["agent"], categories=agents)
    traj["role"] = pd.Categorical(traj["role"], categories=["pursuer", "evader"])
    traj["move"] = pd.Categorical(traj["move"], categories=MOVES_3D if three else MOVES)
    games = games.astype(_GAME_INTS)
    games["captured"] = games["captured"].astype(bool)
    games["capturer"] = pd.Categorical(games["capturer"], categories=agents[:-1])
    games["capture_location"] = pd.Categorical(games["capture_location"], categories=LOCATIONS_3D if three else LOCATIONS)
    coords = ["x", "y", "z"] if three else ["x", "y"]
    return traj[["game", "step", "agent", "role", *coords, "move"]], games[
        ["game", "seed", "steps", "captured", "capturer", "capture_location"]
    ]


def load(folder: str | os.PathLike, backend: str = "pandas") -> Records:
    """The checked tables of the folder of games ``folder`` (Parquet when present, else CSV).

    A folder that breaks the format raises ``ValueError`` naming the file and line, as the
    binary does; a missing or unreadable file, ``OSError``.
    """
    if backend not in ("pandas", "polars"):
        raise ValueError(f"backend must be 'pandas' or 'polars', got {backend!r}")
    if Path(folder).exists() and not Path(folder).is_dir():
        raise NotADirectoryError(f"{folder} is a file, not a folder of games")
    run, game = (json.loads(t) for t in _native.check_folder(os.fspath(folder)))
    folder = Path(folder)
    parquet = (folder / "trajectories.parquet").exists() and (folder / "games.parquet").exists()
    if backend == "polars":
        import polars as pl

        if parquet:
            traj, games = pl.read_parquet(folder / "trajectories.parquet"), pl.read_parquet(folder / "games.parquet")
        else:
            # Read as text first: polars would infer the seeds' width from their values.
            traj = pl.read_csv(folder / "trajectories.csv", infer_schema=False)
            games = pl.read_csv(folder / "games.csv", infer_schema=False).with_columns(
                pl.col("captured").replace_strict({"true": True, "false": False}, return_dtype=pl.Boolean)
            )
            empty = [c for c in ("move", "capturer", "capture_location") if c in traj.columns or c in games.columns]
            traj = traj.with_columns([pl.when(pl.col(c) == "").then(None).otherwise(pl.col(c)).alias(c) for c in empty if c in traj.columns])
            games = games.with_columns([pl.when(pl.col(c) == "").then(None).otherwise(pl.col(c)).alias(c) for c in empty if c in games.columns])
        traj, games = _polars_typed(traj, games, game)
        return Records(traj, games, run, game)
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


def games_from_trajectories(
    trajectories: pd.DataFrame, config: Any = None, seeds: Any = None, renumber: bool = False, **settings: Any
) -> _native.Games:
    """The games of a ``trajectories`` table (as ``load`` gives it), replayed under the rules
    of ``config`` and ``settings`` from each game's step 0 by its moves, every cell of the
    table checked against the replay; ``seeds`` (one per game, in game order) are recorded.

    A folder numbers its games ``0..n-1``: a table whose ``game`` ids are not those (a
    selection of games, say) is refused unless ``renumber=True``, which numbers them in order."""
    rules = load_rules(config, **settings)
    agents = list(rules.agents)
    coords = ["x", "y", "z"][: rules.dims]
    moves_of_game = MOVES_3D if rules.dims == 3 else MOVES
    missing = {"game", "step", "agent", *coords, "move"} - set(trajectories.columns)
    if missing:
        raise ValueError(f"trajectories: missing columns {sorted(missing)}")
    for column in ("game", "step", *coords):
        values = pd.to_numeric(trajectories[column], errors="coerce")
        bad = values.isna() | ~np.isfinite(values.astype("float64")) | (values != values.round())
        if bad.any():
            row = bad.to_numpy().nonzero()[0][0]
            raise ValueError(f"trajectories: {column} of row {row} is {trajectories[column].iloc[row]!r}, not an integer")
    ids = sorted(pd.unique(trajectories["game"]).tolist())
    if not renumber and ids != list(range(len(ids))):
        shown = ", ".join(str(i) for i in ids[:5]) + (", ..." if len(ids) > 5 else "")
        raise ValueError(
            f"trajectories: the game ids are {shown}, not 0 to {len(ids) - 1}: a folder numbers its games in order; pass renumber=True to number them so"
        )
    if seeds is not None:
        seeds = list(seeds)
        if len(seeds) != len(ids):
            raise ValueError(f"seeds: {len(seeds)} seeds for {len(ids)} games (one per game, in game order)")
        seeds = [check_seed(f"seeds[{k}]", s) for k, s in enumerate(seeds)]
    out = _native.Games(rules)
    move_index = {m: i for i, m in enumerate(moves_of_game)}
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
        xy = rows[coords].to_numpy(dtype=np.int64).reshape(-1, n, len(coords))
        names = rows["move"].to_numpy().reshape(-1, n)[:-1]
        try:
            moves = [[move_index[str(m)] for m in row] for row in names]
        except KeyError as bad:
            raise ValueError(f"trajectories: game {g}: move {bad.args[0]!r} is not one of {moves_of_game}") from None
        seed = 0 if seeds is None else seeds[k]
        out.append(xy[0].tolist(), moves, seed, xy.tolist())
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
    seeds: Any = None,
    renumber: bool = False,
) -> dict:
    """Writes ``games`` as the folder ``folder`` and returns its summary.

    ``games`` is what an env's ``take_games()`` gives (or a list of them), the ``Records``
    that ``load`` gives (its seeds and rules kept), or a ``trajectories`` DataFrame with the
    game's ``config`` and the games' ``seeds`` (see ``games_from_trajectories``). ``pursuers``,
    ``evader`` and ``seed`` are recorded in ``config.toml`` as how the games were made. The
    folder is written whole or not at all; an existing folder is replaced only with
    ``overwrite=True`` and only if pursuit wrote it.
    """
    seed = check_seed("seed", seed)
    if isinstance(games, Records):
        table = games.games.to_pandas() if hasattr(games.games, "to_pandas") else games.games
        traj = games.trajectories.to_pandas() if hasattr(games.trajectories, "to_pandas") else games.trajectories
        order = table.sort_values("game")
        rules = config if config is not None else {k: v for k, v in games.game.items() if v is not None}
        games = games_from_trajectories(traj, rules, order["seed"].tolist(), renumber)
    elif isinstance(games, pd.DataFrame):
        games = games_from_trajectories(games, config, seeds, renumber)
    sets = list(games) if isinstance(games, (list, tuple)) else [games]
    for s in sets:
        if not isinstance(s, _native.Games):
            raise TypeError(f"games must come from take_games() or be a trajectories DataFrame, not {type(s).__name__}")
    summary = _native.write_folder(os.fspath(folder), sets, pursuers, evader, seed, overwrite, parquet)
    return json.loads(summary)
