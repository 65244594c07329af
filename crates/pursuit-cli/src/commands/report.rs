//! `pursuit report SWEEP_DIR`: the headline of a sweep over seeds (`python -m pursuit.sweep`),
//! every number as "mean [95% CI] over N seeds" beside the paper's, with figures with error
//! bars, the values in `seeds.json` and in marl-eval's JSON format.
//!
//! A sweep folder holds the sweep it ran (`sweep.toml`) and its jobs
//! (`jobs/EXPERIMENT/seed-S/` or `jobs/EXPERIMENT/point-K/seed-S/`), each a `pursuit reproduce`
//! folder of one experiment; the layout, "finished" and what a job measured are the sweep
//! model's ([`pursuit::sweep`]), the statistics `pursuit::uncertainty`'s. Every value travels
//! with its seed: a seed that lacks a quantity (no captures, no clustering) is missing from
//! that quantity only, never shifting another seed's value into its place.

use crate::doc::{Block, Doc};
use anyhow::{Context, bail};
use pursuit::scenario::{Scenario, Uses};
pub use pursuit::sweep::Quantity;
use pursuit::sweep::{Measured, SweepFolder, measure};
use pursuit::uncertainty::{Bootstrap, OverSeeds, Scores, probability_of_improvement};
use pursuit_io::output::Kind;
use pursuit_plot::bars::{Bar, IntervalBars};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A folder of `pursuit report`: a sweep's headline over seeds.
pub const REPORT: Kind = Kind::whole("sweep report");

/// Arguments of `pursuit report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A sweep folder (`python -m pursuit.sweep run FILE --out DIR`).
    dir: PathBuf,
    /// The folder of scenario files whose `[paper]` tables give the paper's values.
    #[arg(long, default_value = "configs")]
    configs: PathBuf,
    /// Output folder (default: DIR/report; must not exist, unless `--overwrite`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace an existing output folder (one that pursuit wrote).
    #[arg(long)]
    overwrite: bool,
    /// Bootstrap replicates of every interval.
    #[arg(long, default_value_t = 50_000)]
    reps: usize,
}

/// One experiment (at one point of the sweep) over its seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ExperimentOverSeeds {
    /// The experiment.
    pub experiment: String,
    /// The sweep's point (`point-K`), if the sweep varied settings.
    pub point: Option<String>,
    /// The seeds of its finished jobs, in order.
    pub seeds: Vec<u64>,
    /// Every quantity measured, each value with its seed (a seed without captures has no
    /// capture shares), with its estimates.
    pub quantities: BTreeMap<Quantity, OverSeeds>,
    /// The paper's values, where it gives them.
    pub paper: BTreeMap<Quantity, f64>,
    /// Training episodes of each seed's run.
    pub episodes: BTreeMap<u64, u64>,
    /// The settings of the sweep's point (its `--set` overrides other than the seed).
    pub settings: Vec<String>,
    /// What the paper finds about lazy pursuers: present (`Some(true)`), gone (`Some(false)`).
    pub paper_lazy: Option<bool>,
    /// The analysis's largest K (`analysis.k_max`), for a seed without a clustering.
    pub k_max: usize,
}

impl ExperimentOverSeeds {
    /// The value of quantity `q` on seed `seed`, if that seed has it.
    pub fn value(&self, q: Quantity, seed: u64) -> Option<f64> {
        let x = self.quantities.get(&q)?;
        x.seeds.iter().position(|&s| s == seed).map(|i| x.values[i])
    }
}

/// `seeds.json`: the whole report's numbers.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepReport {
    /// How the intervals were computed.
    pub bootstrap: Bootstrap,
    /// One entry per experiment and point.
    pub experiments: Vec<ExperimentOverSeeds>,
    /// The search's objective at each point of the sweep (when it varied settings).
    pub search: Vec<PointScore>,
    /// Job folders not finished (left out).
    pub unfinished: Vec<PathBuf>,
    /// Folders under `jobs/` that are no job of the sweep (left out).
    pub strangers: Vec<PathBuf>,
}

