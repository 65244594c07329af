//! The user's files are safe: each case a hostile user found, as the binary runs it. A command
//! writes only inside its output folder, replaces only a folder pursuit wrote, never deletes
//! what it did not create, refuses a second writer, and ends with one clear line on bad input.

mod common;

use common::{SMALL_TRAINING, ok, p, pursuit, refused, root};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The marker of a folder a killed writer was filling.
const INCOMPLETE: &str =
    r#"{"program": "pursuit", "command": "simulate", "version": "0.1.0", "complete": false, "files": []}"#;

/// The tiny scenario, as an absolute path (for commands run in another folder).
fn tiny() -> String {
    root().join("configs/tiny.toml").canonicalize().unwrap().display().to_string()
}

/// Runs `pursuit ARGS` in `dir`.
fn pursuit_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pursuit")).args(args).current_dir(dir).output().unwrap()
}

/// Every file and folder under `dir` with its content (folders as empty content), for
/// checking that a refused command changed nothing.
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let path = e.unwrap().path();
            let rel = path.strip_prefix(dir).unwrap().to_owned();
            if path.is_dir() {
                stack.push(path.clone());
                out.insert(rel, Vec::new());
            } else {
                out.insert(rel, fs::read(&path).unwrap());
            }
        }
    }
    out
}

/// A folder of `games` games of the tiny game.
fn games(out: &Path, games: usize) {
    ok(&pursuit(&["simulate", "--config", &tiny(), "--games", &games.to_string(), "--out", p(out)]));
}

/// A short training run of the tiny game.
fn train(run: &Path, extra: &[&str]) {
    let mut args = vec!["train", "--config", "configs/tiny.toml", "--episodes", "300", "--out", p(run)];
    args.extend(SMALL_TRAINING);
    args.extend(extra);
    ok(&pursuit(&args));
}

/// Waits until `ready` holds (at most a minute).
fn wait_for(what: &str, ready: impl Fn() -> bool) {
    let t0 = Instant::now();
    while !ready() {
        assert!(t0.elapsed() < Duration::from_secs(60), "{what}: not after a minute");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A running `pursuit ARGS`.
fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn analyze_replaces_no_folder_without_overwrite_and_never_its_own_input() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("G");
    games(&g, 20);
    let before = tree(dir.path());
    refused(&pursuit(&["analyze", p(&g), "--out", p(&g)]), &["already exists", "--overwrite"]);
    refused(
        &pursuit(&["analyze", p(&g), "--out", p(&g), "--overwrite"]),
        &["it is an input of this command"],
    );
    assert_eq!(tree(dir.path()), before, "nothing changed");

    // A training run with its test games inside: analysing them into the run is refused.
    let run = dir.path().join("R");
    train(&run, &[]);
    let test = run.join("test");
    ok(&pursuit(&["eval", "--run", p(&run), "--games", "20", "--out", p(&test)]));
    let before = tree(&run);
    refused(&pursuit(&["analyze", p(&test), "--out", p(&run)]), &["already exists"]);
    refused(&pursuit(&["analyze", p(&test), "--out", p(&run), "--overwrite"]), &["holds", "an input"]);
    assert_eq!(tree(&run), before, "the run is intact");

    // The default output folder: a second analysis needs --overwrite, and then replaces it.
    ok(&pursuit(&["analyze", p(&test)]));
    refused(&pursuit(&["analyze", p(&test)]), &["analysis already exists"]);
    ok(&pursuit(&["analyze", p(&test), "--overwrite"]));
    assert!(test.join("analysis/analysis.md").is_file());

    // bench analyze keeps its report only in a folder of its own.
    let x = dir.path().join("X");
    fs::create_dir(&x).unwrap();
    fs::write(x.join("notes.txt"), "mine").unwrap();
    refused(&pursuit(&["bench", "analyze", "--games", "20", "--out", p(&x)]), &["already exists"]);
    refused(
        &pursuit(&["bench", "analyze", "--games", "20", "--out", p(&x), "--overwrite"]),
        &["did not write"],
    );
    assert_eq!(fs::read_to_string(x.join("notes.txt")).unwrap(), "mine");
}

#[test]
fn overwrite_replaces_only_folders_pursuit_wrote_and_only_its_own_files() {
    let dir = tempfile::tempdir().unwrap();
    let x = dir.path().join("X");
    fs::create_dir(&x).unwrap();
    fs::write(x.join("thesis.txt"), "t").unwrap();
    let before = tree(dir.path());
    for args in [
        vec!["simulate", "--config", "configs/tiny.toml", "--games", "5", "--out", p(&x), "--overwrite"],
        vec!["solve", "--config", "configs/tiny.toml", "--out", p(&x), "--overwrite"],
        vec!["train", "--config", "configs/tiny.toml", "--episodes", "10", "--out", p(&x), "--overwrite"],
    ] {
        refused(&pursuit(&args), &["refusing to replace", "pursuit did not write it"]);
    }
    assert_eq!(tree(dir.path()), before, "the user's folder is as it was");

    // A folder pursuit wrote, into which the user put a file of their own.
    let g = dir.path().join("G");
    games(&g, 5);
    fs::write(g.join("my notes.txt"), "n").unwrap();
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            "configs/tiny.toml",
            "--games",
            "5",
            "--out",
            p(&g),
            "--overwrite",
        ]),
        &["did not write", "my notes.txt"],
    );
    fs::remove_file(g.join("my notes.txt")).unwrap();
    ok(&pursuit(&[
        "simulate",
        "--config",
        "configs/tiny.toml",
        "--games",
        "7",
        "--out",
        p(&g),
        "--overwrite",
    ]));
    assert_eq!(pursuit_env::records::read_folder(&g).unwrap().games.len(), 7);
    let names: Vec<String> =
        fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    assert_eq!(names.len(), 2, "no lock or temporary left beside: {names:?}");
}

