"""Sweeps on a real Ray cluster on this machine: a head and a worker bound to 127.0.0.1, a
2 x 2 sweep of the tiny game, the worker killed during a job, the job retried and its result
the same as an uninterrupted run's, and a second run doing nothing."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT, pursuit_binary

os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
# Ray's local mode: every node's address is 127.0.0.1 (read when ray is imported).
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"

from pursuit import sweep  # noqa: E402

EPISODES = "8000"


def tiny_configs(dir: Path) -> Path:
    """Two suite experiments on the tiny game (shared and individual reward)."""
    configs = dir / "configs"
    configs.mkdir()
    tiny = (ROOT / "configs" / "tiny.toml").read_text().replace("suite = false", "suite = true")
    (configs / "e1-tiny.toml").write_text(tiny.replace('name = "tiny"', 'name = "e1-tiny"'))
    (configs / "e2-tiny.toml").write_text(
        tiny.replace('name = "tiny"', 'name = "e2-tiny"').replace("[game]", '[game]\nreward_mode = "individual"')
    )
    return configs


def sweep_file(dir: Path, extra: str = "") -> Path:
    tiny_configs(dir)
    path = dir / "sweep.toml"
    path.write_text(
        'name = "tiny-2x2"\nconfigs = "configs"\nexperiments = ["e1-tiny", "e2-tiny"]\nseeds = [1, 2]\n'
        f'args = ["--episodes", "{EPISODES}", "--games", "30"]\n{extra}'
    )
    return path


def snapshot(dir: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(dir)): (p.stat().st_mtime_ns, p.stat().st_size) for p in dir.rglob("*") if p.is_file()}


def rows(csv: Path) -> int:
    try:
        return max(0, len(csv.read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


def test_a_sweep_on_a_ray_cluster_survives_a_killed_worker(tmp_path):
    ray_cluster = pytest.importorskip("ray.cluster_utils")
    path = sweep_file(tmp_path)
    out = tmp_path / "out"
    small = {"object_store_memory": 80 * 1024 * 1024, "node_ip_address": "127.0.0.1"}
    cluster = ray_cluster.Cluster(
        initialize_head=True, head_node_args={"num_cpus": 0, "include_dashboard": False, **small}
    )
    try:
        worker = cluster.add_node(num_cpus=1, **small)
        assert cluster.address.startswith("127.0.0.1:")
        cmd = [sys.executable, "-m", "pursuit.sweep", "run", str(path), "--out", str(out),
               "--address", cluster.address, "--binary", str(pursuit_binary())]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Wait until a job is well into its training (past a checkpoint), then kill the worker.
        deadline = time.monotonic() + 120
        killed = None
        while time.monotonic() < deadline and killed is None:
            if proc.poll() is not None:
                raise AssertionError(f"the sweep ended before the kill: {proc.communicate()}")
            for job in sweep.jobs(sweep.load(path), out, "pursuit"):
                metrics = job.out / job.experiment / "run" / "metrics.csv"
                if rows(metrics) >= 1500 and not job.finished():
                    killed = job
                    break
            time.sleep(0.05)
        assert killed is not None, "no job reached 1500 episodes"
        cluster.remove_node(worker, allow_graceful=False)
        cluster.add_node(num_cpus=1, **small)
        stdout, stderr = proc.communicate(timeout=300)
        assert proc.returncode == 0, stderr
        assert "4/4 done, 0 running or queued, 0 failed" in stdout
        log = killed.log.read_text()
        assert log.count("$ ") == 2, f"the killed job was run twice:\n{log}"
        # The retried job ends with the bytes of an uninterrupted run of its command line.
        straight = tmp_path / "straight"
        argv = [a if a != str(killed.out) else str(straight) for a in killed.argv]
        argv[0] = str(pursuit_binary())
        subprocess.run(argv, check=True, capture_output=True)
        for name in ("run/metrics.csv", "run/weights.safetensors", "test/games.csv", "test/trajectories.csv"):
            a = killed.out / killed.experiment / name
            b = straight / killed.experiment / name
            assert a.read_bytes() == b.read_bytes(), name
        summary = (killed.out / killed.experiment / "run" / "summary.json").read_text()
        assert '"resumed_at"' in summary and '"resumed_at": null' not in summary, summary
        # A second run does nothing.
        before = snapshot(out / "jobs")
        again = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        assert again.returncode == 0 and "all 4 jobs finished already" in again.stdout, again.stderr
        assert snapshot(out / "jobs") == before
    finally:
        cluster.shutdown()


def test_a_bad_sweep_is_refused_before_any_job_starts(tmp_path):
    cases = [
        ('[grid]\n"train.lr_actr" = [0.001]\n', "train.lr_actr"),
        ('[grid]\n"train.hidden" = []\n', "grid.train.hidden must be a non-empty list"),
        ('[grid]\n"game.width" = [1]\n', "game.width must be at least 2"),
        ('colour = "red"\n', "unknown key 'colour'"),
    ]
    for k, (extra, says) in enumerate(cases):
        dir = tmp_path / f"case-{k}"
        dir.mkdir()
        path = sweep_file(dir, extra)
        with pytest.raises(ValueError, match=says.replace(".", r"\.")):
            sweep.run(path, dir / "out", binary=str(pursuit_binary()), quiet=True)
        assert not (dir / "out").exists(), "nothing written"
    # A folder of the user's is not taken for a sweep's.
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    valid = tmp_path / "valid"
    valid.mkdir()
    with pytest.raises(ValueError, match="not a sweep folder"):
        sweep.run(sweep_file(valid), mine, binary=str(pursuit_binary()), quiet=True)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    dir = tmp_path / "seeds"
    dir.mkdir()
    path = sweep_file(dir)
    path.write_text(path.read_text().replace("seeds = [1, 2]", "seeds = []"))
    proc = subprocess.run([sys.executable, "-m", "pursuit.sweep", "run", str(path), "--out", str(dir / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "seeds must be a non-empty list" in proc.stderr


def test_jobs_are_the_product_of_experiments_points_and_seeds(tmp_path):
    path = sweep_file(tmp_path, '[grid]\n"train.hidden" = [16, 32]\n"train.batch" = [64]\n')
    jobs = sweep.jobs(sweep.load(path), tmp_path / "out", "pursuit")
    assert [j.id for j in jobs][:3] == ["e1-tiny/point-0/seed-1", "e1-tiny/point-0/seed-2", "e1-tiny/point-1/seed-1"]
    assert len(jobs) == 2 * 2 * 2
    assert jobs[2].argv[jobs[2].argv.index("--only") + 1] == "e1-tiny"
    sets = [jobs[2].argv[i + 1] for i, a in enumerate(jobs[2].argv) if a == "--set"]
    assert sets == ["seed=1", "train.hidden=32", "train.batch=64"]


def test_a_failed_job_is_listed_with_its_log_and_the_others_go_on(tmp_path, capsys):
    path = sweep_file(tmp_path)
    # A binary that fails every job of seed 2 (on a local Ray, started and stopped by the sweep).
    wrapper = tmp_path / "pursuit-failing"
    wrapper.write_text(
        f'#!/bin/sh\ncase "$*" in *seed=2*) echo "broken on purpose" >&2; exit 3;; esac\nexec {pursuit_binary()} "$@"\n'
    )
    wrapper.chmod(0o755)
    outcome = sweep.run(path, tmp_path / "out", binary=str(wrapper))
    assert sorted(outcome.failed) == ["e1-tiny/seed-2", "e2-tiny/seed-2"]
    assert sorted(outcome.done) == ["e1-tiny/seed-1", "e2-tiny/seed-1"]
    err = capsys.readouterr().err
    assert "failed: e1-tiny/seed-2" in err and "broken on purpose" in err
    assert str(tmp_path / "out" / "logs" / "e1-tiny" / "seed-2.log") in err
    # Run again with a working binary: only the failed jobs run.
    again = sweep.run(path, tmp_path / "out", binary=str(pursuit_binary()), quiet=True)
    assert sorted(again.done) == ["e1-tiny/seed-2", "e2-tiny/seed-2"] and len(again.skipped) == 2
