//! Regression tests of the command line, each named after the defect it pins (issue 25 and
//! `shared/defects-found.md`: the item number, or C crash / W wrong result / U unclear
//! message): the binary run as a user runs it, and what it must say or keep.

mod common;

use common::{Absent, SMALL_TRAINING, ok, p, pursuit, refused};
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const TINY: &str = "configs/tiny.toml";

/// Runs the binary with `envs` set.
fn pursuit_env(envs: &[(&str, &str)], args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pursuit"));
    c.args(args).current_dir(common::root());
    for (k, v) in envs {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn train(out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["train", "--config", TINY, "--episodes", "200", "--out", p(out)];
    args.extend(SMALL_TRAINING);
    args.extend(extra);
    ok(&pursuit(&args))
}

/// `chattr +i` (as the hostile user did, being root): `false` where the file system or the
/// user cannot.
fn immutable(path: &Path, on: bool) -> bool {
    Command::new("chattr")
        .args([if on { "+i" } else { "-i" }, p(path)])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn item_2_a_robust_run_is_replaced_with_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("robust");
    let measured = ["--set", "train.exploit_every=100", "--set", "train.exploit_starts=20"];
    train(&run, &measured);
    assert!(run.join("exploitability.csv").is_file());
    train(&run, &[&measured[..], &["--overwrite"]].concat());
    // A run written before the run's files included exploitability.csv (its marker lists the
    // eight others) is the run's too.
    let marker = run.join(".pursuit-output.json");
    let text = std::fs::read_to_string(&marker).unwrap();
    let old = text.replace("    \"exploitability.csv\",\n", "").replace("  \"kind\": \"run\",\n", "");
    assert_ne!(old, text);
    std::fs::write(&marker, old).unwrap();
    train(&run, &[&measured[..], &["--overwrite"]].concat());
}

#[test]
fn item_5_imitate_refuses_four_pursuers_before_any_work() {
    let t0 = Instant::now();
    let absent = Absent::new();
    let out = pursuit(&["imitate", "--config", TINY, "--set", "game.n_pursuers=4", "--out", &absent.arg()]);
    refused(&out, &["at most 3 pursuers", "game.n_pursuers is 4"]);
    absent.check();
    assert!(t0.elapsed() < Duration::from_secs(20), "refused only after {:?}", t0.elapsed());
}

#[test]
fn c2_weights_and_checkpoints_that_are_no_files_or_do_not_fit_are_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    train(&run, &[]);
    let weights = run.join("weights.safetensors");
    std::fs::remove_file(&weights).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &weights).unwrap();
    let learned = format!("learned:{}", run.display());
    let out = dir.path().join("x");
    let t0 = Instant::now();
    refused(
        &pursuit(&["simulate", "--config", TINY, "--pursuers", &learned, "--games", "3", "--out", p(&out)]),
        &["weights.safetensors", "not a regular file"],
    );
    std::fs::remove_file(&weights).unwrap();
    std::fs::File::create(&weights).unwrap().set_len(3 << 30).unwrap();
    refused(
        &pursuit(&["simulate", "--config", TINY, "--pursuers", &learned, "--games", "3", "--out", p(&out)]),
        &["header length 0 does not fit its 3221225472 bytes"],
    );
    assert!(t0.elapsed() < Duration::from_secs(10), "a 3 GiB file read whole?");
    let checkpoint = run.join("checkpoint.safetensors");
    std::fs::remove_file(&checkpoint).unwrap();
    std::os::unix::fs::symlink("/dev/urandom", &checkpoint).unwrap();
    refused(&pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "400"]), &["not a regular file"]);
}

#[test]
fn c3_the_teachers_batch_counts_in_the_memory_estimate() {
    let absent = Absent::new();
    let out = pursuit_env(
        &[("PURSUIT_MEMORY_LIMIT", "2000000000")],
        &[
            "train",
            "--config",
            TINY,
            "--episodes",
            "300",
            "--set",
            "train.league.enabled=true",
            "--set",
            "train.league.teacher=1",
            "--set",
            "train.league.teacher_states=1048576",
            "--set",
            "train.warmup=512",
            "--set",
            "train.batch=64",
            "--set",
            "train.update_every=10",
            "--out",
            &absent.arg(),
        ],
    );
    refused(
        &out,
        &[
            "the teacher's batch (train.league.teacher_states)",
            "more than the budget",
            "PURSUIT_MEMORY_LIMIT",
        ],
    );
    absent.check();
}

#[test]
fn c4_imitate_boosts_from_many_starts_in_bounded_batches() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("im");
    let said = ok(&pursuit(&[
        "imitate",
        "--config",
        TINY,
        "--epochs",
        "2",
        "--hidden",
        "16",
        "--boost",
        "1",
        "--starts",
        "20000",
        "--out",
        p(&out),
    ]));
    assert!(said.contains("imitated the optimal players"), "{said}");
}

