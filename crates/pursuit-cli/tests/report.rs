//! `pursuit report` on a sweep folder: a sweep run as the Ray runner runs it (the sweep
//! model's command lines, the sweep file recorded), every number read from the jobs' own
//! outputs and kept with its seed, the statistics over seeds, the paper's values beside them,
//! and the files a script reads.

mod common;

use common::{ok, p, pursuit, refused, root};
use pursuit::sweep::{Job, RECORDED, Sweep};
use pursuit::uncertainty::{Aggregate, Bootstrap, Scores};
use pursuit_cli::commands::report::{ExperimentOverSeeds, Quantity, SweepReport, paper_distance};
use pursuit_env::{Game, GameRecord, Move, Policy, Side, State};
use std::path::Path;

/// The configs folder of a sweep test: `e1-tiny`, the tiny game with a `[paper]` table.
fn configs(dir: &Path) {
    let configs = dir.join("configs");
    std::fs::create_dir_all(&configs).unwrap();
    let tiny = std::fs::read_to_string(root().join("configs/tiny.toml"))
        .unwrap()
        .replace("suite = false", "suite = true");
    let e1 = tiny.replace("name = \"tiny\"", "name = \"e1-tiny\"")
        + "\n[paper]\nexperiment = \"E1\"\nsuccess = 0.999\nk = 4\ncaptures = { boundary = 675, corner = 100, interior = 224 }\n";
    std::fs::write(configs.join("e1-tiny.toml"), e1).unwrap();
}

/// Runs the sweep of `text` (a sweep file in `dir`) into `dir/out` as `python -m pursuit.sweep
/// run` does: the file recorded as `sweep.toml`, then every job's command line of the sweep
/// model, run with the binary. Returns the jobs.
fn run_sweep(dir: &Path, text: &str) -> Vec<Job> {
    configs(dir);
    let file = dir.join("sweep.toml");
    std::fs::write(&file, text).unwrap();
    let sweep = Sweep::read(&file).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join(RECORDED), text).unwrap();
    let configs = sweep.configs_in(dir);
    sweep.check(&configs).unwrap();
    let jobs = sweep.jobs(&configs, &out, env!("CARGO_BIN_EXE_pursuit"));
    for job in &jobs {
        let args: Vec<&str> = job.argv[1..].iter().map(String::as_str).collect();
        ok(&pursuit(&args));
        assert!(job.finished(), "{}", job.id);
    }
    jobs
}

const SEEDS: &str = "name = \"tiny\"\nconfigs = \"configs\"\nexperiments = [\"e1-tiny\"]\nseeds = [1, 2, 3]\nargs = [\"--episodes\", \"600\", \"--games\", \"40\"]\n";

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Pursuers or an evader that never move.
#[derive(Clone)]
struct Still(Side);

impl Policy for Still {
    fn name(&self) -> String {
        "still".into()
    }
    fn side(&self) -> Side {
        self.0
    }
    fn act(&mut self, _: &Game, _: &State, _: &mut dyn rand::RngCore, moves: &mut [Move]) {
        moves.fill(Move::Stay);
    }
    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
}

/// Replaces the test games of `job` by games from the same starts in which nobody moves (so
/// nothing is captured: a start has no pursuer within the capture radius), and analyses them
/// again, as a job whose pursuers never caught the evader would have.
fn without_captures(job: &Job) {
    let test = job.experiment_dir().join("test");
    let set = pursuit_env::records::read_folder(&test).unwrap();
    let game = set.game.clone().validate().unwrap();
    let games: Vec<GameRecord> = set
        .games
        .iter()
        .map(|g| {
            let state = game.state_at(g.positions_at(0).to_vec()).unwrap();
            pursuit_env::play_from(&game, state, &mut Still(Side::Pursuers), &mut Still(Side::Evader), g.seed)
        })
        .collect();
    assert!(games.iter().all(|g| !g.outcome.captured));
    let still = pursuit_env::RecordSet { games, ..set };
    let options = pursuit_env::records::WriteOptions {
        overwrite: true,
        command: "eval".into(),
        ..pursuit_env::records::WriteOptions::default()
    };
    pursuit_env::records::write_folder(&test, &still, options).unwrap();
    ok(&pursuit(&["analyze", p(&test), "--out", p(&test.join("analysis"))]));
}