/// The search objective at one point of a sweep: the paper distance of each seed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PointScore {
    /// The point (`point-K`).
    pub point: String,
    /// Its settings.
    pub settings: Vec<String>,
    /// The distance over the seeds every experiment of the point has (lower is nearer the
    /// paper); `None` when an experiment has no paper values to be near.
    pub distance: Option<OverSeeds>,
    /// Why there is no distance, if there is none.
    pub no_distance: Option<String>,
    /// The probability that this point is nearer the paper than the first point (`point-0`,
    /// the defaults in our sweep files) on a seed drawn from each: rliable's probability of
    /// improvement, `P(first's distance > this one's)`, ties counting half. `None` for the first.
    pub nearer_than_first: Option<f64>,
}

/// The paper distance of seed `seed` of one experiment: how far its outcomes are from what
/// the paper reports, each term scaled by what counts as a clear miss. Success: |ours - paper|
/// / 0.01; boundary and corner shares of captures (on a cell): |ours - paper| / 0.05 each; K:
/// |ours - paper|; lazy pursuers: 1 if the paper finds them and this seed has none, and the
/// lazy rate / 0.01 if the paper finds they disappear. The objective of a search is the sum
/// over its experiments (declared in `sweeps/self-play-search.toml` before it ran).
///
/// A seed that misses a term's measurement (no capture, so no capture shares; no clustering,
/// so no K) counts that term's largest possible miss, never none: a failed seed cannot come
/// out nearer the paper. `None` when the paper gives none of the terms.
pub fn paper_distance(e: &ExperimentOverSeeds, seed: u64) -> Option<f64> {
    let mut d = 0.0;
    let mut any = false;
    let mut term = |q: Quantity, scale: f64, worst: &dyn Fn(f64) -> f64| {
        if let Some(&p) = e.paper.get(&q) {
            any = true;
            d += match e.value(q, seed) {
                Some(o) => (o - p).abs() / scale,
                None => worst(p) / scale,
            };
        }
    };
    let share_worst = |p: f64| p.max(1.0 - p);
    term(Quantity::Success, 0.01, &share_worst);
    term(Quantity::Boundary, 0.05, &share_worst);
    term(Quantity::Corner, 0.05, &share_worst);
    let k_max = e.k_max as f64;
    term(Quantity::K, 1.0, &|p| (p - 1.0).max(k_max - p));
    if let Some(lazy) = e.paper_lazy {
        any = true;
        let rate = e.value(Quantity::Lazy, seed).unwrap_or(if lazy { 0.0 } else { 1.0 });
        d += if lazy { if rate == 0.0 { 1.0 } else { 0.0 } } else { rate / 0.01 };
    }
    any.then_some(d)
}

/// The search objective at every point: per seed, the sum of the paper distances of the
/// point's experiments (matched by name, each seed's values by seed), over the seeds every
/// experiment of the point has finished.
fn search(experiments: &[ExperimentOverSeeds], bootstrap: &Bootstrap) -> anyhow::Result<Vec<PointScore>> {
    let mut points: BTreeMap<(usize, String), Vec<&ExperimentOverSeeds>> = BTreeMap::new();
    for e in experiments {
        if let Some(p) = &e.point {
            let k = p.strip_prefix("point-").and_then(|k| k.parse().ok()).unwrap_or(usize::MAX);
            points.entry((k, p.clone())).or_default().push(e);
        }
    }
    let mut out = Vec::new();
    for ((_, point), exps) in points {
        let mut seeds: Vec<u64> = exps[0].seeds.clone();
        seeds.retain(|s| exps.iter().all(|e| e.seeds.contains(s)));
        let settings = exps[0].settings.clone();
        let without = exps.iter().find(|e| seeds.first().is_some_and(|&s| paper_distance(e, s).is_none()));
        let no_distance = match (without, seeds.is_empty()) {
            (Some(e), _) => Some(format!("{} has no paper values to be near", e.experiment)),
            (None, true) => Some("no seed finished in every experiment of the point".to_owned()),
            (None, false) => None,
        };
        if no_distance.is_some() {
            out.push(PointScore { point, settings, distance: None, no_distance, nearer_than_first: None });
            continue;
        }
        let by_seed: BTreeMap<u64, f64> = seeds
            .iter()
            .map(|&s| (s, exps.iter().map(|e| paper_distance(e, s).expect("checked above")).sum()))
            .collect();
        out.push(PointScore {
            point,
            settings,
            distance: Some(OverSeeds::of(&by_seed, bootstrap)?),
            no_distance: None,
            nearer_than_first: None,
        });
    }
    if let Some((first, rest)) = out.split_first_mut()
        && let Some(first) = &first.distance
    {
        let first = Scores::of_runs(&first.values)?;
        for p in rest {
            if let Some(d) = &p.distance {
                let this = Scores::of_runs(&d.values)?;
                p.nearer_than_first = Some(probability_of_improvement(&first, &this)?);
            }
        }
    }
    Ok(out)
}