#[test]
fn overwrite_never_touches_the_working_folder_its_ancestors_or_home() {
    let dir = tempfile::tempdir().unwrap();
    // D is a folder pursuit wrote (so only the protection can refuse it); the command runs in
    // D/in, a folder of the user's inside it.
    let d = dir.path().join("D");
    games(&d, 5);
    let inner = d.join("in");
    fs::create_dir(&inner).unwrap();
    let before = tree(dir.path());
    let tiny = tiny();
    for (out, what) in
        [("..", "an ancestor of the working folder"), (".", "the working folder"), ("/", "root")]
    {
        for command in [
            vec!["train", "--config", &tiny, "--episodes", "10", "--out", out, "--overwrite"],
            vec!["simulate", "--config", &tiny, "--games", "3", "--out", out, "--overwrite"],
        ] {
            refused(&pursuit_in(&inner, &command), &["refusing to replace", what]);
        }
    }
    // The home folder.
    let home = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(["simulate", "--config", &tiny, "--games", "3", "--out", p(&d), "--overwrite"])
        .env("HOME", &d)
        .output()
        .unwrap();
    refused(&home, &["refusing to replace", "the home folder"]);
    assert_eq!(tree(dir.path()), before, "nothing was deleted");
}

#[test]
fn train_overwrite_keeps_the_old_run_until_the_new_one_has_finished() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("R");
    train(&run, &[]);
    let before = tree(dir.path());
    // A setting that fails at the start: refused before anything is touched.
    let mut args = vec!["train", "--config", "configs/tiny.toml", "--out", p(&run), "--overwrite"];
    args.extend(["--set", "train.n_envs=1000000"]);
    refused(&pursuit(&args), &["train.n_envs must be at most 65536"]);
    assert_eq!(tree(dir.path()), before);

    // A replacement killed part way: the old run is as it was.
    let mut args = vec!["train", "--config", "configs/tiny.toml", "--episodes", "1000000", "--out", p(&run)];
    args.extend(["--overwrite", "--seed", "5"]);
    args.extend(SMALL_TRAINING);
    let mut child = spawn(&args);
    let tmp = || {
        fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(".R.tmp-"))
    };
    wait_for("the replacement's metrics", || {
        tmp().is_some_and(|t| fs::read_to_string(t.join("metrics.csv")).is_ok_and(|m| m.lines().count() > 50))
    });
    child.kill().unwrap();
    child.wait().unwrap();
    // (The killed process's lock file stays, released; the next writer takes it.)
    let mut now = tree(dir.path());
    now.retain(|p, _| !p.to_string_lossy().starts_with(".R.") && !p.ends_with(".pursuit-lock"));
    assert_eq!(now, before, "the old run is untouched by the killed replacement");

    // A replacement that finishes replaces it, and the killed one's leftovers are gone.
    let weights = fs::read(run.join("weights.safetensors")).unwrap();
    train(&run, &["--overwrite", "--seed", "5"]);
    assert_ne!(fs::read(run.join("weights.safetensors")).unwrap(), weights, "replaced by the new run");
    let names: Vec<String> =
        fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    assert_eq!(names, vec!["R".to_owned()], "no leftover beside the run");
}

