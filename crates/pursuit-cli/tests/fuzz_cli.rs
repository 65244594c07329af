//! Fuzzing the binary as a user meets it: random command lines (commands, `--set` overrides
//! from a pool of hostile values, output targets that are new, a file, the user's folder, a
//! link to it, a pursuit folder of another command, one with a user's note in it, the command's
//! own input, the working folder or its parent, with and without `--overwrite`), each run in a
//! sandbox holding the user's files. Whatever the line: the exit status is 0 or 2, never a panic
//! or an abort; a refusal is one line; nothing changes outside the one folder the command may
//! write, and that folder is only ever one it may replace or a new one.
//!
//! The commands include `imitate` and the league's settings, and `pursuit report` on a sweep
//! folder damaged one of several ways (a job's file deleted, emptied or made garbage, a seed
//! folder copied under another name, the recorded sweep file broken), as the hostile user's
//! inputs of issue 25 reached them.
//!
//! `PURSUIT_FUZZ_CASES` command lines (default 400, a few seconds), from a fixed seed
//! (`PURSUIT_FUZZ_SEED` picks another).

mod common;

use common::{SMALL_TRAINING, root};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const SETS: [&str; 35] = [
    "game.width=7",
    "game.width=0",
    "game.width=100000",
    "game.height=3",
    "game.max_steps=4294967295",
    "game.max_steps=5",
    "game.evader_speed=1500000000",
    "game.pursuer_speed=2",
    "game.boundary=free",
    "game.boundary=diagonal",
    "game.rho=1e400",
    "game.rho=-1",
    "game.d_l=nan",
    "game.capture_radius=99",
    "game.n_pursuers=3",
    "game.obstacles=[{ x = 0, y = 0, width = 9, height = 9 }]",
    "train.hidden=0",
    "train.buffer=100000000000",
    "train.n_envs=1000000",
    "train.league.enabled=true",
    "train.league.teacher=-1",
    "train.league.teacher=5",
    "train.league.snapshots=241",
    "train.league.snapshots=0",
    "train.league.teacher_states=1048576",
    "train.league.evaders.learner=-5",
    "train.league.best_response_every=0",
    "train.exploit_every=10",
    "game.n_pursuers=4",
    "game.n_pursuers=1",
    "analysis.k=0",
    "analysis.perplexity=nan",
    "paper.experiment=E9",
    "seed=-3",
    "nonsense",
];

/// The ways a sweep folder is damaged before `pursuit report` reads it.
const DAMAGES: [&str; 9] = [
    "none",
    "delete a job's exploit.json",
    "empty a job's exploit.json",
    "garbage in a job's test/summary.json",
    "copy seed-1 as seed-01",
    "copy seed-1 over seed-2",
    "break sweep.toml",
    "delete a job's report.md",
    "truncate a job's test/games.csv",
];

/// Damages the sweep folder `sweep` (jobs `jobs/t/seed-1`, `seed-2`) by `DAMAGES[k]`.
fn damage(sweep: &Path, k: usize) {
    let job = |s: u32| sweep.join(format!("jobs/t/seed-{s}"));
    match k {
        1 => fs::remove_file(job(1).join("t/exploit/exploit.json")).unwrap(),
        2 => fs::write(job(1).join("t/exploit/exploit.json"), "{}").unwrap(),
        3 => fs::write(job(2).join("t/test/summary.json"), "\u{0}garbage{").unwrap(),
        4 => copy_dir(&job(1), &sweep.join("jobs/t/seed-01")),
        5 => {
            fs::remove_dir_all(job(2)).unwrap();
            copy_dir(&job(1), &job(2));
        }
        6 => fs::write(sweep.join("sweep.toml"), "experiments = [\"t\"\nseeds = 1").unwrap(),
        7 => fs::remove_file(job(2).join("report.md")).unwrap(),
        8 => {
            let games = job(1).join("t/test/games.csv");
            let text = fs::read_to_string(&games).unwrap();
            fs::write(&games, &text[..text.len() / 2]).unwrap();
        }
        _ => {}
    }
}

/// Where `--out` points, relative to the sandbox's working folder `work`.
const OUTS: [&str; 11] =
    ["new", "nested/new", "user", "link", "games", "noted", "run", "file.txt", ".", "..", "games/analysis"];

fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let path = e.path();
            let meta = fs::symlink_metadata(&path).unwrap();
            if meta.file_type().is_symlink() {
                out.insert(path.clone(), fs::read_link(&path).unwrap().to_string_lossy().as_bytes().to_vec());
            } else if meta.is_dir() {
                out.insert(path.clone(), Vec::new());
                stack.push(path);
            } else {
                out.insert(path.clone(), fs::read(&path).unwrap_or_default());
            }
        }
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

fn pursuit(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pursuit")).args(args).current_dir(dir).output().unwrap()
}

#[test]
fn random_command_lines_end_in_success_or_one_line_and_harm_no_file() {
    let cases: u32 = std::env::var("PURSUIT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400);
    let seed = std::env::var("PURSUIT_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(20_261_214);
    let tiny = root().join("configs/tiny.toml").canonicalize().unwrap().display().to_string();
    let sandbox = tempfile::tempdir().unwrap();
    // A folder of games and a training run, made once and copied into every case.
    let base = sandbox.path().join("base");
    fs::create_dir(&base).unwrap();
    let made = pursuit(&["simulate", "--config", &tiny, "--games", "12", "--out", "games"], &base);
    assert!(made.status.success());
    let mut train = vec!["train", "--config", &tiny, "--episodes", "40", "--out", "run"];
    train.extend(SMALL_TRAINING);
    assert!(pursuit(&train, &base).status.success());
    // A sweep folder of two finished jobs (seeds 1 and 2 of the tiny game as experiment t).
    let cfg = base.join("cfg");
    fs::create_dir(&cfg).unwrap();
    fs::write(
        cfg.join("t.toml"),
        fs::read_to_string(&tiny).unwrap().replace("suite = false", "suite = true"),
    )
    .unwrap();
    fs::create_dir(base.join("sweep")).unwrap();
    fs::write(
        base.join("sweep/sweep.toml"),
        "configs = \"../cfg\"\nexperiments = [\"t\"]\nseeds = [1, 2]\nargs = [\"--episodes\", \"40\", \"--games\", \"12\"]\n",
    )
    .unwrap();
    for seed in ["1", "2"] {
        let mut job =
            vec!["reproduce", "--configs", "cfg", "--only", "t", "--episodes", "40", "--games", "12"];
        let set = format!("seed={seed}");
        let out = format!("sweep/jobs/t/seed-{seed}");
        job.extend(["--set", &set, "--out", &out]);
        let made = pursuit(&job, &base);
        assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    }
    let command = 0..11usize;
    let sets = proptest::collection::vec(0..SETS.len(), 0..3);
    let strategy = ((command, sets, 0..OUTS.len(), any::<bool>(), 1..40usize), 0..DAMAGES.len());
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    });
    let k = std::cell::Cell::new(0);
    let ran = std::cell::Cell::new((0, 0));
    runner
        .run(&strategy, |((command, sets, out, overwrite, games), damaged)| {
            k.set(k.get() + 1);
            // The sandbox of one case: the user's files beside and around the working folder.
            let case = sandbox.path().join(format!("case-{}", k.get()));
            let work = case.join("work");
            copy_dir(&base, &work);
            fs::create_dir_all(work.join("user")).unwrap();
            fs::write(work.join("user/thesis.txt"), "mine").unwrap();
            fs::write(work.join("file.txt"), "a file").unwrap();
            fs::write(case.join("beside.txt"), "also mine").unwrap();
            #[cfg(unix)]
            std::os::unix::fs::symlink(work.join("user"), work.join("link")).unwrap();
            copy_dir(&work.join("games"), &work.join("noted"));
            fs::write(work.join("noted/notes.txt"), "my notes").unwrap();
            if command == 10 {
                damage(&work.join("sweep"), damaged);
            }
            let before = snapshot(&case);
            let out_arg = OUTS[out];
            let out_path = work.join(out_arg);
            let games_s = games.to_string();
            let mut args: Vec<String> = match command {
                0 => vec!["simulate", "--config", &tiny, "--games", &games_s],
                1 => vec!["solve", "--config", &tiny, "--summary-only"],
                2 => vec!["analyze", "games"],
                3 => vec!["exploit", "--pursuers", "greedy", "--evader", "greedy", "--starts", "games"],
                4 => vec!["train", "--config", &tiny, "--episodes", &games_s],
                5 => vec!["render", "games", "--game", "1"],
                6 => vec!["eval", "--run", "run", "--games", &games_s],
                7 => vec!["train", "--resume", "--episodes", "60"],
                8 => vec!["imitate", "--config", &tiny, "--epochs", "1", "--starts", &games_s],
                9 => vec!["bench", "analyze", "--games", &games_s],
                _ => vec!["report", "sweep", "--configs", "cfg", "--reps", &games_s],
            }
            .into_iter()
            .map(str::to_owned)
            .collect();
            if command == 4 {
                args.extend(SMALL_TRAINING.iter().map(|s| (*s).to_owned()));
            }
            if command == 8 && games % 2 == 0 {
                args.extend(["--boost".to_owned(), "1".to_owned()]);
            }
            for s in &sets {
                args.extend(["--set".to_owned(), SETS[*s].to_owned()]);
            }
            args.extend(["--out".to_owned(), out_arg.to_owned()]);
            if overwrite && command != 7 {
                args.push("--overwrite".into());
            }
            if command == 10 {
                // report takes no --set: its damage is its input.
                let at = args.iter().position(|a| a == "--set");
                if let Some(at) = at {
                    args.drain(at..args.len() - 2 - usize::from(overwrite));
                }
            }
            let arg_refs: Vec<&str> = args.iter().map(String::as_str).collect();
            let run = pursuit(&arg_refs, &work);
            let stderr = String::from_utf8_lossy(&run.stderr);
            let code = run.status.code();
            assert!(
                code == Some(0) || code == Some(2),
                "pursuit {args:?}: status {:?}, {stderr}",
                run.status
            );
            assert!(!stderr.contains("panicked"), "pursuit {args:?}: {stderr}");
            if code == Some(2) {
                let lines: Vec<&str> = stderr.trim_end().lines().collect();
                assert!(lines.len() == 1 && lines[0].starts_with("error: "), "pursuit {args:?}: {stderr}");
                ran.set((ran.get().0, ran.get().1 + 1));
            } else {
                ran.set((ran.get().0 + 1, ran.get().1));
            }
            // The one place the command may write: a new folder, an earlier output of the kind
            // it writes (games is a folder of games, which simulate and eval write; run is
            // train's), or for render the two files of its prefix.
            let existed = before.contains_key(&out_path);
            let own = match out_arg {
                "games" => (command == 0 || command == 6) && overwrite,
                "run" => command == 7 || (command == 4 && overwrite),
                _ => false,
            };
            let writable: Option<PathBuf> = if command == 5 {
                None
            } else if !existed || own {
                Some(out_path.clone())
            } else {
                None
            };
            let with_suffix = |ext: &str| {
                let mut name = out_path.as_os_str().to_owned();
                name.push(ext);
                PathBuf::from(name)
            };
            let may_change = |p: &Path| -> bool {
                if command == 5 {
                    // render --out PREFIX writes PREFIX.png and .svg, replacing them only with
                    // --overwrite, and lists them in the marker of a pursuit folder they are in.
                    let mine = p == with_suffix(".png") || p == with_suffix(".svg");
                    let marker = out_path
                        .parent()
                        .is_some_and(|d| p == d.join(".pursuit-output.json") && before.contains_key(p));
                    return (mine && (overwrite || !before.contains_key(p))) || marker;
                }
                writable.as_ref().is_some_and(|w| p.starts_with(w))
            };
            let after = snapshot(&case);
            for (path, bytes) in &before {
                if !may_change(path) {
                    assert_eq!(
                        after.get(path),
                        Some(bytes),
                        "pursuit {args:?} changed or removed {}",
                        path.display()
                    );
                }
            }
            for path in after.keys() {
                if !before.contains_key(path) {
                    let parent_of_out = out_path.starts_with(path); // `nested/` made for `nested/new`
                    assert!(
                        may_change(path) || parent_of_out,
                        "pursuit {args:?} wrote {} outside the folder it may write",
                        path.display()
                    );
                }
            }
            fs::remove_dir_all(&case).unwrap();
            Ok(())
        })
        .unwrap();
    let (done, refused) = ran.get();
    eprintln!("fuzzed {cases} command lines: {done} ran, {refused} refused");
    assert!(done > 0 && refused > 0, "both kinds of line are tried");
}