fn estimate(x: &OverSeeds, digits: usize) -> String {
    format!("{} over {} seeds", x.mean.show(digits), x.values.len())
}

fn digits(q: Quantity) -> usize {
    match q {
        Quantity::CaptureSteps | Quantity::RatioToOptimum | Quantity::K => 2,
        _ => 3,
    }
}

/// The paper's value of a quantity, from the experiment's `[paper]` table.
fn paper_value(scenario: Option<&Scenario>, q: Quantity) -> Option<f64> {
    let paper = scenario?.paper.as_ref()?;
    let caps = paper.captures;
    let total = caps.map(|c| c.boundary + c.corner + c.interior);
    let share = |n: usize, t: usize| if t == 0 { 0.0 } else { n as f64 / t as f64 };
    match q {
        Quantity::Success => paper.success,
        Quantity::K => paper.k.map(|k| k as f64),
        Quantity::Corner | Quantity::NearCorner => Some(share(caps?.corner, total?)),
        Quantity::Boundary | Quantity::NearBoundary => Some(share(caps?.boundary, total?)),
        Quantity::Interior | Quantity::NearInterior => Some(share(caps?.interior, total?)),
        _ => None,
    }
}

/// Runs `pursuit report`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let bootstrap = Bootstrap { reps: args.reps, ..Bootstrap::default() };
    bootstrap.check().map_err(|e| anyhow::anyhow!("--{e}"))?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("report"));
    let claim = super::claim(
        &out,
        &REPORT,
        "report",
        args.overwrite,
        &[args.dir.join("jobs"), args.configs.clone()],
    )?;
    let folder = SweepFolder::read(&args.dir)?;
    if folder.finished.is_empty() {
        bail!(
            "{}: no finished job of the {} jobs of sweep {:?} (jobs/EXPERIMENT/.../seed-S/report.md); run the sweep first",
            args.dir.display(),
            folder.sweep.job_count(),
            folder.sweep.name
        );
    }
    let mut groups: BTreeMap<(usize, Option<usize>), Vec<Measured>> = BTreeMap::new();
    for job in &folder.finished {
        let m = measure(job).with_context(|| format!("job {}", job.id))?;
        let e =
            folder.sweep.experiments.iter().position(|x| *x == job.experiment).expect("a job of the sweep");
        groups.entry((e, job.point)).or_default().push(m);
    }
    let mut experiments = Vec::new();
    for ((e, point), rows) in &groups {
        let experiment = &folder.sweep.experiments[*e];
        let settings = folder.sweep.points[point.unwrap_or(0)].sets();
        let file = args.configs.join(format!("{experiment}.toml"));
        let scenario =
            file.is_file().then(|| Scenario::read(Some(&file), &[], Uses::game("report"))).transpose()?;
        let mut quantities = BTreeMap::new();
        let mut paper = BTreeMap::new();
        for q in Quantity::ALL {
            let by_seed: BTreeMap<u64, f64> =
                rows.iter().filter_map(|m| Some((m.seed, *m.quantities.get(&q)?))).collect();
            if !by_seed.is_empty() {
                quantities.insert(q, OverSeeds::of(&by_seed, &bootstrap)?);
            }
            if let Some(p) = paper_value(scenario.as_ref(), q) {
                paper.insert(q, p);
            }
        }
        let paper_lazy = scenario
            .as_ref()
            .and_then(|s| s.paper.as_ref()?.lazy.as_deref())
            .map(|l| !l.contains("disappear"));
        experiments.push(ExperimentOverSeeds {
            settings,
            paper_lazy,
            experiment: experiment.clone(),
            point: point.map(|k| format!("point-{k}")),
            seeds: rows.iter().map(|m| m.seed).collect(),
            quantities,
            paper,
            episodes: rows.iter().map(|m| (m.seed, m.episodes)).collect(),
            k_max: rows[0].k_max,
        });
    }
    let search = search(&experiments, &bootstrap)?;
    let report = SweepReport {
        bootstrap,
        experiments,
        search,
        unfinished: folder.unfinished.iter().map(|j| j.out.clone()).collect(),
        strangers: folder.strangers.clone(),
    };
    let shown = out.clone();
    claim.write(|tmp| write(tmp, &report)).with_context(|| format!("writing {}", shown.display()))?;
    let names: std::collections::BTreeSet<&str> =
        report.experiments.iter().map(|e| e.experiment.as_str()).collect();
    let points: std::collections::BTreeSet<&str> =
        report.experiments.iter().filter_map(|e| e.point.as_deref()).collect();
    let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let at = if points.is_empty() {
        String::new()
    } else {
        format!(" at {}", plural(points.len(), "point", "points"))
    };
    crate::say(format!(
        "{} of {}{at} -> {}",
        plural(folder.finished.len(), "job", "jobs"),
        plural(names.len(), "experiment", "experiments"),
        out.join("report.md").display()
    ))?;
    for p in &report.strangers {
        eprintln!("warning: {} is not a job of the sweep (left out)", p.display());
    }
    Ok(())
}