#[test]
fn c8_the_ascii_view_of_a_far_free_game_stays_the_grids_size() {
    let dir = tempfile::tempdir().unwrap();
    let far = dir.path().join("far");
    ok(&pursuit(&[
        "simulate",
        "--config",
        TINY,
        "--set",
        "game.boundary=\"free\"",
        "--set",
        "game.evader_speed=4096",
        "--set",
        "game.max_steps=200",
        "--evader",
        "greedy",
        "--games",
        "1",
        "--out",
        p(&far),
    ]));
    let t0 = Instant::now();
    let text = ok(&pursuit(&["render", p(&far), "--ascii"]));
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert!(text.len() < 2_000_000, "{} bytes", text.len());
    assert!(text.contains("outside this view"), "the far agent is named");
}

#[test]
fn w9_settings_without_effect_or_invalid_are_refused() {
    let absent = Absent::new();
    refused(
        &pursuit(&[
            "train",
            "--config",
            TINY,
            "--set",
            "train.exploit_every=100",
            "--set",
            "game.boundary=\"free\"",
            "--out",
            &absent.arg(),
        ]),
        &["train.exploit_every measures exploitability with the exact solver", "free"],
    );
    for (set, says) in [
        ("train.league.teacher=-1", "train.league.teacher must be in [0, inf)"),
        ("train.league.evaders.learner=-5", "every weight must be a finite number"),
        ("train.league.snapshots=0", "train.league.snapshots must be 1 to 240 (got 0)"),
        ("train.exploit_starts=0", "train.exploit_starts must be 1 to 100000 (got 0)"),
    ] {
        refused(&pursuit(&["train", "--config", TINY, "--set", set, "--out", &absent.arg()]), &[says]);
    }
    absent.check();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("h0.toml");
    std::fs::write(&file, "[train]\nhidden = 0\n").unwrap();
    refused(
        &pursuit(&["simulate", "--config", p(&file), "--games", "2", "--out", p(&dir.path().join("x"))]),
        &["train.hidden must be at least 1"],
    );
}

#[test]
fn w10_resume_that_trains_nothing_is_refused_and_the_window_is_said() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let said = train(&run, &[]);
    assert!(said.contains("success over the last 20") || said.contains("success over the last 2"), "{said}");
    assert!(!said.contains("last 1000"), "{said}");
    refused(
        &pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "100"]),
        &["has trained", "give a larger --episodes"],
    );
}

#[test]
fn w11_k_max_1_gives_one_cluster() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "40", "--out", p(&g)]));
    let said = ok(&pursuit(&["analyze", p(&g), "--set", "analysis.k_max=1"]));
    assert!(said.contains("K = 1"), "{said}");
}

#[test]
fn w12_a_malformed_memory_limit_is_an_error_and_a_unit_is_read() {
    let absent = Absent::new();
    let out = absent.arg();
    let args = ["train", "--config", TINY, "--out", &out];
    for bad in ["abc", "1e6", "1_000_000", "-5", "4X"] {
        refused(
            &pursuit_env(&[("PURSUIT_MEMORY_LIMIT", bad)], &args),
            &["PURSUIT_MEMORY_LIMIT", "is not a memory size"],
        );
    }
    refused(
        &pursuit_env(&[("PURSUIT_MEMORY_LIMIT", "1M")], &args),
        &["more than the budget of 1 MiB (PURSUIT_MEMORY_LIMIT)"],
    );
    absent.check();
}

#[test]
fn w13_render_keeps_the_prefix_whole_and_u12_its_figures_belong_to_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g1");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "5", "--out", p(&g)]));
    for (prefix, png) in
        [("afile.txt", "afile.txt.png"), ("fig.v2", "fig.v2.png"), ("plain.png", "plain.png")]
    {
        let said = ok(&pursuit(&["render", p(&g), "--out", p(&dir.path().join(prefix))]));
        assert!(dir.path().join(png).is_file(), "{said}");
    }
    // Drawn into the folder of games: the folder is still pursuit's to replace.
    ok(&pursuit(&["render", p(&g), "--out", p(&g.join("games"))]));
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "5", "--out", p(&g), "--overwrite"]));
}

#[test]
fn w14_a_failed_resume_leaves_the_run_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    train(&run, &[]);
    let checkpoint = run.join("checkpoint.safetensors");
    let before: Vec<Vec<u8>> = ["config.json", "metrics.csv", "losses.csv"]
        .iter()
        .map(|f| std::fs::read(run.join(f)).unwrap())
        .collect();
    if !immutable(&checkpoint, true) {
        eprintln!("skipped: chattr +i is not available here");
        return;
    }
    let out = pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "400"]);
    immutable(&checkpoint, false);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let after: Vec<Vec<u8>> = ["config.json", "metrics.csv", "losses.csv"]
        .iter()
        .map(|f| std::fs::read(run.join(f)).unwrap())
        .collect();
    assert!(before == after, "config.json and the logs are as they were");
    ok(&pursuit(&["train", "--resume", "--out", p(&run), "--episodes", "400"]));
}