/// Every quantity of every seed of `e` against the job's own files.
fn check_against_the_jobs_files(e: &ExperimentOverSeeds, jobs: &[Job], no_captures: u64) {
    for job in jobs {
        let d = job.experiment_dir();
        let s = job.seed;
        let test = json(&d.join("test/summary.json"));
        assert_eq!(e.value(Quantity::Success, s), test["success_rate"].as_f64(), "seed {s}");
        let greedy = json(&d.join("test-greedy/summary.json"));
        assert_eq!(e.value(Quantity::SuccessGreedy, s), greedy["success_rate"].as_f64(), "seed {s}");
        let exploit = json(&d.join("exploit/exploit.json"));
        assert_eq!(e.value(Quantity::SuccessBestResponse, s), exploit["pursuers"]["success_rate"].as_f64());
        let loc = &test["capture_locations"];
        let (corner, boundary, interior) = (
            loc["corner"].as_f64().unwrap(),
            loc["boundary"].as_f64().unwrap(),
            loc["interior"].as_f64().unwrap(),
        );
        let caught = corner + boundary + interior;
        let analysis = json(&d.join("test/analysis/analysis.json"));
        let k = analysis["k"].as_f64();
        assert_eq!(e.value(Quantity::K, s), k, "seed {s}");
        let lazy = analysis["lazy_games"].as_f64().unwrap() / analysis["games"].as_f64().unwrap();
        assert_eq!(e.value(Quantity::Lazy, s), Some(lazy), "seed {s}");
        if s == no_captures {
            assert_eq!(caught, 0.0);
            for q in [
                Quantity::CaptureSteps,
                Quantity::RatioToOptimum,
                Quantity::Corner,
                Quantity::Boundary,
                Quantity::Interior,
                Quantity::NearCorner,
                Quantity::NearBoundary,
                Quantity::NearInterior,
            ] {
                assert_eq!(e.value(q, s), None, "seed {s} has no {q:?}");
            }
        } else {
            assert!(caught > 0.0, "seed {s} captures");
            assert_eq!(e.value(Quantity::Corner, s), Some(corner / caught), "seed {s}");
            assert_eq!(e.value(Quantity::Boundary, s), Some(boundary / caught), "seed {s}");
            assert_eq!(e.value(Quantity::Interior, s), Some(interior / caught), "seed {s}");
            assert_eq!(e.value(Quantity::CaptureSteps, s), test["mean_capture_steps"].as_f64(), "seed {s}");
            // Capture time / V+ over the captured test games, V+ of each start from exploit.json.
            let set = pursuit_env::records::read_folder(&d.join("test")).unwrap();
            let starts = exploit["pursuers"]["starts"].as_array().unwrap();
            let ratios: Vec<f64> = set
                .games
                .iter()
                .enumerate()
                .filter(|(_, g)| g.outcome.captured)
                .filter_map(|(i, g)| {
                    let v = starts[i]["v_upper"].as_f64().filter(|&v| v > 0.0)?;
                    assert_eq!(starts[i]["game"].as_u64(), Some(i as u64));
                    Some(f64::from(g.outcome.steps) / v)
                })
                .collect();
            let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
            assert_eq!(e.value(Quantity::RatioToOptimum, s), Some(mean), "seed {s}");
            let near: f64 = [Quantity::NearCorner, Quantity::NearBoundary, Quantity::NearInterior]
                .iter()
                .map(|&q| e.value(q, s).unwrap())
                .sum();
            assert!((near - 1.0).abs() < 1e-9, "seed {s}: {near}");
        }
        let episodes = json(&d.join("run/summary.json"))["episodes"].as_u64().unwrap();
        assert_eq!(e.episodes.get(&s), Some(&episodes));
    }
}

/// The per-seed dots a figure of the report drew.
fn dots(svg: &Path) -> usize {
    let text = std::fs::read_to_string(svg).unwrap();
    pursuit_plot::inspect::elements(&text, "circle", "r", "3").len()
}

