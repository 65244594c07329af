"""Folders of games: read as DataFrames with their documented dtypes, written from Python in a
form every command accepts, and refused, with the file and line, when broken."""

from __future__ import annotations

import shutil

import numpy as np
import pandas as pd
import pytest
from conftest import CONFIGS, run

import pursuit
from pursuit import records


def test_load_gives_the_documented_columns_and_dtypes_equal_to_the_csv(greedy_folder):
    rec = records.load(greedy_folder)
    traj, games = rec.trajectories, rec.games
    assert list(traj.columns) == ["game", "step", "agent", "role", "x", "y", "move"]
    assert [str(t) for t in traj.dtypes] == ["int64", "int32", "category", "category", "int32", "int32", "category"]
    assert list(games.columns) == ["game", "seed", "steps", "captured", "capturer", "capture_location"]
    assert [str(t) for t in games.dtypes] == ["int64", "uint64", "int32", "bool", "category", "category"]
    csv = pd.read_csv(greedy_folder / "trajectories.csv", keep_default_na=False)
    assert len(csv) == len(traj) == int((games.steps + 1).sum()) * 3
    assert (csv.x.to_numpy() == traj.x.to_numpy()).all() and (csv.y.to_numpy() == traj.y.to_numpy()).all()
    assert (csv.move.to_numpy() == traj.move.astype(object).where(traj.move.notna(), "").to_numpy()).all()
    assert traj.groupby("game").move.apply(lambda m: m.isna().sum()).eq(3).all(), "the last step has no move"
    assert rec.run == {"pursuers": "greedy", "evader": "greedy", "seed": 11, "games": 200}
    assert rec.game["width"] == 10 and rec.game["max_steps"] == 50
    # Without the Parquet copies, the CSV tables give the same frames.
    copy = greedy_folder.parent / "csv-only"
    shutil.copytree(greedy_folder, copy)
    (copy / "trajectories.parquet").unlink()
    (copy / "games.parquet").unlink()
    again = records.load(copy)
    pd.testing.assert_frame_equal(again.trajectories, traj)
    pd.testing.assert_frame_equal(again.games, games)


def test_polars_backend_reads_the_same_rows(greedy_folder):
    pl = pytest.importorskip("polars")
    rec = records.load(greedy_folder, backend="polars")
    assert isinstance(rec.trajectories, pl.DataFrame)
    assert rec.trajectories.height == len(records.load(greedy_folder).trajectories)


def test_games_played_in_python_are_a_folder_the_binary_reads_and_analyses(fresh):
    venv = pursuit.VectorEnv(16, CONFIGS / "tiny.toml", threads=1, seed=3, record=True)
    rng = np.random.default_rng(0)
    venv.reset()
    for _ in range(100):
        venv.step(rng.integers(0, 5, size=(16, 3)))
    games = venv.take_games()
    assert len(games) > 50
    summary = records.write(fresh / "py", games, pursuers="numpy-random", evader="numpy-random", seed=3)
    assert summary["games"] == len(games)
    assert summary["captured"] == sum(games.captured)
    rec = records.load(fresh / "py")
    assert rec.run["pursuers"] == "numpy-random" and list(rec.games.steps) == games.steps
    assert [int(s) for s in rec.games.seed] == games.seeds
    # The binary reads it back whole (render checks every game) and analyses it.
    run("render", str(fresh / "py"), "--game", "0", "--out", str(fresh / "game-0"))
    assert (fresh / "game-0.png").exists()
    run("analyze", str(fresh / "py"), "--out", str(fresh / "analysis"))
    assert (fresh / "analysis" / "analysis.md").exists()
    # The trajectories table goes back to the same games.
    again = records.games_from_trajectories(rec.trajectories, CONFIGS / "tiny.toml", seeds=rec.games.seed)
    records.write(fresh / "again", again, pursuers="numpy-random", evader="numpy-random", seed=3)
    for name in ("trajectories.csv", "games.csv", "summary.json"):
        assert (fresh / "again" / name).read_bytes() == (fresh / "py" / name).read_bytes(), name


