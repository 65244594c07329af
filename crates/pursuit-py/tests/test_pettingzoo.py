"""PettingZoo's own tests, unmodified, on the parallel env and its AEC form."""

from __future__ import annotations

import types
import warnings

import numpy as np
import pettingzoo
import pytest
from conftest import CONFIGS
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
    state_test,
)

import pursuit

GAMES = [
    pytest.param({}, id="paper"),
    pytest.param({"config": CONFIGS / "tiny.toml"}, id="tiny-obstacle"),
    pytest.param({"config": CONFIGS / "e4-free-ratio2.toml"}, id="free-boundary-speed-2"),
    pytest.param({"config": CONFIGS / "e2-individual-reward.toml", "n_pursuers": 3}, id="individual-3-pursuers"),
]


@pytest.mark.parametrize("game", GAMES)
def test_parallel_api(game):
    parallel_api_test(pursuit.parallel_env(**game), num_cycles=1000)


@pytest.mark.parametrize("game", GAMES)
def test_aec_api(game):
    api_test(pursuit.env(**game), num_cycles=1000)


@pytest.mark.parametrize("game", GAMES)
def test_seeds(game):
    parallel_seed_test(lambda: pursuit.parallel_env(**game), num_cycles=500)
    seed_test(lambda: pursuit.env(**game), num_cycles=500)


def test_render():
    render_test(lambda render_mode=None: pursuit.env(render_mode=render_mode))
    frame = pursuit.parallel_env(render_mode="rgb_array")
    frame.reset(seed=1)
    image = frame.render()
    assert image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    # The drawing is not blank: the agents' colours are in it.
    colours = {tuple(c) for c in image.reshape(-1, 3)[:: 7]}
    assert (214, 39, 40) in colours and (44, 160, 44) in colours, "pursuer_0 red and the evader green are drawn"


def test_ansi_frame_shows_the_agents_where_they_are():
    env = pursuit.parallel_env(render_mode="ansi")
    env.reset(options={"start": {"pursuers": [[0, 0], [9, 9]], "evader": [4, 5]}})
    rows = env.render().splitlines()
    assert rows[0] == "step 0: running"
    grid = rows[1:]
    assert grid[9 - 0][0] == "0" and grid[9 - 9][9] == "1" and grid[9 - 5][4] == "E", grid


def test_state():
    state_test(pursuit.env(), pursuit.parallel_env(), num_cycles=100)


def test_max_cycles():
    # A game that cannot end in its first steps: the pursuers start in far corners of a
    # 30 x 30 grid, so no capture comes before max_cycles (4) rounds.
    far = {"width": 30, "height": 30, "start": {"pursuers": [[0, 0], [29, 29]], "evader": [15, 14]}}
    mod = types.SimpleNamespace(
        parallel_env=lambda **kw: pursuit.parallel_env(**far, **kw), env=lambda **kw: pursuit.env(**far, **kw)
    )
    max_cycles_test(mod)


def test_registered_with_pettingzoo():
    env = pettingzoo.make("parallel", "pursuit/Pursuit-v1", max_cycles=7)
    assert isinstance(env.unwrapped, pursuit.ParallelEnv) and env.unwrapped.rules.max_steps == 7
    aec = pettingzoo.make("aec", "pursuit/Pursuit-v1")
    assert isinstance(aec, pettingzoo.AECEnv)


def test_the_escape_is_a_termination_after_max_steps():
    env = pursuit.parallel_env(max_steps=3, width=30, height=30,
                               start={"pursuers": [[0, 0], [29, 29]], "evader": [15, 14]})
    env.reset()
    for t in range(3):
        obs, rewards, terms, truncs, infos = env.step({a: 0 for a in env.agents})
    assert all(terms.values()) and not any(truncs.values())
    assert rewards == {"pursuer_0": -100.0, "pursuer_1": -100.0, "evader": 100.0}
    assert env.agents == [] and env.outcome() == "escaped after 3 steps"
    with pytest.raises(RuntimeError, match="call reset"):
        env.step({})


def test_no_warnings_from_the_api_test():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parallel_api_test(pursuit.parallel_env(), num_cycles=200)
    assert not [w for w in caught if "pursuit" in str(w.filename) or "Live agent" in str(w.message)], [
        str(w.message) for w in caught
    ]
