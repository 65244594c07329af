"""The Python binding's environments against PettingZoo's own games, in one run.

Measures agent-steps per second from Python, one thread, with actions drawn beforehand (so
that the generator is not measured) and a finished game reset at once:

- ``pursuit.ParallelEnv`` (the paper's 2 vs 1 game), actions as PettingZoo dicts;
- PettingZoo's SISL ``pursuit_v6`` (its defaults: 8 pursuers, 30 evaders, 16 x 16);
- MPE2's ``simple_tag_v4`` (3 adversaries, 1 good agent, discrete actions);
- ``pursuit.VectorEnv`` with 4096 games on one thread, actions from a numpy array;
- the native loop of ``pursuit bench env`` (the binary), for the vector env's share of it.

    pip install ./crates/pursuit-py "pettingzoo[sisl]" mpe2
    cargo build --release
    python3 bench/python_env.py [--seconds 3] [--json results.json]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def parallel_rate(env, seconds: float) -> float:
    """Agent-steps per second of a PettingZoo parallel env under random pre-drawn actions."""
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    agents = list(env.possible_agents)
    spaces = {a: env.action_space(a).n for a in agents}
    table = [{a: int(rng.integers(spaces[a])) for a in agents} for _ in range(4096)]
    steps = agent_steps = 0
    start = time.perf_counter()
    deadline = start + seconds
    while True:
        for _ in range(256):
            live = env.agents
            if not live:
                env.reset()
                live = env.agents
            joint = table[steps % 4096]
            env.step({a: joint[a] for a in live})
            agent_steps += len(live)
            steps += 1
        now = time.perf_counter()
        if now >= deadline:
            return agent_steps / (now - start)


def vector_rate(num_envs: int, seconds: float) -> float:
    import pursuit

    venv = pursuit.VectorEnv(num_envs, threads=1, seed=0)
    venv.reset()
    rng = np.random.default_rng(0)
    table = [rng.integers(0, 5, size=(num_envs, venv.n_agents), dtype=np.int64) for _ in range(16)]
    steps = 0
    start = time.perf_counter()
    deadline = start + seconds
    while True:
        for _ in range(16):
            venv.step(table[steps % 16])
            steps += 1
        now = time.perf_counter()
        if now >= deadline:
            return steps * num_envs * venv.n_agents / (now - start)


def native_rate() -> float | None:
    binary = ROOT / "target" / "release" / "pursuit"
    if not binary.exists():
        return None
    out = subprocess.run([str(binary), "bench", "env"], capture_output=True, text=True, check=True).stdout
    return float(re.search(r"([\d.]+) M agent-steps/s", out).group(1)) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="seconds per measurement")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args()
    import pursuit

    rows = {}
    rows["pursuit ParallelEnv (2 vs 1)"] = parallel_rate(pursuit.parallel_env(), args.seconds)
    try:
        from pettingzoo.sisl import pursuit_v6

        rows["PettingZoo SISL pursuit_v6"] = parallel_rate(pursuit_v6.parallel_env(), args.seconds)
    except ImportError as e:
        print(f"(SISL pursuit not installed: {e})", file=sys.stderr)
    try:
        from mpe2 import simple_tag_v4

        rows["MPE2 simple_tag_v4"] = parallel_rate(simple_tag_v4.parallel_env(), args.seconds)
    except ImportError as e:
        print(f"(MPE2 not installed: {e})", file=sys.stderr)
    rows["pursuit VectorEnv (4096 games, 1 thread)"] = vector_rate(4096, args.seconds)
    native = native_rate()
    if native is not None:
        rows["native pursuit bench env (1 thread)"] = native
    ours = rows["pursuit ParallelEnv (2 vs 1)"]
    vector = rows["pursuit VectorEnv (4096 games, 1 thread)"]
    print(f"{'environment':45} {'agent-steps/s':>15}  ratio")
    for name, rate in rows.items():
        if "PettingZoo" in name or "MPE2" in name:
            note = f"pursuit ParallelEnv is {ours / rate:.1f}x this"
        elif name.startswith("native"):
            note = f"VectorEnv is {vector / rate:.1%} of this"
        else:
            note = ""
        print(f"{name:45} {rate:15,.0f}  {note}")
    if args.json:
        args.json.write_text(json.dumps({"agent_steps_per_s": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