#[test]
fn one_writer_per_folder() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("S");
    let lock = dir.path().join(".S.pursuit-lock");
    let mut first =
        spawn(&["simulate", "--config", "configs/tiny.toml", "--games", "20000000", "--out", p(&s)]);
    wait_for("the first writer's lock", || lock.exists());
    let second = pursuit(&["simulate", "--config", "configs/tiny.toml", "--games", "5", "--out", p(&s)]);
    refused(
        &second,
        &["is being written by another pursuit process", &format!("pid {}", first.id()), "simulate"],
    );
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(!s.exists(), "the killed writer left no folder");
    // The next writer removes what the killed one left.
    games(&s, 5);
    let names: Vec<String> =
        fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    assert_eq!(names, vec!["S".to_owned()], "leftovers of the killed writer are removed: {names:?}");

    // Two continuations of one training run.
    let run = dir.path().join("R");
    train(&run, &[]);
    let mut first = spawn(&["train", "--resume", "--out", p(&run), "--episodes", "1000000"]);
    wait_for("the training's lock", || run.join(".pursuit-lock").exists());
    let second = pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "400"]);
    refused(&second, &["is being written by another pursuit process", "pursuit train"]);
    first.kill().unwrap();
    first.wait().unwrap();
    let text = ok(&pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "400"]));
    assert!(text.contains("trained"), "{text}");
}

#[test]
fn an_out_that_names_a_file_is_refused_before_anything_is_touched() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("F");
    fs::write(&f, "mine").unwrap();
    let g = dir.path().join("G");
    games(&g, 20);
    let before = tree(dir.path());
    for args in [
        vec!["simulate", "--config", "configs/tiny.toml", "--games", "3", "--out", p(&f)],
        vec!["simulate", "--config", "configs/tiny.toml", "--games", "3", "--out", p(&f), "--overwrite"],
        vec!["solve", "--config", "configs/tiny.toml", "--out", p(&f)],
        vec!["analyze", p(&g), "--out", p(&f), "--overwrite"],
        vec!["train", "--config", "configs/tiny.toml", "--episodes", "10", "--out", p(&f)],
        vec!["exploit", "--pursuers", "greedy", "--starts", p(&g), "--out", p(&f)],
    ] {
        refused(&pursuit(&args), &["exists and is not a folder"]);
    }
    refused(&pursuit(&["reproduce", "--quick", "--out", p(&f)]), &["is not a folder"]);
    assert_eq!(tree(dir.path()), before, "the file and its folder are as they were");
}

#[test]
fn a_run_knows_its_game() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("R");
    train(&run, &[]);
    // config.json edited after training: the checkpoint is of another game.
    let config = run.join("config.json");
    let text = fs::read_to_string(&config).unwrap();
    fs::write(&config, text.replacen("\"width\": 5", "\"width\": 6", 1)).unwrap();
    let before = tree(&run);
    refused(
        &pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "400"]),
        &["other settings", "game.width is 5 in the checkpoint and 6 in config.json"],
    );
    assert_eq!(tree(&run), before, "a refused resume changes nothing");
    fs::write(&config, text).unwrap();
    // The learned players on another game.
    let out = dir.path().join("sim");
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            "configs/tiny.toml",
            "--set",
            "game.width=6",
            "--pursuers",
            &format!("learned:{}", run.display()),
            "--out",
            p(&out),
        ]),
        &["trained on another game", "game.width is 5 there and 6 here"],
    );
    assert!(!out.exists());
}