fn title(e: &ExperimentOverSeeds) -> String {
    match &e.point {
        Some(p) => format!("{} ({p})", e.experiment),
        None => e.experiment.clone(),
    }
}

/// Writes `seeds.json`, `marl-eval.json`, the figures and `report.md`/`report.html` into `dir`.
fn write(dir: &Path, report: &SweepReport) -> anyhow::Result<()> {
    let write_text = |name: &str, text: String| -> anyhow::Result<()> {
        std::fs::write(dir.join(name), text).with_context(|| format!("writing {name}"))
    };
    write_text("seeds.json", serde_json::to_string_pretty(report)? + "\n")?;
    write_text("marl-eval.json", serde_json::to_string_pretty(&marl_eval(report))? + "\n")?;
    let figs = dir.join("figures");
    std::fs::create_dir_all(&figs).context("creating figures/")?;
    let categories: Vec<String> = report.experiments.iter().map(title).collect();
    let chart = |name: &str, caption: &str, y: &str, qs: &[Quantity]| -> anyhow::Result<PathBuf> {
        let series: Vec<String> = qs.iter().map(|q| q.label().to_owned()).collect();
        let bars: Vec<Vec<Option<Bar>>> = report
            .experiments
            .iter()
            .map(|e| {
                qs.iter()
                    .map(|q| {
                        e.quantities.get(q).map(|x| Bar {
                            point: x.mean.point,
                            low: x.mean.low,
                            high: x.mean.high,
                            seeds: x.values.clone(),
                            paper: e.paper.get(q).copied(),
                        })
                    })
                    .collect()
            })
            .collect();
        let fig = IntervalBars {
            title: caption,
            y_label: y,
            categories: &categories,
            series: &series,
            bars: &bars,
        };
        let png = figs.join(format!("{name}.png"));
        fig.save(&png, &figs.join(format!("{name}.svg")))?;
        Ok(png)
    };
    let success = chart(
        "success",
        "success over seeds (mean, 95% CI, each seed; black: the paper)",
        "success rate",
        &[Quantity::Success, Quantity::SuccessGreedy, Quantity::SuccessBestResponse],
    )?;
    // 3-D experiments' face and edge shares beside 2-D's boundary, where the sweep has any.
    let three = report.experiments.iter().any(|e| e.quantities.contains_key(&Quantity::Face));
    let classes: &[Quantity] = if three {
        &[Quantity::Boundary, Quantity::Face, Quantity::Edge, Quantity::Corner, Quantity::Interior]
    } else {
        &[Quantity::Boundary, Quantity::Corner, Quantity::Interior]
    };
    let cells = chart(
        "captures-on-cells",
        "where captures happen: the cell's blocked neighbours",
        "share of captures",
        classes,
    )?;
    let near = chart(
        "captures-near-edge",
        "where captures happen: within one cell of the edge",
        "share of captures",
        &[Quantity::NearBoundary, Quantity::NearCorner, Quantity::NearInterior],
    )?;

    let mut b = vec![Block::Para(format!(
        "Every number is the mean over seeds with its 95% confidence interval from the stratified bootstrap ({} replicates, rliable's method; `pursuit::uncertainty`). IQM is the interquartile mean. The values of every seed are in `seeds.json`, and in marl-eval's format in `marl-eval.json`.",
        report.bootstrap.reps
    ))];
    if !report.unfinished.is_empty() {
        b.push(Block::Para(format!(
            "{} job folders are not finished and are left out.",
            report.unfinished.len()
        )));
    }
    if !report.strangers.is_empty() {
        let shown: Vec<String> = report.strangers.iter().map(|p| format!("`{}`", p.display())).collect();
        b.push(Block::Para(format!(
            "Left out, not being jobs of the sweep (`sweep.toml`): {}.",
            shown.join(", ")
        )));
    }
    for e in &report.experiments {
        b.push(Block::Heading(2, title(e), e.experiment.clone()));
        let rows = Quantity::ALL
            .iter()
            .filter_map(|&q| {
                let x = e.quantities.get(&q)?;
                let d = digits(q);
                let seeds: Vec<String> =
                    x.seeds.iter().zip(&x.values).map(|(s, v)| format!("{s}: {v:.d$}")).collect();
                Some(vec![
                    q.label().to_owned(),
                    e.paper.get(&q).map_or("-".to_owned(), |p| format!("{p:.d$}")),
                    estimate(x, d),
                    x.iqm.show(d),
                    seeds.join(", "),
                ])
            })
            .collect();
        b.push(Block::Table(
            vec![
                "quantity".into(),
                "paper".into(),
                "mean [95% CI]".into(),
                "IQM [95% CI]".into(),
                "each seed: value".into(),
            ],
            rows,
        ));
    }
    if !report.search.is_empty() {
        search_section(report, &figs, &mut b)?;
    }
    b.push(Block::Heading(
        2,
        "Where captures happen: two readings of the paper".into(),
        "capture-readings".into(),
    ));
    b.push(Block::Para(locations_reading(report)));
    b.push(Block::Figure(success, "Success over seeds, with the paper's value where it gives one.".into()));
    b.push(Block::Figures(vec![
        (cells, "On a boundary cell (today's reading).".into()),
        (near, "Within one cell of the edge.".into()),
    ]));
    let doc = Doc { title: "pursuit: the headline over seeds".into(), blocks: b };
    write_text("report.md", doc.markdown(dir))?;
    write_text(
        "report.html",
        doc.html(include_str!("../../assets/report.css"), "").context("building report.html")?,
    )?;
    Ok(())
}

