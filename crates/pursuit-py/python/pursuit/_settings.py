"""The game's settings: a scenario file, a ``GameConfig``-shaped dict, keyword overrides."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from pursuit import _native

#: One past the largest seed (seeds are unsigned 64-bit integers).
MAX_SEED = 2**64


def check_int(name: str, value: Any, low: int, high: int) -> int:
    """``value`` as an ``int`` from ``low`` to ``high``: a bool, a float (``1.7``) or a value out
    of range is refused naming ``name`` and the rule, never rounded or wrapped."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    v = int(value)
    if not low <= v <= high:
        raise ValueError(f"{name} must be {low} to {high}, got {v}")
    return v


def check_seed(name: str, value: Any) -> int:
    """A seed: an integer from 0 to 2**64 - 1."""
    return check_int(name, value, 0, MAX_SEED - 1)


def load_rules(config: Any = None, **settings: Any) -> _native.Rules:
    """A validated game.

    ``config`` is ``None`` (the paper's game), a scenario file (``configs/e1-default.toml``;
    its ``[game]`` table and ``seed``), a dict of ``[game]`` fields, or a ``Rules`` already
    made. ``settings`` override single fields (``width=12``, ``boundary="semi"``,
    ``obstacles=[{"x": 4, "y": 0, "width": 1, "height": 1}]``, ``seed=3``); PettingZoo's
    ``max_cycles`` is another name for ``max_steps``. Every value goes through the loader of
    the command line's ``--set``, so a refusal is a ``ValueError`` with its text, naming the
    field and the rule.
    """
    if "max_cycles" in settings:
        if "max_steps" in settings:
            raise ValueError("max_cycles is another name for max_steps: give one of them")
        settings["max_steps"] = settings.pop("max_cycles")
    if isinstance(config, _native.Rules):
        if settings:
            raise ValueError("settings cannot change a Rules already made: pass its scenario or dict instead")
        return config
    path = None
    values: dict[str, Any] = {}
    if config is None:
        pass
    elif isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
    elif isinstance(config, Mapping):
        values.update(config)
    else:
        raise TypeError(
            f"config must be a scenario file, a dict of game settings or None, not {type(config).__name__}"
        )
    values.update(settings)
    return _native.Rules(path, values)