/// A suite folder of experiment files.
fn suite(dir: &Path, files: &[(&str, &str)]) -> PathBuf {
    let configs = dir.join("configs");
    fs::create_dir_all(&configs).unwrap();
    let tiny = fs::read_to_string(root().join("configs/tiny.toml"))
        .unwrap()
        .replace("suite = false", "suite = true");
    for (name, extra) in files {
        let text = tiny.replace("name = \"tiny\"", &format!("name = \"{name}\"")).replace("[game]", extra);
        fs::write(configs.join(format!("{name}.toml")), text).unwrap();
    }
    configs
}

fn reproduce<'a>(configs: &'a Path, out: &'a Path, episodes: &'a str) -> Vec<&'a str> {
    let mut args =
        vec!["reproduce", "--configs", p(configs), "--out", p(out), "--episodes", episodes, "--games", "40"];
    args.extend(SMALL_TRAINING);
    args
}

#[test]
fn reproduce_removes_only_its_own_leftovers_and_refuses_a_changed_experiment() {
    let dir = tempfile::tempdir().unwrap();
    let configs = suite(dir.path(), &[("e1-a", "[paper]\nexperiment = \"E1\"\n\n[game]")]);
    let out = dir.path().join("out");
    ok(&pursuit(&reproduce(&configs, &out, "200")));
    // The user's hidden files in an experiment's folder, a leftover of a killed step, and a
    // step to do again.
    let exp = out.join("e1-a");
    fs::create_dir_all(exp.join(".git")).unwrap();
    fs::write(exp.join(".git/config"), "g").unwrap();
    fs::write(exp.join(".env"), "e").unwrap();
    // A killed step's temporary folder carries pursuit's marker; a user's folder of the same
    // shape of name does not, and stays.
    fs::create_dir_all(exp.join(".test-greedy.tmp-999999")).unwrap();
    fs::write(exp.join(".test-greedy.tmp-999999/half"), "h").unwrap();
    fs::write(exp.join(".test-greedy.tmp-999999/.pursuit-output.json"), INCOMPLETE).unwrap();
    fs::create_dir_all(exp.join(".test-greedy.tmp-5")).unwrap();
    fs::write(exp.join(".test-greedy.tmp-5/mine"), "m").unwrap();
    fs::remove_dir_all(exp.join("test-greedy")).unwrap();
    ok(&pursuit(&reproduce(&configs, &out, "200")));
    assert_eq!(fs::read_to_string(exp.join(".git/config")).unwrap(), "g");
    assert_eq!(fs::read_to_string(exp.join(".env")).unwrap(), "e");
    assert!(!exp.join(".test-greedy.tmp-999999").exists(), "the leftover is removed");
    assert_eq!(fs::read_to_string(exp.join(".test-greedy.tmp-5/mine")).unwrap(), "m");
    assert!(exp.join("test-greedy/summary.json").is_file(), "the step ran again");

    // The experiment file changed: its finished steps would no longer fit it.
    let file = configs.join("e1-a.toml");
    let text = fs::read_to_string(&file).unwrap();
    fs::write(&file, text.replace("max_steps = 20", "max_steps = 25")).unwrap();
    let before = tree(&out);
    refused(
        &pursuit(&reproduce(&configs, &out, "200")),
        &["other settings", "game.max_steps is 20 there and 25 now"],
    );
    assert_eq!(tree(&out), before);
}

