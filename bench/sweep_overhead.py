"""Ray's overhead in a sweep: ten tiny jobs through ``python -m pursuit.sweep`` on a local Ray
(started and stopped by the sweep, 2 CPUs, one CPU a job) against the same ten command lines
run back to back, in one run on the same machine.

    cargo build --release && pip install ./crates/pursuit-py ray==2.61.0
    python3 bench/sweep_overhead.py [--jobs 10] [--episodes 8000]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=8000)
    parser.add_argument("--binary", default=str(ROOT / "target" / "release" / "pursuit"))
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    from pursuit import sweep

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        configs = tmp / "configs"
        configs.mkdir()
        tiny = (ROOT / "configs" / "tiny.toml").read_text().replace("suite = false", "suite = true")
        (configs / "e1-tiny.toml").write_text(tiny.replace('name = "tiny"', 'name = "e1-tiny"'))
        file = tmp / "sweep.toml"
        seeds = list(range(1, args.jobs + 1))
        file.write_text(
            f'configs = "configs"\nexperiments = ["e1-tiny"]\nseeds = {seeds}\n'
            f'args = ["--episodes", "{args.episodes}", "--games", "30"]\n'
        )
        # Back to back: the same command lines, one after the other, each with every core.
        lines = sweep.jobs(sweep.load(file), tmp / "straight", args.binary)
        t0 = time.perf_counter()
        for job in lines:
            subprocess.run(job.argv, check=True, capture_output=True)
        straight = time.perf_counter() - t0
        # Through Ray: the sweep starts a local cluster, runs two jobs at a time, stops it.
        t0 = time.perf_counter()
        outcome = sweep.run(file, tmp / "ray", binary=args.binary, quiet=True)
        through_ray = time.perf_counter() - t0
        assert not outcome.failed, outcome
        for a, b in zip(lines, sweep.jobs(sweep.load(file), tmp / "ray", args.binary)):
            for name in ("e1-tiny/run/metrics.csv", "e1-tiny/test/games.csv"):
                assert (a.out / name).read_bytes() == (b.out / name).read_bytes(), name
        shutil.rmtree(tmp / "ray", ignore_errors=True)
    per_job = (through_ray - straight) / args.jobs
    print(f"{args.jobs} tiny jobs back to back: {straight:.1f} s; through Ray: {through_ray:.1f} s "
          f"({through_ray / straight:.2f}x; {per_job:+.2f} s a job, Ray's start and stop included)")
    print("every job's training and test games are the same bytes both ways")
    if args.json:
        args.json.write_text(json.dumps({"straight_s": straight, "ray_s": through_ray, "jobs": args.jobs}) + "\n")


if __name__ == "__main__":
    sys.exit(main())