#[test]
fn a_sweep_with_a_seed_without_captures_keeps_every_value_with_its_seed() {
    let dir = tempfile::tempdir().unwrap();
    let jobs = run_sweep(dir.path(), SEEDS);
    // Seed 2's pursuers never catch the evader: it has no capture shares and no capture
    // times, and seed 3's values must not move into its place.
    without_captures(&jobs[1]);
    let configs = dir.path().join("configs");
    let out = dir.path().join("out");
    // A folder that is no job of the sweep (a copy of seed 3 as seed-03) is left out, named.
    copy(&jobs[2].out, &out.join("jobs/e1-tiny/seed-03"));
    std::fs::create_dir_all(out.join("jobs/e1-tiny/seed-9")).unwrap();
    let run = pursuit(&["report", p(&out), "--configs", p(&configs), "--reps", "4000"]);
    let said = ok(&run);
    assert!(said.contains("3 jobs of 1 experiment ->"), "{said}");
    assert!(String::from_utf8_lossy(&run.stderr).contains("seed-03 is not a job of the sweep"));
    let report_dir = out.join("report");
    let report: SweepReport =
        serde_json::from_str(&std::fs::read_to_string(report_dir.join("seeds.json")).unwrap()).unwrap();
    assert_eq!(report.strangers.len(), 2, "{:?}", report.strangers);
    let e = &report.experiments[0];
    assert_eq!((e.experiment.as_str(), e.seeds.as_slice()), ("e1-tiny", &[1, 2, 3][..]));
    check_against_the_jobs_files(e, &jobs, 2);
    assert_eq!(e.quantities[&Quantity::Corner].seeds, vec![1, 3], "the shares of the seeds that have them");
    // The estimates are the library's, over each quantity's own seeds.
    let b = Bootstrap { reps: 4000, ..Bootstrap::default() };
    for (q, x) in &e.quantities {
        assert_eq!(x.mean, b.interval(&Scores::of_runs(&x.values).unwrap(), Aggregate::Mean), "{q:?}");
    }
    // The paper's values come from the [paper] table: 675 / 100 / 224 of 999 captures.
    assert_eq!(e.paper[&Quantity::Success], 0.999);
    assert_eq!(e.paper[&Quantity::Corner], 100.0 / 999.0);
    // Seed 2 misses its capture shares: the distance counts their largest miss, so it cannot
    // come out nearer the paper than it is.
    let worst_share = |p: f64| p.max(1.0 - p) / 0.05;
    let d2 = paper_distance(e, 2).unwrap();
    let success = (e.value(Quantity::Success, 2).unwrap() - 0.999).abs() / 0.01;
    let k = e.value(Quantity::K, 2).map_or((4.0f64 - 1.0).max(e.k_max as f64 - 4.0), |k| (k - 4.0).abs());
    let expected = success + worst_share(675.0 / 999.0) + worst_share(100.0 / 999.0) + k;
    assert!((d2 - expected).abs() < 1e-9, "{d2} vs {expected}");
    // report.md gives every value with its seed.
    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    let x = &e.quantities[&Quantity::Success];
    assert!(
        md.contains(&format!(
            "| success vs the co-trained evader | 0.999 | {} over 3 seeds |",
            x.mean.show(3)
        )),
        "{md}"
    );
    let corner = &e.quantities[&Quantity::Corner];
    assert!(
        md.contains(&format!("1: {:.3}, 3: {:.3}", corner.values[0], corner.values[1])),
        "the shares shown with their seeds: {md}"
    );
    assert!(md.contains("seed-03"), "the stranger is named in the report");
    // marl-eval's layout: each seed's own metrics.
    let marl = json(&report_dir.join("marl-eval.json"));
    for job in &jobs {
        let run = &marl["pursuit"]["e1-tiny"]["maddpg"][format!("seed_{}", job.seed)];
        let success = json(&job.experiment_dir().join("test/summary.json"))["success_rate"].as_f64().unwrap();
        assert_eq!(run["absolute_metrics"]["success"][0].as_f64().unwrap(), success);
        assert_eq!(run["absolute_metrics"].get("corner").is_none(), job.seed == 2);
        assert!(run["step_0"]["step_count"].as_u64().unwrap() >= 600, "the episodes trained");
    }
    // The figures draw a dot for each seed that has the quantity.
    let figs = report_dir.join("figures");
    assert_eq!(dots(&figs.join("success.svg")), 9, "three seeds of three success rates");
    assert_eq!(dots(&figs.join("captures-on-cells.svg")), 6, "two seeds of three shares");
    assert_eq!(dots(&figs.join("captures-near-edge.svg")), 6);
    assert!(std::fs::read_to_string(report_dir.join("report.html")).unwrap().contains("<img"));
    // The report is not replaced without --overwrite, and is with it.
    refused(&pursuit(&["report", p(&out), "--configs", p(&configs)]), &["already exists"]);
    ok(&pursuit(&["report", p(&out), "--configs", p(&configs), "--reps", "100", "--overwrite"]));
    // A job folder whose run is another seed's (three copies of one run as seeds 1, 2 and 3)
    // is refused, naming the job.
    let fake = dir.path().join("fake");
    copy(&out, &fake);
    let _ = std::fs::remove_dir_all(fake.join("report"));
    let seed1 = fake.join("jobs/e1-tiny/seed-1");
    std::fs::remove_dir_all(&seed1).unwrap();
    copy(&jobs[2].out, &seed1);
    refused(
        &pursuit(&["report", p(&fake), "--configs", p(&configs), "--reps", "100"]),
        &["job e1-tiny/seed-1", "trained with seed 3, not the job's seed 1"],
    );
    // exploit.json emptied or deleted in a job: refused, not one seed fewer.
    let exploit = fake.join("jobs/e1-tiny/seed-3/e1-tiny/exploit/exploit.json");
    std::fs::remove_dir_all(&seed1).unwrap();
    copy(&jobs[0].out, &seed1);
    std::fs::write(&exploit, "{}").unwrap();
    refused(
        &pursuit(&["report", p(&fake), "--configs", p(&configs), "--reps", "100"]),
        &["no result of the pursuers"],
    );
    std::fs::remove_file(&exploit).unwrap();
    refused(
        &pursuit(&["report", p(&fake), "--configs", p(&configs), "--reps", "100"]),
        &["exploit.json is missing"],
    );
}