#[test]
fn an_experiments_role_comes_from_its_configuration() {
    let dir = tempfile::tempdir().unwrap();
    // Declared E2, but with shared reward: refused, whatever the file is called.
    let configs = suite(dir.path(), &[("e2-shared", "[paper]\nexperiment = \"E2\"\n\n[game]")]);
    let out = dir.path().join("out");
    refused(
        &pursuit(&reproduce(&configs, &out, "100")),
        &["paper.experiment = \"E2\"", "reward_mode is shared"],
    );
    assert!(!out.exists(), "nothing written");

    // Files whose names say nothing (and hold spaces), and an output folder with a space: the
    // roles come from the [paper] tables and the games, Fig. 14 pairs the two reward modes,
    // and every link of the report works.
    let dir = tempfile::tempdir().unwrap();
    let configs = suite(
        dir.path(),
        &[
            ("e7 first", "[paper]\nexperiment = \"E1\"\nlazy = \"present\"\n\n[game]"),
            (
                "e8 second",
                "[paper]\nexperiment = \"E2\"\nlazy = \"disappear\"\n\n[game]\nreward_mode = \"individual\"",
            ),
        ],
    );
    let out = dir.path().join("my results");
    ok(&pursuit(&reproduce(&configs, &out, "150")));
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    for want in [
        "Lazy pursuers, shared reward (E1)",
        "Lazy pursuers, individual reward (E2)",
        "## Shared against individual reward from identical starts (Fig. 14)",
        "start from identical positions",
    ] {
        assert!(md.contains(want), "report.md lacks '{want}'");
    }
    let links: Vec<&str> = md.split("](").skip(1).filter_map(|s| s.split(')').next()).collect();
    assert!(links.iter().any(|l| l.contains("e7%20first/")), "links are encoded: {links:?}");
    for link in links {
        let decoded = link.replace("%20", " ");
        assert!(out.join(&decoded).exists(), "report.md links a missing {link}");
    }
}

#[test]
fn sizes_beyond_what_the_machine_can_hold_or_finish_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let sim = |sets: &[&str]| {
        let mut args = vec!["simulate", "--config", "configs/tiny.toml", "--games", "3", "--out", p(&out)];
        for s in sets {
            args.extend(["--set", s]);
        }
        pursuit(&args)
    };
    refused(
        &sim(&["game.evader_speed=1500000000", "game.boundary=free"]),
        &["game.evader_speed", "at most 4096"],
    );
    refused(&sim(&["game.evader_speed=4294967295"]), &["game.evader_speed", "at most 4096"]);
    refused(&sim(&["game.max_steps=4294967295"]), &["game.max_steps must be at most 10000"]);
    refused(&sim(&["game.rho=1e400"]), &["--set game.rho=1e400", "not a valid value"]);
    refused(
        &pursuit(&["simulate", "--config", "configs/tiny.toml", "--games", "2000000000", "--out", p(&out)]),
        &["--games 2000000000", "1 to 1000000000"],
    );
    refused(
        &pursuit(&["simulate", "--config", "configs/tiny.toml", "--threads", "100000", "--out", p(&out)]),
        &["--threads 100000", "1 to 1024", "cores"],
    );
    refused(
        &pursuit(&["simulate", "--config", "/dev/zero", "--out", p(&out)]),
        &["/dev/zero", "larger than 16 MiB"],
    );
    let train =
        |set: &str| pursuit(&["train", "--config", "configs/tiny.toml", "--set", set, "--out", p(&out)]);
    refused(&train("train.hidden=100000"), &["train.hidden must be at most 8192"]);
    refused(&train("train.n_envs=1000000"), &["train.n_envs must be at most 65536"]);
    refused(&train("train.buffer=2000000000"), &["train.buffer = 2000000000", "more than the budget"]);
    // 53 x 53 fits a large machine now that the tables hold one placement per orbit of the
    // square's 8 symmetries (about 6 GB): refused under a budget of 1 GiB, with the estimate.
    refused(
        &Command::new(env!("CARGO_BIN_EXE_pursuit"))
            .args([
                "solve",
                "--config",
                "configs/e1-default.toml",
                "--set",
                "game.width=53",
                "--set",
                "game.height=53",
                "--out",
                p(&out),
            ])
            .current_dir(root())
            .env(pursuit_io::limits::LIMIT_VARIABLE, "1G")
            .output()
            .unwrap(),
        &["solving this game exactly", "8 symmetries", "more than the budget"],
    );
    refused(
        &pursuit(&["reproduce", "--configs", p(&dir.path().join("none")), "--games", "0", "--out", p(&out)]),
        &["--games 0"],
    );
    assert!(!out.exists(), "nothing was written");

    // A game record claiming four billion steps.
    let g = dir.path().join("G");
    games(&g, 3);
    let path = g.join("games.csv");
    let text = fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut f: Vec<String> = lines[1].split(',').map(str::to_owned).collect();
    f[2] = "4000000000".into();
    lines[1] = f.join(",");
    fs::write(&path, lines.join("\n") + "\n").unwrap();
    refused(
        &pursuit(&["render", p(&g), "--ascii"]),
        &["games.csv line 2", "steps 4000000000", "max_steps 20"],
    );
}