/// The search's section: the objective, every point's distance over seeds, and its figure.
fn search_section(report: &SweepReport, figs: &Path, b: &mut Vec<Block>) -> anyhow::Result<()> {
    b.push(Block::Heading(2, "Search: distance to the paper's outcomes".into(), "search".into()));
    b.push(Block::Para("The objective, declared in the sweep file before the search ran: per seed, the sum over the point's experiments of |success - paper| / 0.01, |boundary share - paper| / 0.05, |corner share - paper| / 0.05, |K - paper|, and for lazy pursuers 1 if the paper finds them and the seed has none, or the lazy rate / 0.01 if the paper finds they disappear. Lower is nearer the paper.".into()));
    let rows = report
        .search
        .iter()
        .map(|p| match &p.distance {
            Some(d) => vec![
                p.point.clone(),
                p.settings.join(" "),
                estimate(d, 2),
                d.iqm.show(2),
                p.nearer_than_first.map_or("-".to_owned(), |v| format!("{v:.2}")),
            ],
            None => vec![
                p.point.clone(),
                p.settings.join(" "),
                format!("none: {}", p.no_distance.as_deref().unwrap_or("-")),
                "-".into(),
                "-".into(),
            ],
        })
        .collect();
    let first = report.search.first().map_or("the first point", |p| p.point.as_str());
    b.push(Block::Table(
        vec![
            "point".into(),
            "settings".into(),
            "distance, mean [95% CI]".into(),
            "IQM [95% CI]".into(),
            format!("P(nearer than {first})"),
        ],
        rows,
    ));
    let categories: Vec<String> = report.search.iter().map(|p| p.point.clone()).collect();
    let series = vec!["distance to the paper".to_owned()];
    let bars: Vec<Vec<Option<Bar>>> = report
        .search
        .iter()
        .map(|p| {
            vec![p.distance.as_ref().map(|d| Bar {
                point: d.mean.point,
                low: d.mean.low,
                high: d.mean.high,
                seeds: d.values.clone(),
                paper: None,
            })]
        })
        .collect();
    let png = figs.join("search.png");
    let fig = IntervalBars {
        title: "the search (lower is nearer the paper)",
        y_label: "distance",
        categories: &categories,
        series: &series,
        bars: &bars,
    };
    fig.save(&png, &figs.join("search.svg"))?;
    b.push(Block::Figure(png, "The objective at every point of the search, over seeds.".into()));
    Ok(())
}