/// Copies the folder `from` to `to`, the hidden lock files left out.
fn copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if entry.file_name().to_string_lossy().ends_with("pursuit-lock") {
            continue;
        }
        if entry.file_type().unwrap().is_dir() {
            copy(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}

#[test]
fn a_search_scores_every_point_by_its_distance_to_the_paper() {
    let dir = tempfile::tempdir().unwrap();
    let text = "name = \"search\"\nconfigs = \"configs\"\nexperiments = [\"e1-tiny\"]\nseeds = [1, 2]\nargs = [\"--episodes\", \"600\", \"--games\", \"40\"]\nobjective = \"paper-distance\"\n[[points]]\n\"train.hidden\" = 16\n[[points]]\n\"train.hidden\" = 32\n";
    run_sweep(dir.path(), text);
    let (configs, out) = (dir.path().join("configs"), dir.path().join("out"));
    let said = ok(&pursuit(&["report", p(&out), "--configs", p(&configs), "--reps", "1000"]));
    assert!(said.contains("4 jobs of 1 experiment at 2 points"), "{said}");
    let report_dir = out.join("report");
    let report: SweepReport =
        serde_json::from_str(&std::fs::read_to_string(report_dir.join("seeds.json")).unwrap()).unwrap();
    assert_eq!(report.search.len(), 2);
    for (k, point) in report.search.iter().enumerate() {
        let e = report.experiments.iter().find(|e| e.point.as_deref() == Some(&point.point)).unwrap();
        assert_eq!(point.settings, vec![if k == 0 { "train.hidden=16" } else { "train.hidden=32" }]);
        assert_eq!(e.paper_lazy, None, "this [paper] table says nothing of lazy pursuers");
        // The distance of each seed from its own numbers, by the documented formula.
        let distance = point.distance.as_ref().unwrap();
        assert_eq!(distance.seeds, vec![1, 2]);
        for (i, &s) in distance.seeds.iter().enumerate() {
            let v = |q: Quantity| e.value(q, s).unwrap();
            let expected = (v(Quantity::Success) - 0.999).abs() / 0.01
                + (v(Quantity::Boundary) - 675.0 / 999.0).abs() / 0.05
                + (v(Quantity::Corner) - 100.0 / 999.0).abs() / 0.05
                + e.value(Quantity::K, s)
                    .map_or((4.0f64 - 1.0).max(e.k_max as f64 - 4.0), |k| (k - 4.0).abs());
            assert!((distance.values[i] - expected).abs() < 1e-9, "{} seed {s}", point.point);
        }
    }
    // The probability of improvement over the first point: the share of (first, this) seed
    // pairs where this point is nearer, ties half.
    let (first, second) = (
        &report.search[0].distance.as_ref().unwrap().values,
        &report.search[1].distance.as_ref().unwrap().values,
    );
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
    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    assert!(
        md.contains("## Search: distance to the paper's outcomes")
            && md.contains("train.hidden=32")
            && md.contains("P(nearer than point-0)"),
        "{md}"
    );
    assert!(report_dir.join("figures/search.svg").is_file());
    // Without [paper] values there is no distance to be near: none, not a perfect 0.
    let bare = std::fs::read_to_string(configs.join("e1-tiny.toml")).unwrap();
    let bare = &bare[..bare.find("[paper]").unwrap()];
    let plain = dir.path().join("plain");
    std::fs::create_dir_all(&plain).unwrap();
    std::fs::write(plain.join("e1-tiny.toml"), bare).unwrap();
    ok(&pursuit(&[
        "report",
        p(&out),
        "--configs",
        p(&plain),
        "--reps",
        "100",
        "--out",
        p(&dir.path().join("r2")),
    ]));
    let report: SweepReport =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r2/seeds.json")).unwrap()).unwrap();
    for point in &report.search {
        assert!(
            point.distance.is_none() && point.no_distance.as_deref().unwrap().contains("no paper values"),
            "{point:?}"
        );
    }
}

#[test]
fn a_folder_without_finished_jobs_or_a_sweep_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    refused(&pursuit(&["report", p(dir.path())]), &["sweep.toml", "not a sweep folder"]);
    std::fs::write(dir.path().join(RECORDED), SEEDS).unwrap();
    std::fs::create_dir_all(dir.path().join("jobs/e1-tiny/seed-1")).unwrap();
    refused(
        &pursuit(&["report", p(dir.path()), "--out", p(&dir.path().join("r"))]),
        &["no finished job of the 3 jobs"],
    );
    assert!(!dir.path().join("r").exists(), "nothing written");
    for reps in ["0", "18446744073709551615", "10000000000"] {
        refused(
            &pursuit(&["report", p(dir.path()), "--reps", reps, "--out", p(&dir.path().join("r"))]),
            &["--reps must be 1 to 10000000"],
        );
    }
}

