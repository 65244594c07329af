//! `pursuit report` on a sweep folder: every number read from the jobs' own outputs, the
//! statistics over seeds, the paper's values beside them, and the files a script reads.

mod common;

use common::{ok, p, pursuit, refused, root};
use pursuit_analysis::uncertainty::{Aggregate, Bootstrap, Scores};
use pursuit_cli::commands::report::{Quantity, SweepReport};
use std::path::Path;

/// A sweep folder of `seeds` finished jobs of one tiny experiment (with a `[paper]` table),
/// each a `pursuit reproduce` folder at `jobs/e1-tiny/seed-S`.
fn sweep(dir: &Path, seeds: &[u64]) {
    sweep_at(dir, seeds, None);
}

/// [`sweep`] at a point of a search: `jobs/e1-tiny/point-K/seed-S`, with `--set SETTING`.
fn sweep_at(dir: &Path, seeds: &[u64], point: Option<(usize, &str)>) {
    let configs = dir.join("configs");
    std::fs::create_dir_all(&configs).unwrap();
    let tiny = std::fs::read_to_string(root().join("configs/tiny.toml"))
        .unwrap()
        .replace("suite = false", "suite = true");
    let e1 = tiny.replace("name = \"tiny\"", "name = \"e1-tiny\"")
        + "\n[paper]\nexperiment = \"E1\"\nsuccess = 0.999\nk = 4\ncaptures = { boundary = 675, corner = 100, interior = 224 }\n";
    std::fs::write(configs.join("e1-tiny.toml"), e1).unwrap();
    for seed in seeds {
        let job = match point {
            Some((k, _)) => format!("jobs/e1-tiny/point-{k}/seed-{seed}"),
            None => format!("jobs/e1-tiny/seed-{seed}"),
        };
        let out = dir.join(job);
        let set = format!("seed={seed}");
        let mut args = vec!["reproduce", "--configs", p(&configs), "--only", "e1-tiny", "--set", &set];
        if let Some((_, setting)) = point {
            args.extend(["--set", setting]);
        }
        args.extend(["--episodes", "600", "--games", "40", "--out", p(&out)]);
        ok(&pursuit(&args));
    }
}

fn success_of(summary: &Path) -> f64 {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
    v["success_rate"].as_f64().unwrap()
}

#[test]
fn the_report_gives_every_seeds_numbers_with_intervals_beside_the_papers() {
    let dir = tempfile::tempdir().unwrap();
    let seeds = [1, 2, 3];
    sweep(dir.path(), &seeds);
    // An unfinished job is left out and counted.
    std::fs::create_dir_all(dir.path().join("jobs/e1-tiny/seed-9")).unwrap();
    let configs = dir.path().join("configs");
    let said = ok(&pursuit(&["report", p(dir.path()), "--configs", p(&configs), "--reps", "4000"]));
    assert!(said.contains("3 jobs of 1 experiment"), "{said}");
    let out = dir.path().join("report");
    let report: SweepReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("seeds.json")).unwrap()).unwrap();
    assert_eq!(report.unfinished.len(), 1);
    let e = &report.experiments[0];
    assert_eq!((e.experiment.as_str(), e.seeds.as_slice()), ("e1-tiny", &seeds[..]));
    // The success of each seed is its test folder's, and the estimates are the library's.
    let success: Vec<f64> = seeds
        .iter()
        .map(|s| success_of(&dir.path().join(format!("jobs/e1-tiny/seed-{s}/e1-tiny/test/summary.json"))))
        .collect();
    let x = &e.quantities[&Quantity::Success];
    assert_eq!(x.values, success);
    let b = Bootstrap { reps: 4000, ..Bootstrap::default() };
    assert_eq!(x.mean, b.interval(&Scores::of_runs(&success).unwrap(), Aggregate::Mean));
    let greedy: Vec<f64> = seeds
        .iter()
        .map(|s| {
            success_of(&dir.path().join(format!("jobs/e1-tiny/seed-{s}/e1-tiny/test-greedy/summary.json")))
        })
        .collect();
    assert_eq!(e.quantities[&Quantity::SuccessGreedy].values, greedy);
    // Location shares of each reading sum to 1 on every seed.
    for readings in [
        [Quantity::Corner, Quantity::Boundary, Quantity::Interior],
        [Quantity::NearCorner, Quantity::NearBoundary, Quantity::NearInterior],
    ] {
        for i in 0..seeds.len() {
            let total: f64 = readings.iter().map(|q| e.quantities[q].values[i]).sum();
            assert!((total - 1.0).abs() < 1e-9, "{readings:?} seed {i}: {total}");
        }
    }
    // The paper's values come from the [paper] table: 675 / 100 / 224 of 999 captures.
    assert_eq!(e.paper[&Quantity::Success], 0.999);
    assert_eq!(e.paper[&Quantity::Corner], 100.0 / 999.0);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains(&format!(
            "| success vs the co-trained evader | 0.999 | {} over 3 seeds |",
            x.mean.show(3)
        )),
        "{md}"
    );
    assert!(md.contains("they fit \""), "the reading of the paper's locations is given: {md}");
    // marl-eval's layout: environment, task, algorithm, run, metrics as lists.
    let marl: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("marl-eval.json")).unwrap()).unwrap();
    let run = &marl["pursuit"]["e1-tiny"]["maddpg"]["seed_2"];
    assert_eq!(run["absolute_metrics"]["success"][0].as_f64().unwrap(), success[1]);
    assert!(run["step_0"]["step_count"].as_u64().unwrap() >= 600, "the episodes trained");
    for fig in ["success", "captures-on-cells", "captures-near-edge"] {
        let svg = std::fs::read_to_string(out.join(format!("figures/{fig}.svg"))).unwrap();
        assert!(svg.contains("e1-tiny"), "{fig}");
    }
    assert!(std::fs::read_to_string(out.join("report.html")).unwrap().contains("<img"));
    // The report is not replaced without --overwrite, and is with it.
    refused(&pursuit(&["report", p(dir.path()), "--configs", p(&configs)]), &["already exists"]);
    ok(&pursuit(&["report", p(dir.path()), "--configs", p(&configs), "--reps", "100", "--overwrite"]));
}

