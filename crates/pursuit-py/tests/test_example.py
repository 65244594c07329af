"""The example plays a Python policy in the vector env, writes the games and analyses them."""

from __future__ import annotations

import subprocess
import sys

from conftest import ROOT

import pursuit


def test_the_example_plays_writes_and_analyses(fresh):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python_policy.py"), "--games", "600", "--out", str(fresh)],
        capture_output=True, text=True, check=True,
    )
    rec = pursuit.records.load(fresh / "games")
    assert len(rec.games) >= 600 and rec.run["pursuers"] == "python:chase"
    assert f"{len(rec.games)} games played" in proc.stdout
    success = rec.games.captured.mean()
    assert f"success {success:.1%}" in proc.stdout
    assert (fresh / "games" / "analysis" / "analysis.md").exists()
    assert "strategies:" in proc.stdout