#[test]
fn every_setting_is_checked_and_unused_settings_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("G");
    games(&g, 30);
    for (set, field) in [
        ("analysis.k=0", "analysis.k"),
        ("analysis.k_max=0", "analysis.k_max"),
        ("analysis.perplexity=nan", "analysis.perplexity"),
        ("analysis.outlier_std=-5", "analysis.outlier_std"),
        ("analysis.pca_dims=0", "analysis.pca_dims"),
        ("analysis.min_strategy_score=nan", "analysis.min_strategy_score"),
        ("analysis.restarts=100000", "analysis.restarts"),
    ] {
        refused(&pursuit(&["analyze", p(&g), "--set", set]), &[field, "must be"]);
    }
    refused(&pursuit(&["analyze", p(&g), "--set", "game.width=12"]), &["analyze` does not use the [game]"]);
    let out = dir.path().join("o");
    let sim =
        |set: &str| pursuit(&["simulate", "--config", "configs/tiny.toml", "--set", set, "--out", p(&out)]);
    refused(&sim("train.hidden=0"), &["simulate` does not use the [train]"]);
    refused(&sim("game.rho=-1"), &["game.rho must be a number from 0 to 1e6"]);
    refused(&sim("game.d_l=-1"), &["game.d_l"]);
    // The clustering's own count is the one it needs.
    let text = ok(&pursuit(&["analyze", p(&g), "--set", "analysis.k=30", "--out", p(&dir.path().join("a"))]));
    assert!(text.contains("needs at least 32 games"), "{text}");
    // reproduce refuses a budget of nothing, writing nothing.
    let suite_out = dir.path().join("suite");
    refused(
        &pursuit(&["reproduce", "--quick", "--episodes", "0", "--out", p(&suite_out)]),
        &["--episodes 0"],
    );
    refused(&pursuit(&["reproduce", "--quick", "--games", "0", "--out", p(&suite_out)]), &["--games 0"]);
    assert!(!suite_out.exists());
    assert!(!out.exists());
}

