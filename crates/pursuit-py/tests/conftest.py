"""Shared fixtures: the repository, the `pursuit` binary, and folders written by it."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
CONFIGS = ROOT / "configs"


def pursuit_binary() -> Path:
    """The binary the Rust tests built (`PURSUIT_BIN`, else target/{debug,release}/pursuit),
    built here if there is none."""
    given = os.environ.get("PURSUIT_BIN")
    if given:
        return Path(given)
    for profile in ("debug", "release"):
        path = ROOT / "target" / profile / "pursuit"
        if path.exists():
            return path
    subprocess.run(["cargo", "build", "-q", "-p", "pursuit-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "pursuit"


def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the binary with `args`; returns the finished process (stdout and stderr as text)."""
    proc = subprocess.run([str(pursuit_binary()), *args], capture_output=True, text=True, cwd=ROOT)
    if check and proc.returncode != 0:
        raise AssertionError(f"pursuit {' '.join(args)} failed: {proc.stderr}")
    return proc


@pytest.fixture(scope="session")
def greedy_folder(tmp_path_factory) -> Path:
    """200 games of greedy pursuers against the greedy evader (both deterministic) on the
    paper's game, written by `pursuit simulate`."""
    out = tmp_path_factory.mktemp("sim") / "greedy"
    run("simulate", "--config", str(CONFIGS / "e1-default.toml"), "--pursuers", "greedy", "--evader", "greedy",
        "--games", "200", "--seed", "11", "--out", str(out))
    return out


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> Path:
    """A short training run on the tiny game, by `pursuit train`."""
    out = tmp_path_factory.mktemp("train") / "run"
    run("train", "--config", str(CONFIGS / "tiny.toml"), "--set", "train.episodes=300", "--out", str(out))
    return out


@pytest.fixture
def fresh(tmp_path) -> Path:
    """An empty folder for one test."""
    return tmp_path


__all__ = ["CONFIGS", "ROOT", "run", "pursuit_binary", "shutil"]