def test_write_refuses_games_that_break_the_rules(fresh):
    games = pursuit.Games(pursuit.load_rules(CONFIGS / "tiny.toml"))
    with pytest.raises(ValueError, match="game 0: start puts pursuer_0 on \\(4, 0\\), which is not a free cell"):
        games.append([[4, 0], [0, 3], [2, 2]], [[0, 0, 0]])
    with pytest.raises(ValueError, match="game 0: it has not ended after its 1 rounds"):
        games.append([[0, 0], [0, 3], [2, 2]], [[0, 0, 0]])
    with pytest.raises(ValueError, match="game 0, round 0: the action of evader must be 0 to 4"):
        games.append([[0, 0], [0, 3], [2, 2]], [[0, 0, 9]])
    # pursuer_0 at (2, 1) steps up to (2, 2), next to the evader: captured in round 1.
    with pytest.raises(ValueError, match="it ended after 1 rounds \\(captured by pursuer_0 at step 1"):
        games.append([[2, 1], [0, 3], [2, 3]], [[1, 0, 0], [0, 0, 0]])
    games.append([[2, 1], [0, 3], [2, 3]], [[1, 0, 0]], seed=9)
    assert len(games) == 1 and games.steps == [1] and games.captured == [True]
    with pytest.raises(ValueError, match="no games to write"):
        records.write(fresh / "none", pursuit.Games(pursuit.load_rules()))


def test_write_never_replaces_a_folder_it_did_not_write(fresh):
    games = pursuit.Games(pursuit.load_rules(CONFIGS / "tiny.toml"))
    games.append([[2, 1], [0, 3], [2, 3]], [[1, 0, 0]])
    mine = fresh / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    with pytest.raises(FileExistsError, match="already exists"):
        records.write(mine, games)
    with pytest.raises(ValueError, match="pursuit did not write it"):
        records.write(mine, games, overwrite=True)
    assert (mine / "notes.txt").read_text() == "keep me"
    records.write(fresh / "ours", games)
    records.write(fresh / "ours", games, overwrite=True)


def test_a_broken_folder_is_refused_with_its_file_and_line(greedy_folder, fresh):
    broken = fresh / "broken"
    shutil.copytree(greedy_folder, broken)
    path = broken / "trajectories.csv"
    lines = path.read_text().splitlines(keepends=True)
    fields = lines[6].split(",")
    fields[4] = str(int(fields[4]) + 3)  # x of one agent, three cells off
    lines[6] = ",".join(fields)
    path.write_text("".join(lines))
    with pytest.raises(ValueError, match="trajectories.csv line 7"):
        records.load(broken)
    proc = run("render", str(broken), "--out", str(fresh / "x"), check=False)
    assert "trajectories.csv line 7" in proc.stderr
    with pytest.raises(FileNotFoundError, match="nowhere"):
        records.load(fresh / "nowhere")


def test_several_sets_make_one_folder_and_sets_of_another_game_are_refused(fresh):
    venv = pursuit.VectorEnv(8, CONFIGS / "tiny.toml", threads=1, seed=2, record=True)
    venv.reset()
    sets = []
    for _ in range(2):
        for _ in range(40):
            venv.step(np.zeros((8, 3), np.int64) + 4)
        sets.append(venv.take_games())
    sizes = [len(s) for s in sets]
    summary = records.write(fresh / "both", sets)
    assert summary["games"] == sum(sizes) and [len(s) for s in sets] == sizes, "the sets are left as they were"
    other = pursuit.Games(pursuit.load_rules(CONFIGS / "tiny.toml", max_steps=19))
    other.append([[2, 1], [0, 3], [2, 3]], [[1, 0, 0]])
    with pytest.raises(ValueError, match="another game: game.max_steps is 19, not 20"):
        records.write(fresh / "mixed", [sets[0], other])
    with pytest.raises(ValueError, match="another game"):
        sets[0].extend(other)
    assert not (fresh / "mixed").exists()