/// A sweep of a 3-D experiment (the tiny game lifted to a 4 x 4 x 3 box): each seed's capture
/// shares are the cube's four classes, read from its own summary, with no 2-D boundary share;
/// the figure of where captures happen shows the face and edge shares beside the square's.
#[test]
fn a_sweep_of_a_3d_experiment_measures_its_four_capture_classes() {
    let dir = tempfile::tempdir().unwrap();
    let cube = std::fs::read_to_string(root().join("configs/tiny.toml"))
        .unwrap()
        .replace("suite = false", "suite = true")
        .replace("name = \"tiny\"", "name = \"cube-tiny\"")
        .replace("width = 5", "width = 4")
        .replace("height = 4", "height = 4\ndepth = 3")
        .replace("{ x = 4, y = 0,", "{ x = 3, y = 0, z = 2,");
    std::fs::create_dir_all(dir.path().join("configs")).unwrap();
    std::fs::write(dir.path().join("configs/cube-tiny.toml"), cube).unwrap();
    let text = "name = \"cube\"\nconfigs = \"configs\"\nexperiments = [\"e1-tiny\", \"cube-tiny\"]\nseeds = [1, 2]\nargs = [\"--episodes\", \"300\", \"--games\", \"40\"]\n";
    let jobs = run_sweep(dir.path(), text);
    let out = dir.path().join("out");
    ok(&pursuit(&["report", p(&out), "--configs", p(&dir.path().join("configs")), "--reps", "200"]));
    let report: SweepReport =
        serde_json::from_str(&std::fs::read_to_string(out.join("report/seeds.json")).unwrap()).unwrap();
    let e = report.experiments.iter().find(|e| e.experiment == "cube-tiny").expect("the cube");
    let mut checked = 0;
    for job in jobs.iter().filter(|j| j.experiment == "cube-tiny") {
        let l = &json(&job.experiment_dir().join("test/summary.json"))["capture_locations"];
        let n = |k: &str| l[k].as_f64().unwrap();
        let caught = n("corner") + n("edge") + n("face") + n("interior");
        if caught == 0.0 {
            continue;
        }
        for (q, k) in [
            (Quantity::Corner, "corner"),
            (Quantity::Edge, "edge"),
            (Quantity::Face, "face"),
            (Quantity::Interior, "interior"),
        ] {
            assert_eq!(e.value(q, job.seed), Some(n(k) / caught), "seed {}: {k}", job.seed);
        }
        checked += 1;
    }
    assert!(checked > 0, "a seed with captures");
    assert!(!e.quantities.contains_key(&Quantity::Boundary), "no 2-D boundary share in 3-D");
    let square = report.experiments.iter().find(|e| e.experiment == "e1-tiny").unwrap();
    assert!(
        square.quantities.contains_key(&Quantity::Boundary)
            && !square.quantities.contains_key(&Quantity::Face)
    );
    let md = std::fs::read_to_string(out.join("report/report.md")).unwrap();
    assert!(md.contains("captures on a face cell (3-D)"), "the cube's table");
    let svg = std::fs::read_to_string(out.join("report/figures/captures-on-cells.svg")).unwrap();
    assert!(svg.contains(Quantity::Face.label()) && svg.contains(Quantity::Boundary.label()));
}