#[test]
fn u1_missing_arguments_are_named() {
    for (args, says) in [
        (&["simulate", "--config", TINY][..], "--out <DIR>"),
        (&["train", "--out", "x"][..], "--config <FILE>"),
        (&["render"][..], "<DIR>"),
        (&["exploit", "--starts", "g1", "--out", "x"][..], "--pursuers"),
    ] {
        refused(&pursuit(args), &["the following required arguments were not provided:", says]);
    }
    refused(
        &pursuit(&["simulate", "--config", TINY, "--games", "-1", "--out", "x"]),
        &["invalid value '-1' for '--games"],
    );
}

#[test]
fn u2_best_response_refusals_name_the_side_and_the_flags_given() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g1");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "5", "--out", p(&g)]));
    let x = dir.path().join("x");
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            TINY,
            "--pursuers",
            "best-response",
            "--evader",
            "random",
            "--out",
            p(&x),
        ]),
        &["deterministic evader policy; 'random' is not one"],
    );
    refused(
        &pursuit(&["exploit", "--evader", "random", "--starts", p(&g), "--out", p(&x)]),
        &["--evader random", "deterministic evader policy"],
    );
    let out = pursuit(&["exploit", "--pursuers", "best-response", "--starts", p(&g), "--out", p(&x)]);
    refused(&out, &["--pursuers best-response: exploit measures a fixed player"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("--evader"), "a flag the user never gave");
    let help = ok(&pursuit(&["simulate", "--help"]));
    assert!(
        help.split("--evader").next().unwrap().contains("best-response"),
        "--pursuers lists best-response"
    );
}

#[test]
fn u3_a_figure_that_cannot_be_written_says_why_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g1");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "5", "--out", p(&g)]));
    let ro = dir.path().join("RO");
    std::fs::create_dir(&ro).unwrap();
    if !immutable(&ro, true) {
        eprintln!("skipped: chattr +i is not available here");
        return;
    }
    let out = pursuit(&["render", p(&g), "--out", p(&ro.join("fig"))]);
    immutable(&ro, false);
    refused(&out, &["cannot draw", "Operation not permitted"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("ImageError") && !stderr.contains("Os {"), "{stderr}");
}

#[test]
fn u4_u6_u7_messages_name_the_flag_the_file_and_the_field() {
    let absent = Absent::new();
    refused(
        &pursuit(&["imitate", "--config", TINY, "--starts", "0", "--out", &absent.arg()]),
        &["--starts 0"],
    );
    refused(
        &pursuit(&["reproduce", "--only", "tiny", "--out", &absent.arg()]),
        &["tiny.toml says suite = false"],
    );
    absent.check();
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g1");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "20", "--out", p(&g)]));
    let summary = g.join("summary.json");
    let text = std::fs::read_to_string(&summary).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["success_rate"] = serde_json::json!(7.5);
    std::fs::write(&summary, v.to_string()).unwrap();
    refused(&pursuit(&["analyze", p(&g)]), &["does not match the games: success_rate is 7.5 there"]);
}

#[test]
fn u8_analyzes_help_gives_an_example_it_takes() {
    let help = ok(&pursuit(&["analyze", "--help"]));
    assert!(help.contains("--set analysis.k=4"), "{help}");
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g1");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "20", "--out", p(&g)]));
    ok(&pursuit(&["analyze", p(&g), "--set", "analysis.k=4"]));
}

#[test]
fn u11_a_full_standard_output_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g1");
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(["simulate", "--config", TINY, "--games", "5", "--out", p(&g)])
        .current_dir(common::root())
        .stdout(full)
        .output()
        .unwrap();
    refused(&out, &["writing the summary to standard output", "No space left on device"]);
    assert!(g.join("summary.json").is_file(), "the folder was written whole");
}

#[test]
fn u12_no_capture_is_said_and_bench_checks_its_json_folder_first() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g");
    let said = ok(&pursuit(&[
        "simulate",
        "--config",
        TINY,
        "--set",
        "game.max_steps=1",
        "--set",
        "game.start={ pursuers = [[0, 0], [0, 1]], evader = [3, 3] }",
        "--games",
        "3",
        "--out",
        p(&g),
    ]));
    assert!(said.contains("no capture") && !said.contains("mean capture - steps"), "{said}");
    let t0 = Instant::now();
    let absent = Absent::new();
    let json = format!("{}/x.json", absent.arg());
    refused(&pursuit(&["bench", "--json", &json, "env"]), &["does not exist"]);
    absent.check();
    assert!(t0.elapsed() < Duration::from_secs(5), "checked before measuring");
}
