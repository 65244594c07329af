//! Fuzzing the sweep file: random files built from a pool of hostile lines (names that leave
//! the sweep's folder, repeated or huge seeds, args that would set the seed or the folders,
//! grids of a million points, wrong types, broken TOML, non-UTF-8 bytes). Whatever the file:
//! reading it never panics, a refusal names the file, and a sweep that is read keeps every rule
//! (plain and distinct experiments, distinct seeds, only the jobs' own flags, at most
//! `MAX_JOBS` jobs, and one job folder per job, inside `jobs/`).
//!
//! `PURSUIT_FUZZ_CASES` files (default 2000), from a fixed seed (`PURSUIT_FUZZ_SEED`).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use pursuit::sweep::{MAX_JOBS, Sweep};
use std::collections::BTreeSet;
use std::path::Path;

/// For each key of a sweep file, the lines it may get (`""`: the key left out); the first two
/// of each are valid.
const KEYS: [&[&str]; 7] = [
    &["", "name = \"s\"", "name = 5"],
    &["", "configs = \"configs\"", "configs = 5", "configs = \"/etc\""],
    &[
        "experiments = [\"e1\"]",
        "experiments = [\"e1\", \"e2\"]",
        "experiments = [\"e1\", \"e1\"]",
        "experiments = [\"/abs/path/tiny\"]",
        "experiments = [\"../configs/tiny\"]",
        "experiments = [\".hidden\"]",
        "experiments = []",
        "experiments = \"e1\"",
        "experiments = [5]",
        "",
    ],
    &[
        "seeds = [1, 2, 3]",
        "seeds = [7]",
        "seeds = [1, 1]",
        "seeds = [-3]",
        "seeds = [1.5]",
        "seeds = [99999999999999999999]",
        "seeds = []",
        "seeds = [true]",
        "",
    ],
    &[
        "",
        "args = [\"--quick\"]",
        "args = [\"--set\", \"train.hidden=16\"]",
        "args = [\"--episodes\", \"100\"]",
        "args = [\"--episodes=7\", \"--games\", \"3\"]",
        "args = [\"--set\", \"seed=99\"]",
        "args = [\"--out\", \"X\"]",
        "args = [\"--bogus\"]",
        "args = \"--quick\"",
        "args = [\"--episodes\"]",
        "args = [\"--games\", \"-1\"]",
    ],
    &["", "objective = \"paper-distance\"", "colour = \"red\"", "points = 3"],
    &[
        "",
        "[grid]\n\"train.hidden\" = [16, 32]",
        "[grid]\n\"train.hidden\" = []",
        "[grid]\n\"seed\" = [1]",
        "[grid]\n\"a\" = [1,2,3,4,5,6,7,8,9,10]\n\"b\" = [1,2,3,4,5,6,7,8,9,10]\n\"c\" = [1,2,3,4,5,6,7,8,9,10]\n\"d\" = [1,2,3,4,5,6,7,8,9,10]",
        "[[points]]\n\"train.batch\" = 512\n[[points]]",
        "[[points]]",
        "experiments = [\"e1\"\nseeds = 1",
    ],
];

#[test]
fn random_sweep_files_are_read_or_refused_and_what_is_read_keeps_every_rule() {
    let cases: u32 = std::env::var("PURSUIT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000);
    let seed = std::env::var("PURSUIT_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(20_261_218);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    });
    // Half the draws of each key fall on its first (valid) line, so files that read are common.
    let lines: Vec<_> = KEYS.iter().map(|k| 0..2 * k.len()).collect();
    let counts = std::cell::Cell::new((0u32, 0u32));
    runner
        .run(&(lines, any::<bool>()), |(picked, bytes)| {
            // One line per key (the table last: a table header would take the keys after it).
            let mut text = String::new();
            for (key, &k) in KEYS.iter().zip(&picked) {
                text.push_str(key.get(k).copied().unwrap_or(key[k % 2]));
                text.push('\n');
            }
            let path = Path::new("fuzz/sweep.toml");
            let read = if bytes {
                // Non-UTF-8 bytes are refused by the reader of the file; the text parser sees text.
                let file = tempfile::NamedTempFile::new().unwrap();
                std::fs::write(file.path(), [text.as_bytes(), b"\xff\xfe"].concat()).unwrap();
                let r = Sweep::read(file.path());
                prop_assert!(r.is_err(), "bytes that are not UTF-8 are refused");
                prop_assert!(r.unwrap_err().to_string().contains(&file.path().display().to_string()));
                return Ok(());
            } else {
                Sweep::parse(path, &text)
            };
            match read {
                Err(e) => {
                    let said = e.to_string();
                    prop_assert!(said.starts_with("fuzz/sweep.toml: "), "{said}");
                    prop_assert!(!said.contains('\n'), "one line: {said}");
                    counts.set((counts.get().0, counts.get().1 + 1));
                }
                Ok(sweep) => {
                    counts.set((counts.get().0 + 1, counts.get().1));
                    prop_assert!(sweep.job_count() <= MAX_JOBS && sweep.job_count() > 0);
                    let names: BTreeSet<&String> = sweep.experiments.iter().collect();
                    prop_assert_eq!(names.len(), sweep.experiments.len());
                    for e in &sweep.experiments {
                        prop_assert!(!e.contains('/') && !e.starts_with('.'), "{}", e);
                    }
                    let seeds: BTreeSet<u64> = sweep.seeds.iter().copied().collect();
                    prop_assert_eq!(seeds.len(), sweep.seeds.len());
                    let mut k = 0;
                    while k < sweep.args.len() {
                        let a = &sweep.args[k];
                        let flag = a.split('=').next().unwrap_or("");
                        prop_assert!(["--quick", "--episodes", "--games", "--set"].contains(&flag), "{}", a);
                        if !a.contains('=') && flag != "--quick" {
                            k += 1;
                            let value = &sweep.args[k];
                            prop_assert!(flag == "--set" || value.parse::<u64>().is_ok(), "{}", value);
                            prop_assert!(!value.starts_with("seed"), "{}", value);
                        }
                        k += 1;
                    }
                    let jobs = sweep.jobs(Path::new("configs"), Path::new("out"), "pursuit");
                    prop_assert_eq!(jobs.len(), sweep.job_count());
                    let folders: BTreeSet<_> = jobs.iter().map(|j| j.out.clone()).collect();
                    prop_assert_eq!(folders.len(), jobs.len(), "one folder per job");
                    for j in &jobs {
                        prop_assert!(j.out.starts_with("out/jobs"), "{}", j.out.display());
                        prop_assert_eq!(j.argv.iter().filter(|a| a.starts_with("seed=")).count(), 1);
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    let (read, refused) = counts.get();
    eprintln!("fuzzed {cases} sweep files: {read} read, {refused} refused (and the non-UTF-8 ones)");
    assert!(read > 0 && refused > 0);
}