/// Runs `pursuit ARGS` with standard output a pipe that is closed after `keep` bytes; returns
/// the exit status and standard error.
fn with_closed_stdout(args: &[&str], keep: usize) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut buf = vec![0u8; keep];
    std::io::Read::read_exact(&mut stdout, &mut buf).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn a_closed_standard_output_ends_a_command_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("G");
    games(&g, 3);
    // Frames printed slowly, the reader gone after the first bytes (`| head -1`).
    let (code, stderr) = with_closed_stdout(&["render", p(&g), "--ascii", "--delay-ms", "30"], 4);
    assert_eq!((code, stderr.as_str()), (Some(0), ""), "render --ascii | head -1");
    // The summary line written after the work, the reader already gone (`| true`).
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args([
            "simulate",
            "--config",
            "configs/tiny.toml",
            "--games",
            "50",
            "--out",
            p(&dir.path().join("S")),
        ])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty());
    assert!(dir.path().join("S/summary.json").is_file(), "the work is done before the summary line");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(["bench", "env", "--rounds", "10000", "--repeats", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!((out.status.code(), out.stderr.is_empty()), (Some(0), true), "bench env | head -1");
}

#[test]
fn messages_name_the_file_and_the_rule_in_one_short_line() {
    let dir = tempfile::tempdir().unwrap();
    let fresh = |name: &str| {
        let g = dir.path().join(name);
        games(&g, 4);
        g
    };
    // A row with a field too many: no Debug output.
    let g = fresh("a");
    let path = g.join("games.csv");
    let text = fs::read_to_string(&path).unwrap();
    fs::write(&path, text.replacen("\n1,", "\n1,x,", 1)).unwrap();
    let out = pursuit(&["render", p(&g), "--ascii"]);
    refused(&out, &["games.csv line 3", "has 7 fields where the header has 6"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains('{'), "no Debug output");
    // Bytes that are not UTF-8.
    let g = fresh("b");
    let path = g.join("trajectories.csv");
    let mut bytes = fs::read(&path).unwrap();
    let at = bytes.len() / 2;
    bytes[at] = 0xff;
    fs::write(&path, bytes).unwrap();
    refused(&pursuit(&["render", p(&g), "--ascii"]), &["trajectories.csv line", "not UTF-8"]);
    // A megabyte field is not echoed back.
    let g = fresh("c");
    let path = g.join("games.csv");
    let text = fs::read_to_string(&path).unwrap();
    fs::write(&path, text.replacen("\n0,", &format!("\n{},", "9".repeat(1 << 20)), 1)).unwrap();
    let out = pursuit(&["render", p(&g), "--ascii"]);
    refused(&out, &["games.csv line 2", "game '999"]);
    assert!(out.stderr.len() < 400, "{} bytes of message", out.stderr.len());
    let long = format!("game.width={}", "1".repeat(100_000));
    let out =
        pursuit(&["simulate", "--config", "configs/tiny.toml", "--set", &long, "--out", p(&g.join("x"))]);
    assert!(out.stderr.len() < 400 && out.status.code() == Some(2), "{} bytes", out.stderr.len());
    // An OS error is said once.
    let out = pursuit(&["render", p(&dir.path().join("none")), "--ascii"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("none").count(), 1, "{err}");
}

#[test]
fn leftovers_are_cleaned_and_damaged_copies_are_found() {
    let dir = tempfile::tempdir().unwrap();
    // A hidden temporary folder of a killed run is removed by the next run of the command.
    let s = dir.path().join("S");
    let leftover = dir.path().join(".S.tmp-999999");
    fs::create_dir(&leftover).unwrap();
    fs::write(leftover.join("trajectories.csv"), vec![b'x'; 1 << 20]).unwrap();
    fs::write(leftover.join(".pursuit-output.json"), INCOMPLETE).unwrap();
    games(&s, 3);
    assert!(!leftover.exists());
    // A training killed right after it started can be resumed.
    let run = dir.path().join("R");
    let mut args = vec!["train", "--config", "configs/tiny.toml", "--episodes", "100000", "--out", p(&run)];
    args.extend(SMALL_TRAINING);
    let mut child = spawn(&args);
    wait_for("the first checkpoint", || run.join("checkpoint.safetensors").exists());
    child.kill().unwrap();
    child.wait().unwrap();
    let text = ok(&pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "200"]));
    assert!(text.contains("trained"), "{text}");
    // A Parquet table that disagrees with the CSV tables.
    let other = dir.path().join("T");
    ok(&pursuit(&[
        "simulate",
        "--config",
        "configs/tiny.toml",
        "--games",
        "3",
        "--seed",
        "99",
        "--out",
        p(&other),
    ]));
    fs::copy(other.join("games.parquet"), s.join("games.parquet")).unwrap();
    refused(&pursuit(&["render", p(&s), "--ascii"]), &["games.parquet", "row 0", "games.csv says"]);
    fs::remove_file(s.join("trajectories.parquet")).unwrap();
    refused(&pursuit(&["render", p(&s), "--ascii"]), &["trajectories.parquet is missing"]);
}

#[test]
fn overwrite_replaces_only_an_earlier_output_of_the_same_command_and_never_a_player_it_reads() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("R");
    train(&run, &[]);
    let before = tree(dir.path());
    let learned = format!("learned:{}", run.display());
    // The run is read by the command (its learned players): never replaced by its output.
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            "configs/tiny.toml",
            "--pursuers",
            &learned,
            "--games",
            "3",
            "--out",
            p(&run),
            "--overwrite",
        ]),
        &["an input of this command"],
    );
    // Another command's folder.
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            "configs/tiny.toml",
            "--games",
            "3",
            "--out",
            p(&run),
            "--overwrite",
        ]),
        &["is a `run` folder (written by `pursuit train`), not a `games` folder"],
    );
    assert_eq!(tree(dir.path()), before);

    // A user's file inside a nested pursuit folder (exploit's games/) stops the replacement.
    let g = dir.path().join("G");
    games(&g, 10);
    let e = dir.path().join("E");
    ok(&pursuit(&["exploit", "--pursuers", "greedy", "--starts", p(&g), "--out", p(&e)]));
    fs::write(e.join("games/notes.md"), "n").unwrap();
    refused(
        &pursuit(&["exploit", "--pursuers", "greedy", "--starts", p(&g), "--out", p(&e), "--overwrite"]),
        &["did not write", "games/notes.md"],
    );
    assert_eq!(fs::read_to_string(e.join("games/notes.md")).unwrap(), "n");
}