/// Which reading of "near the boundary" the paper's capture counts fit, per experiment that
/// gives them: the distance between the paper's shares and ours under each reading.
fn locations_reading(report: &SweepReport) -> String {
    let mut parts = Vec::new();
    for e in &report.experiments {
        let gap = |qs: [Quantity; 3]| -> Option<f64> {
            qs.iter().map(|q| Some((e.paper.get(q)? - e.quantities.get(q)?.mean.point).abs())).sum()
        };
        let cells = gap([Quantity::Boundary, Quantity::Corner, Quantity::Interior]);
        let near = gap([Quantity::NearBoundary, Quantity::NearCorner, Quantity::NearInterior]);
        if let (Some(c), Some(n)) = (cells, near) {
            let fits = if n < c { "within one cell of the edge" } else { "on a boundary cell" };
            parts.push(format!(
                "{}: the paper's shares are {c:.3} away from ours on cells and {n:.3} within one cell (summed absolute differences): they fit \"{fits}\" better.",
                title(e)
            ));
        }
    }
    if parts.is_empty() {
        "No experiment of this sweep has the paper's capture counts.".into()
    } else {
        format!(
            "The paper says captures happen \"near the boundary\" without defining it. \"On a boundary cell\" counts the evader's last cell by its blocked neighbours (walls and obstacles; today's reading). \"Within one cell of the edge\" counts cells at most one step from the grid's edge (a corner: near both edges). {}",
            parts.join(" ")
        )
    }
}

/// The values in marl-eval's JSON layout: environment, task (the experiment), algorithm, run
/// (the seed), its last step and its absolute metrics, each metric a list of one value.
fn marl_eval(report: &SweepReport) -> serde_json::Value {
    use serde_json::{Map, Value, json};
    let mut tasks = Map::new();
    for e in &report.experiments {
        let mut runs = Map::new();
        for &seed in &e.seeds {
            let mut metrics = Map::new();
            for &q in e.quantities.keys() {
                if let Some(v) = e.value(q, seed) {
                    metrics.insert(q.name(), json!([v]));
                }
            }
            let mut step = metrics.clone();
            step.insert("step_count".into(), json!(e.episodes.get(&seed).copied().unwrap_or(0)));
            runs.insert(
                format!("seed_{seed}"),
                json!({"step_0": Value::Object(step), "absolute_metrics": Value::Object(metrics)}),
            );
        }
        tasks.insert(title(e), json!({"maddpg": Value::Object(runs)}));
    }
    json!({"pursuit": Value::Object(tasks)})
}