#[test]
fn a_search_scores_every_point_by_its_distance_to_the_paper() {
    let dir = tempfile::tempdir().unwrap();
    sweep_at(dir.path(), &[1, 2], Some((0, "train.hidden=16")));
    sweep_at(dir.path(), &[1, 2], Some((1, "train.hidden=32")));
    let configs = dir.path().join("configs");
    ok(&pursuit(&["report", p(dir.path()), "--configs", p(&configs), "--reps", "1000"]));
    let out = dir.path().join("report");
    let report: SweepReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("seeds.json")).unwrap()).unwrap();
    assert_eq!(
        report.search.len(),
        2,
        "{:?}",
        report.experiments.iter().map(|e| (&e.point, e.seeds.len())).collect::<Vec<_>>()
    );
    for (k, point) in report.search.iter().enumerate() {
        let e = report.experiments.iter().find(|e| e.point.as_deref() == Some(&point.point)).unwrap();
        assert_eq!(point.settings, vec![if k == 0 { "train.hidden=16" } else { "train.hidden=32" }]);
        assert_eq!(e.paper_lazy, None, "this [paper] table says nothing of lazy pursuers");
        // The distance of each seed from its own numbers, by the documented formula.
        for s in 0..2 {
            let v = |q: Quantity| e.quantities[&q].values[s];
            let expected = (v(Quantity::Success) - 0.999).abs() / 0.01
                + (v(Quantity::Boundary) - 675.0 / 999.0).abs() / 0.05
                + (v(Quantity::Corner) - 100.0 / 999.0).abs() / 0.05
                + e.quantities.get(&Quantity::K).map_or(0.0, |k| (k.values[s] - 4.0).abs());
            assert!((point.distance.values[s] - expected).abs() < 1e-9, "{} seed {s}", point.point);
        }
    }
    // The probability of improvement over the first point: the share of (first, this) seed
    // pairs where this point is nearer, ties half.
    let (first, second) = (&report.search[0].distance.values, &report.search[1].distance.values);
    let wins: f64 = first
        .iter()
        .flat_map(|a| {
            second.iter().map(move |b| {
                if a > b {
                    1.0
                } else if a == b {
                    0.5
                } else {
                    0.0
                }
            })
        })
        .sum();
    assert_eq!(report.search[0].nearer_than_first, None);
    let got = report.search[1].nearer_than_first.expect("the second point is compared");
    assert!((got - wins / (first.len() * second.len()) as f64).abs() < 1e-12, "{got}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## Search: distance to the paper's outcomes")
            && md.contains("train.hidden=32")
            && md.contains("P(nearer than point-0)"),
        "{md}"
    );
    assert!(out.join("figures/search.svg").is_file());
}

#[test]
fn a_folder_without_finished_jobs_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    refused(&pursuit(&["report", p(dir.path())]), &["jobs"]);
    std::fs::create_dir_all(dir.path().join("jobs/e1/seed-1")).unwrap();
    refused(&pursuit(&["report", p(dir.path()), "--out", p(&dir.path().join("r"))]), &["no finished job"]);
    assert!(!dir.path().join("r").exists(), "nothing written");
}
