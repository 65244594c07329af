"""Sweeps over seeds and settings, run as Ray tasks: ``python -m pursuit.sweep``.

A sweep file (TOML) names the experiments, the seeds and the settings to vary::

    name = "e1-e3-seeds"
    configs = "configs"               # the folder of scenario files (relative to the file)
    experiments = ["e1-default", "e2-individual-reward", "e3-obstacles"]
    seeds = [1, 2, 3, 4, 5]
    args = ["--quick"]                # --quick, --episodes N, --games N for every job
    objective = "..."                 # what a search optimises, declared before it runs

    [grid]                            # every combination of these (`--set` paths)
    "train.lr_actor" = [0.001, 0.0003]
    # or listed points instead of a grid:
    # [[points]]
    # "train.lr_actor" = 0.001

Each job is one resumable command line, ``pursuit reproduce --configs CONFIGS --only EXP --set
seed=S [--set PATH=VALUE ...] [ARGS] --out OUT/jobs/ID``, with its own output folder and its
log in ``OUT/logs/ID.log``. The sweep file, its rules, the jobs and their layout are the crate's
(``pursuit::sweep``, through the binding), the same model ``pursuit report`` reads a sweep folder
with; every job's settings are checked by the crate's loader before any job starts, and nothing
is written before every check has passed. A finished job (its ``report.md`` written, last, by reproduce) is skipped; a job
whose worker dies is retried by Ray (``--retries``), and its training resumes from its last
checkpoint. ``--address`` joins a running Ray cluster (every node needs this package and the
binary at the same path, and sees the sweep folder, as on a shared file system); without it a
local one is started, bound to 127.0.0.1 with usage statistics off, and stopped at the end.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pursuit import _native

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")


@dataclass
class Sweep:
    """A sweep file, read and checked by the crate (``pursuit::sweep``: every rule is the
    library's, the same ``pursuit report`` reads a sweep folder with)."""

    name: str
    configs: Path
    experiments: list[str]
    seeds: list[int]
    args: list[str] = field(default_factory=list)
    objective: str = ""
    points: list[dict[str, Any]] = field(default_factory=lambda: [{}])
    path: Path | None = None


@dataclass
class Job:
    """One command line of a sweep (``pursuit::sweep::Job``)."""

    id: str
    experiment: str
    seed: int
    point: dict[str, Any]
    argv: list[str]
    out: Path
    log: Path

    def finished(self) -> bool:
        return _native.job_finished(str(self.out))


def load(path: str | os.PathLike) -> Sweep:
    """Reads the sweep file `path`; a bad one raises ValueError naming the file, the key and
    the rule."""
    path = Path(path)
    raw = json.loads(_native.sweep_load(str(path)))
    return Sweep(
        name=raw["name"],
        configs=Path(raw["configs"]),
        experiments=list(raw["experiments"]),
        seeds=list(raw["seeds"]),
        args=list(raw["args"]),
        objective=raw["objective"],
        points=[dict(p["settings"]) for p in raw["points"]],
        path=path,
    )


def jobs(sweep: Sweep, out: Path, binary: str) -> list[Job]:
    """Every job of `sweep`, experiments x points x seeds, in that order."""
    raw = json.loads(_native.sweep_jobs(str(sweep.path), str(out), binary))
    return [
        Job(
            id=j["id"],
            experiment=j["experiment"],
            seed=j["seed"],
            point=sweep.points[j["point"] or 0],
            argv=j["argv"],
            out=Path(j["out"]),
            log=Path(j["log"]),
        )
        for j in raw
    ]


def check(sweep: Sweep) -> None:
    """Every experiment with every point's settings, checked as reproduce checks them, before
    any job starts (ValueError naming the file and the setting)."""
    _native.sweep_check(str(sweep.path))


def _die_with_parent() -> None:
    """In the job's process: be killed when the Ray worker that started it dies, so that its
    folder lock is released and the retry can take the folder over."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, 9)  # PR_SET_PDEATHSIG, SIGKILL
    except OSError:
        pass


def run_job(argv: list[str], log: str) -> int:
    """Runs one job's command line, its output in `log` (appended: a retry adds to it)."""
    Path(log).parent.mkdir(parents=True, exist_ok=True)
    with open(log, "a") as f:
        f.write(f"$ {' '.join(argv)}\n")
        f.flush()
        return subprocess.run(argv, stdout=f, stderr=subprocess.STDOUT, preexec_fn=_die_with_parent).returncode


@dataclass
class Outcome:
    """What a run of the sweep did."""

    done: list[str]
    skipped: list[str]
    failed: list[str]
    seconds: float


def _progress(done: int, pending: int, failed: int, total: int, started: float, fresh: int) -> str:
    elapsed = time.monotonic() - started
    eta = "-"
    if fresh and pending:
        eta = f"{elapsed / fresh * pending:.0f} s"
    return f"sweep: {done}/{total} done, {pending} running or queued, {failed} failed, {elapsed:.0f} s, ETA {eta}"


def run(
    path: str | os.PathLike,
    out: str | os.PathLike,
    address: str | None = None,
    binary: str | None = None,
    cpus_per_job: float = 1.0,
    retries: int = 3,
    quiet: bool = False,
) -> Outcome:
    """Runs the sweep of file `path` into `out` (see the module's docs). Everything is checked
    before anything is written: a refused sweep leaves `out` as it was."""
    sweep = load(path)
    check(sweep)
    out = Path(out)
    binary = binary or os.environ.get("PURSUIT_BIN") or shutil.which("pursuit")
    if not binary:
        raise ValueError("no pursuit binary: put it on PATH, set PURSUIT_BIN or pass --binary")
    own = address is None
    if not (isinstance(cpus_per_job, (int, float)) and math.isfinite(cpus_per_job) and cpus_per_job > 0):
        raise ValueError(f"--cpus-per-job {cpus_per_job}: give a positive number of CPUs")
    if own and cpus_per_job > (os.cpu_count() or 1):
        raise ValueError(f"--cpus-per-job {cpus_per_job}: this machine has {os.cpu_count()} CPUs")
    if not isinstance(retries, int) or retries < 0:
        raise ValueError(f"--retries {retries}: give 0 or more retries")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file: a sweep's folder must be a folder")
    recorded = out / "sweep.toml"
    if out.exists() and any(out.iterdir()) and not recorded.exists():
        raise ValueError(f"{out} is not empty and holds no sweep.toml: not a sweep folder; choose another folder")
    text = Path(path).read_text()
    if recorded.exists() and recorded.read_text() != text:
        raise ValueError(f"{out} holds another sweep ({recorded} differs from {path}): choose another folder")
    out.mkdir(parents=True, exist_ok=True)
    recorded.write_text(text)
    todo = jobs(sweep, out, str(Path(binary).resolve()))
    skipped = [j.id for j in todo if j.finished()]
    pending = [j for j in todo if not j.finished()]
    started = time.monotonic()
    if not pending:
        if not quiet:
            print(f"sweep: all {len(todo)} jobs finished already")
        return Outcome([], skipped, [], 0.0)

    host = "127.0.0.1" if own else address.split("://")[-1].rsplit(":", 1)[0]
    if host in ("127.0.0.1", "localhost"):
        # A cluster on this machine only: Ray's local mode takes 127.0.0.1 as this node's
        # address everywhere (it otherwise replaces 127.0.0.1 with the machine's interface
        # address, where nothing of a loopback cluster listens). Read when ray is imported.
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    import ray

    if own:
        ray.init(
            num_cpus=os.cpu_count(),
            include_dashboard=False,
            _node_ip_address="127.0.0.1",
            object_store_memory=80 * 1024 * 1024,
            log_to_driver=False,
            configure_logging=False,
        )
    else:
        ray.init(address=address, log_to_driver=False, configure_logging=False)
    try:
        remote = ray.remote(run_job).options(num_cpus=cpus_per_job, max_retries=retries)
        refs = {remote.remote(j.argv, str(j.log)): j for j in pending}
        tty = sys.stdout.isatty()
        done, failed = [], []
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1, timeout=1.0)
            for ref in ready:
                job = refs.pop(ref)
                try:
                    code = ray.get(ref)
                except Exception as e:  # the worker died more often than the retries allow
                    code = f"lost ({type(e).__name__})"
                (done if code == 0 and job.finished() else failed).append(job.id)
                if job.id in failed and not quiet:
                    print(f"\nsweep: job {job.id} failed ({code}); its log: {job.log}", file=sys.stderr)
            if not quiet and (tty or ready):
                line = _progress(len(done) + len(skipped), len(refs), len(failed), len(todo), started, len(done))
                # One line redrawn on a terminal; a line per finished job in a log.
                print("\r" + line if tty else line, end="" if tty else "\n", flush=True)
        if not quiet and tty:
            print()
        if not quiet:
            for jid in failed:
                log = next(j.log for j in pending if j.id == jid)
                tail = log.read_text().splitlines()[-3:] if log.exists() else []
                print(f"failed: {jid} ({log})\n  " + "\n  ".join(tail), file=sys.stderr)
        return Outcome(done, skipped, failed, time.monotonic() - started)
    finally:
        if own:
            ray.shutdown()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pursuit.sweep", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the jobs of a sweep file (finished ones are skipped)")
    r.add_argument("file", help="the sweep file (TOML)")
    r.add_argument("--out", required=True, help="the sweep's folder: jobs/, logs/, sweep.toml")
    r.add_argument("--address", help="a running Ray cluster (default: start a local one on 127.0.0.1)")
    r.add_argument("--binary", help="the pursuit binary (default: $PURSUIT_BIN, else pursuit on PATH)")
    r.add_argument("--cpus-per-job", type=float, default=1.0, help="Ray CPUs each job takes (default 1)")
    r.add_argument("--retries", type=int, default=3, help="times a job whose worker died is retried")
    l = sub.add_parser("list", help="print the jobs' command lines without running them")
    l.add_argument("file")
    l.add_argument("--out", required=True)
    l.add_argument("--binary", default="pursuit")
    args = parser.parse_args(argv)
    try:
        if args.command == "list":
            sweep = load(args.file)
            check(sweep)
            todo = jobs(sweep, Path(args.out), args.binary)
            print(f"sweep {sweep.name}: {len(todo)} jobs")
            for job in todo:
                state = "finished" if job.finished() else "to run"
                print(f"{job.id} ({state}): {' '.join(job.argv)}")
            return 0
        outcome = run(args.file, args.out, args.address, args.binary, args.cpus_per_job, args.retries)
    except BrokenPipeError:
        # A closed standard output (`... list | head -1`) ends the command quietly.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 1 if outcome.failed else 0


if __name__ == "__main__":
    sys.exit(main())
