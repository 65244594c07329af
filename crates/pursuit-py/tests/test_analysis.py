"""The analysis from Python is the binary's: the same tables from the same folder."""

from __future__ import annotations

import json

import pytest
from conftest import run

import pursuit


def test_analyze_in_process_gives_the_binarys_tables(greedy_folder, fresh):
    ours = pursuit.analyze(greedy_folder, out=fresh / "py", k=3)
    run("analyze", str(greedy_folder), "--set", "analysis.k=3", "--out", str(fresh / "cli"))
    names = sorted(p.name for p in (fresh / "cli").glob("*.csv"))
    assert names and sorted(f"{t}.csv" for t in ours.tables) == names
    for name in names:
        assert (fresh / "py" / name).read_bytes() == (fresh / "cli" / name).read_bytes(), name
    assert ours.headline == json.loads((fresh / "cli" / "analysis.json").read_text())
    assert ours.headline["k"] == 3 and ours.headline["games"] == 200
    assert len(ours["strategies"]) == 3
    assert set(ours["labels"].columns) == {"game", "step", "agent", "action"}
    assert ours.seconds > 0


def test_analyze_refuses_bad_settings_and_an_existing_folder_as_the_binary_does(greedy_folder, fresh):
    with pytest.raises(ValueError) as raised:
        pursuit.analyze(greedy_folder, out=fresh / "a", k=0)
    proc = run("analyze", str(greedy_folder), "--set", "analysis.k=0", "--out", str(fresh / "b"), check=False)
    assert proc.stderr.strip() == f"error: {raised.value}"
    assert not (fresh / "a").exists()
    (fresh / "taken").mkdir()
    with pytest.raises(FileExistsError):
        pursuit.analyze(greedy_folder, out=fresh / "taken")
    with pytest.raises(FileNotFoundError):
        pursuit.analyze(fresh / "no-games", out=fresh / "c")
