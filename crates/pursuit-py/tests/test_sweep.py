"""Sweeps on a real Ray cluster on this machine: a head and a worker bound to 127.0.0.1, a
2 x 2 sweep of the tiny game, the worker killed during a job, the job retried and its result
the same as an uninterrupted run's, and a second run doing nothing."""

from __future__ import annotations

import os
import re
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


def _sweep(dir: Path, body: str) -> Path:
    tiny_configs(dir)
    path = dir / "sweep.toml"
    path.write_text(body)
    return path


HEAD = 'name = "t"\nconfigs = "configs"\n'


def test_args_experiments_and_sizes_that_would_run_the_wrong_jobs_are_refused(tmp_path):
    """Issue 25 (W1, W2, C9): args that set the seed or the folders, or are not flags the jobs
    take; experiment names that leave the sweep's folder or repeat; grids of a million jobs."""
    cases = [
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [1, 2]\nargs = ["--set", "seed=99"]\n', "the seed is set by seeds"),
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [1]\nargs = ["--set", "train.hidden=16"]\n[grid]\n"train.hidden" = [8, 16]\n',
         "train.hidden is a setting the sweep varies"),
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [1]\nargs = ["--set", "train.hiden=16"]\n', "train.hiden"),
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [1]\nargs = "--quick"\n', "args must be a list of strings"),
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [1]\nargs = ["--bogus"]\n', 'args: "--bogus" is refused'),
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [1]\nargs = ["--out", "X"]\n', "the sweep gives every job its --out"),
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [1]\nargs = ["--episodes", "0"]\n', "must be a positive integer"),
        (HEAD + f'experiments = ["{tmp_path}/configs/e1-tiny"]\nseeds = [1]\n', "is not a plain name"),
        (HEAD + 'experiments = ["../configs/e1-tiny"]\nseeds = [1]\n', "is not a plain name"),
        (HEAD + 'experiments = ["e1-tiny", "e1-tiny"]\nseeds = [1]\n', "experiments must be distinct"),
        (HEAD + 'experiments = ["e1-tiny"]\nseeds = [99999999999999999999]\n', "largest TOML integer"),
        (HEAD + 'configs = 5\nexperiments = ["e1-tiny"]\nseeds = [1]\n', "not valid TOML"),
        ('configs = 5\nexperiments = ["e1-tiny"]\nseeds = [1]\n', "configs must be a string"),
    ]
    grid = "\n".join(f'"train.k{i}" = [{", ".join(str(v) for v in range(10))}]' for i in range(6))
    cases.append((HEAD + f'experiments = ["e1-tiny"]\nseeds = [1]\n[grid]\n{grid}\n', "more than 10000 jobs"))
    for k, (text, says) in enumerate(cases):
        dir = tmp_path / f"case-{k}"
        dir.mkdir()
        path = _sweep(dir, text)
        started = time.monotonic()
        with pytest.raises(ValueError, match=re.escape(says)):
            sweep.run(path, dir / "out", binary=str(pursuit_binary()), quiet=True)
        assert time.monotonic() - started < 10, f"case {k} took long to refuse"
        assert not (dir / "out").exists(), f"case {k}: nothing written"
        proc = subprocess.run([sys.executable, "-m", "pursuit.sweep", "list", str(path), "--out", str(dir / "o")],
                              capture_output=True, text=True)
        assert proc.returncode == 2 and says in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_the_runners_mistakes_are_one_line_errors_and_a_refused_run_claims_nothing(tmp_path):
    """Issue 25 (W15, U10): a refused run writes no sweep.toml; a missing file, a folder, a file
    as --out, bytes that are not UTF-8 and a NaN CPU count end in one `error:` line."""
    path = sweep_file(tmp_path)
    out = tmp_path / "trap"
    with pytest.raises(ValueError, match="--cpus-per-job 100"):
        sweep.run(path, out, binary=str(pursuit_binary()), cpus_per_job=100, quiet=True)
    assert not out.exists(), "the refused run claimed its --out"
    afile = tmp_path / "afile.txt"
    afile.write_text("mine")
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b'name = "\\xff\xff"\n')
    cases = [
        (["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o1")], "missing.toml"),
        (["run", str(tmp_path), "--out", str(tmp_path / "o2")], "is not a file"),
        (["run", str(path), "--out", str(afile), "--binary", str(pursuit_binary())], "is a file"),
        (["run", str(bad), "--out", str(tmp_path / "o3")], "bad.toml"),
        (["run", str(path), "--out", str(tmp_path / "o4"), "--cpus-per-job", "nan", "--binary", str(pursuit_binary())], "--cpus-per-job nan"),
    ]
    for argv, says in cases:
        proc = subprocess.run([sys.executable, "-m", "pursuit.sweep", *argv], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2, (argv, proc.stderr)
        assert proc.stderr.startswith("error: ") and says in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert afile.read_text() == "mine"
    for o in ("o1", "o2", "o3", "o4"):
        assert not (tmp_path / o).exists()
