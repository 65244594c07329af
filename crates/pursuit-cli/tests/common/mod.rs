//! Helpers shared by the command-line tests: run the `pursuit` binary from the repository root
//! and check how it ended.
#![allow(dead_code)] // each test file uses a different subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (where `configs/` is).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `pursuit ARGS` from the repository root.
pub fn pursuit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pursuit")).args(args).current_dir(root()).output().unwrap()
}

/// Asserts success and returns standard output.
pub fn ok(out: &Output) -> String {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Asserts a refusal: exit status 2 and a one-line reason mentioning every word.
pub fn refused(out: &Output, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one-line reason, got: {stderr}");
    for w in words {
        assert!(stderr.contains(w), "'{stderr}' should mention '{w}'");
    }
}

/// A path as a command-line argument.
pub fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// `--set` arguments for a short training of the tiny game with small networks (seconds).
pub const SMALL_TRAINING: [&str; 10] = [
    "--set",
    "train.hidden=32",
    "--set",
    "train.batch=128",
    "--set",
    "train.warmup=512",
    "--set",
    "train.buffer=20000",
    "--set",
    "train.checkpoint_every=100",
];

/// The number printed just before `unit` in `text` (as in "23.30 ms" or "56.0 M agent-steps/s"),
/// asserted finite and positive: a smoke test of a benchmark checks the figure, not the words.
pub fn figure(text: &str, unit: &str) -> f64 {
    let before = text.split(unit).next().filter(|b| b.len() < text.len());
    let value = before
        .and_then(|b| b.trim_end().rsplit(|c: char| c.is_whitespace() || c == '(').next())
        .and_then(|n| n.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no number before '{unit}' in '{text}'"));
    assert!(value.is_finite() && value > 0.0, "'{value} {unit}' is not a positive figure: {text}");
    value
}

/// An output folder a refused command must not create. It lies inside a fresh temporary folder,
/// so a command that wrongly goes ahead writes there and not elsewhere on the machine (a test run
/// as root could otherwise create `/nonexistent/x`, and every later run would find it "already
/// existing"), and `check` asserts that nothing appeared.
pub struct Absent {
    dir: tempfile::TempDir,
}

impl Absent {
    pub fn new() -> Self {
        Absent { dir: tempfile::tempdir().unwrap() }
    }

    /// `<fresh temporary folder>/missing/x`: neither it nor its parent exists.
    pub fn arg(&self) -> String {
        p(&self.dir.path().join("missing").join("x")).to_string()
    }

    /// Asserts the refused command left no trace.
    pub fn check(&self) {
        let left = std::fs::read_dir(self.dir.path()).unwrap().count();
        assert_eq!(left, 0, "a refused command wrote into {}", self.dir.path().display());
    }
}