#[test]
fn a_table_that_never_ends_and_an_analysis_too_large_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("G");
    games(&g, 3);
    #[cfg(unix)]
    {
        fs::remove_file(g.join("games.csv")).unwrap();
        std::os::unix::fs::symlink("/dev/zero", g.join("games.csv")).unwrap();
        refused(&pursuit(&["render", p(&g), "--ascii"]), &["games.csv", "not a regular file"]);
    }
    refused(
        &pursuit(&["bench", "analyze", "--games", "100000000"]),
        &["analysis of 100000000 games", "more than the budget"],
    );
}

#[test]
fn two_suites_in_one_folder_are_refused_and_a_closed_output_does_not_stop_a_suite() {
    let dir = tempfile::tempdir().unwrap();
    let configs = suite(dir.path(), &[("e1-a", "[paper]\nexperiment = \"E1\"\n\n[game]")]);
    let out = dir.path().join("out");
    let args = reproduce(&configs, &out, "5000");
    let mut first = spawn(&args);
    wait_for("the suite's lock", || out.join(".pursuit-lock").exists());
    refused(&pursuit(&args), &["is being written by another pursuit process", "pursuit reproduce"]);
    first.kill().unwrap();
    first.wait().unwrap();
    // `pursuit reproduce ... | head -1`: the steps' lines go nowhere, the suite goes on.
    let args = reproduce(&configs, &out, "5000");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(&args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let done = child.wait_with_output().unwrap();
    assert_eq!(done.status.code(), Some(0), "{}", String::from_utf8_lossy(&done.stderr));
    assert!(out.join("report.html").is_file(), "the suite finished and wrote its report");
}

#[test]
fn no_debug_output_in_a_refusal() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("G");
    ok(&pursuit(&[
        "simulate",
        "--config",
        "configs/tiny.toml",
        "--pursuers",
        "greedy",
        "--evader",
        "random",
        "--games",
        "6",
        "--out",
        p(&g),
    ]));
    // A captured game's capturer swapped: the outcome no longer matches the trajectory.
    let path = g.join("games.csv");
    let text = fs::read_to_string(&path).unwrap();
    let swapped = if text.contains(",pursuer_0,") {
        text.replacen(",pursuer_0,", ",pursuer_1,", 1)
    } else {
        text.replacen(",pursuer_1,", ",pursuer_0,", 1)
    };
    fs::write(&path, swapped).unwrap();
    let out = pursuit(&["render", p(&g), "--ascii"]);
    refused(&out, &["games.csv line", "outcome does not match", "by the rules it is captured by pursuer_"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("Outcome {") && !err.contains("Some("), "{err}");
}
