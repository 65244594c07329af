//! `pursuit report SWEEP_DIR`: the headline of a sweep over seeds (`python -m pursuit.sweep`),
//! every number as "mean [95% CI] over N seeds" beside the paper's, with figures with error
//! bars, the values in `seeds.json` and in marl-eval's JSON format.
//!
//! A sweep folder holds `jobs/EXPERIMENT/seed-S/` (or `jobs/EXPERIMENT/point-K/seed-S/`),
//! each a finished `pursuit reproduce` folder of one experiment. Every quantity is read from
//! that folder's typed outputs; the statistics are `pursuit_analysis::uncertainty`'s.

use crate::doc::{Block, Doc};
use anyhow::{Context, bail};
use pursuit::scenario::{Scenario, Uses};
use pursuit_analysis::outputs::Headline;
use pursuit_analysis::uncertainty::{Bootstrap, OverSeeds, Scores, probability_of_improvement};
use pursuit_env::{Game, GameRecord, Summary};
use pursuit_io::files::read_json;
use pursuit_io::output::Kind;
use pursuit_marl::logs::TrainSummary;
use pursuit_plot::bars::{Bar, IntervalBars};
use pursuit_solver::exploit::ExploitFile;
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

/// A headline quantity of one experiment's seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Success against the co-trained evader (the test games).
    Success,
    /// Success against the greedy evader.
    SuccessGreedy,
    /// Success against the exact best-response evader.
    SuccessBestResponse,
    /// Mean capture steps of the test games.
    CaptureSteps,
    /// Mean capture time / `V+` over the captured test games.
    RatioToOptimum,
    /// Share of captures in a corner cell (two perpendicular neighbours blocked).
    Corner,
    /// Share of captures on a boundary cell (a neighbour blocked, not a corner).
    Boundary,
    /// Share of captures with no neighbour blocked.
    Interior,
    /// Share of captures within one cell of a corner of the grid.
    NearCorner,
    /// Share of captures within one cell of the grid's edge, not near a corner.
    NearBoundary,
    /// Share of captures farther than one cell from the edge.
    NearInterior,
    /// The number of strategies K.
    K,
    /// Share of test games with a lazy pursuer.
    Lazy,
}

impl Quantity {
    const ALL: [Quantity; 13] = [
        Quantity::Success,
        Quantity::SuccessGreedy,
        Quantity::SuccessBestResponse,
        Quantity::CaptureSteps,
        Quantity::RatioToOptimum,
        Quantity::Corner,
        Quantity::Boundary,
        Quantity::Interior,
        Quantity::NearCorner,
        Quantity::NearBoundary,
        Quantity::NearInterior,
        Quantity::K,
        Quantity::Lazy,
    ];

    fn label(self) -> &'static str {
        match self {
            Quantity::Success => "success vs the co-trained evader",
            Quantity::SuccessGreedy => "success vs the greedy evader",
            Quantity::SuccessBestResponse => "success vs the best-response evader",
            Quantity::CaptureSteps => "mean capture steps",
            Quantity::RatioToOptimum => "capture time / V+ (mean)",
            Quantity::Corner => "captures on a corner cell",
            Quantity::Boundary => "captures on a boundary cell",
            Quantity::Interior => "captures on an interior cell",
            Quantity::NearCorner => "captures within one cell of a corner",
            Quantity::NearBoundary => "captures within one cell of the edge (not a corner)",
            Quantity::NearInterior => "captures farther from the edge",
            Quantity::K => "number of strategies K",
            Quantity::Lazy => "games with a lazy pursuer",
        }
    }

    fn name(self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
    }
}

/// One finished job's quantities and training episodes.
struct Measured<'a> {
    job: &'a Job,
    quantities: BTreeMap<Quantity, f64>,
    episodes: u64,
}

/// One finished job: an experiment (at a point of the sweep) and a seed.
struct Job {
    experiment: String,
    point: Option<String>,
    seed: u64,
    /// The experiment's folder inside the job's reproduce folder.
    dir: PathBuf,
}

/// The finished jobs of `dir/jobs`, in experiment, point and seed order; unfinished ones are
/// counted.
fn jobs(dir: &Path) -> anyhow::Result<(Vec<Job>, Vec<PathBuf>)> {
    let root = dir.join("jobs");
    let mut found = Vec::new();
    let mut unfinished = Vec::new();
    let list = |p: &Path| -> anyhow::Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(p)
            .with_context(|| format!("reading {}", p.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        v.sort();
        Ok(v)
    };
    let seed_of = |p: &Path| p.file_name()?.to_str()?.strip_prefix("seed-")?.parse::<u64>().ok();
    for exp in list(&root)? {
        let name = exp.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let mut seeds = Vec::new();
        for sub in list(&exp)? {
            match seed_of(&sub) {
                Some(seed) => seeds.push((None, seed, sub)),
                None => {
                    let point = sub.file_name().map(|n| n.to_string_lossy().into_owned());
                    for s in list(&sub)? {
                        if let Some(seed) = seed_of(&s) {
                            seeds.push((point.clone(), seed, s));
                        }
                    }
                }
            }
        }
        seeds.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
        for (point, seed, path) in seeds {
            if path.join("report.md").is_file() {
                found.push(Job { experiment: name.clone(), point, seed, dir: path.join(&name) });
            } else {
                unfinished.push(path);
            }
        }
    }
    if found.is_empty() {
        bail!("{}: no finished job (jobs/EXPERIMENT/seed-S/report.md); run the sweep first", dir.display());
    }
    Ok((found, unfinished))
}

/// The `--set` overrides of the job whose experiment folder is `dir`, other than the seed (its
/// `suite.json`).
fn suite_sets(dir: &Path) -> anyhow::Result<Vec<String>> {
    let suite: super::reproduce::Suite = read_json(&dir.parent().unwrap_or(dir).join("suite.json"))?;
    Ok(suite.set.into_iter().filter(|s| !s.starts_with("seed=")).collect())
}

/// Shares of `n` out of `total`, 0 when there is none.
fn share(n: usize, total: usize) -> f64 {
    if total == 0 { 0.0 } else { n as f64 / total as f64 }
}

/// Every quantity of one job.
fn measure(job: &Job) -> anyhow::Result<BTreeMap<Quantity, f64>> {
    let d = &job.dir;
    let test: Summary = read_json(&d.join("test/summary.json"))?;
    let greedy: Summary = read_json(&d.join("test-greedy/summary.json"))?;
    let head = Headline::read(&d.join("test/analysis"))?;
    let set =
        pursuit_env::records::read_folder(&d.join("test")).with_context(|| format!("{}", d.display()))?;
    let game = set.game.clone().validate()?;
    let mut q = BTreeMap::new();
    q.insert(Quantity::Success, test.success_rate);
    q.insert(Quantity::SuccessGreedy, greedy.success_rate);
    if let Some(m) = test.mean_capture_steps {
        q.insert(Quantity::CaptureSteps, m);
    }
    let loc = test.capture_locations;
    let caught = loc.corner + loc.boundary + loc.interior;
    if caught > 0 {
        q.insert(Quantity::Corner, share(loc.corner, caught));
        q.insert(Quantity::Boundary, share(loc.boundary, caught));
        q.insert(Quantity::Interior, share(loc.interior, caught));
        let (near_corner, near_edge) = near_edge_counts(&game, &set.games);
        q.insert(Quantity::NearCorner, share(near_corner, caught));
        q.insert(Quantity::NearBoundary, share(near_edge - near_corner, caught));
        q.insert(Quantity::NearInterior, share(caught - near_edge, caught));
    }
    if let Some(k) = head.k {
        q.insert(Quantity::K, k as f64);
    }
    q.insert(Quantity::Lazy, share(head.lazy_games, head.games));
    let exploit = d.join("exploit/exploit.json");
    if exploit.is_file() {
        let file: ExploitFile = read_json(&exploit)?;
        if let Some(p) = file.pursuers {
            q.insert(Quantity::SuccessBestResponse, p.success_rate);
            let v: BTreeMap<usize, u16> =
                p.starts.iter().filter_map(|s| s.v_upper.map(|v| (s.game, v))).collect();
            let ratios: Vec<f64> = set
                .games
                .iter()
                .enumerate()
                .filter(|(_, g)| g.outcome.captured)
                .filter_map(|(i, g)| {
                    v.get(&i).filter(|&&v| v > 0).map(|&v| f64::from(g.outcome.steps) / f64::from(v))
                })
                .collect();
            if !ratios.is_empty() {
                q.insert(Quantity::RatioToOptimum, ratios.iter().sum::<f64>() / ratios.len() as f64);
            }
        }
    }
    Ok(q)
}

/// Captured games whose evader ends within one cell of a corner of the grid, and within one
/// cell of its edge (corners included): the "near the boundary" reading of the paper.
fn near_edge_counts(game: &Game, games: &[GameRecord]) -> (usize, usize) {
    let (w, h) = (game.width(), game.height());
    let (mut corner, mut edge) = (0, 0);
    for g in games.iter().filter(|g| g.outcome.captured) {
        let e = g.positions_at(g.steps())[game.evader()];
        let (dx, dy) = (e.x.min(w - 1 - e.x), e.y.min(h - 1 - e.y));
        corner += usize::from(dx <= 1 && dy <= 1);
        edge += usize::from(dx.min(dy) <= 1);
    }
    (corner, edge)
}

/// The paper's value of a quantity, from the experiment's `[paper]` table.
fn paper_value(scenario: Option<&Scenario>, q: Quantity) -> Option<f64> {
    let paper = scenario?.paper.as_ref()?;
    let caps = paper.captures;
    let total = caps.map(|c| c.boundary + c.corner + c.interior);
    match q {
        Quantity::Success => paper.success,
        Quantity::K => paper.k.map(|k| k as f64),
        Quantity::Corner | Quantity::NearCorner => Some(share(caps?.corner, total?)),
        Quantity::Boundary | Quantity::NearBoundary => Some(share(caps?.boundary, total?)),
        Quantity::Interior | Quantity::NearInterior => Some(share(caps?.interior, total?)),
        _ => None,
    }
}

/// One experiment (at one point of the sweep) over its seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ExperimentOverSeeds {
    /// The experiment.
    pub experiment: String,
    /// The sweep's point (`point-K`), if the sweep varied settings.
    pub point: Option<String>,
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// Every quantity measured on every seed, with its estimates.
    pub quantities: BTreeMap<Quantity, OverSeeds>,
    /// The paper's values, where it gives them.
    pub paper: BTreeMap<Quantity, f64>,
    /// Training episodes of each seed's run.
    pub episodes: Vec<u64>,
    /// The settings of the sweep's point (the jobs' `--set` overrides other than the seed).
    pub settings: Vec<String>,
    /// What the paper finds about lazy pursuers: present (`Some(true)`), gone (`Some(false)`).
    pub paper_lazy: Option<bool>,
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
}

/// The search objective at one point of a sweep: the paper distance of each seed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PointScore {
    /// The point (`point-K`).
    pub point: String,
    /// Its settings.
    pub settings: Vec<String>,
    /// The distance over seeds (lower is nearer the paper).
    pub distance: OverSeeds,
    /// The probability that this point is nearer the paper than the first point (`point-0`,
    /// the defaults in our sweep files) on a seed drawn from each: rliable's probability of
    /// improvement, `P(first's distance > this one's)`, ties counting half. `None` for the first.
    pub nearer_than_first: Option<f64>,
}

/// The paper distance of one seed of one experiment: how far its outcomes are from what the
/// paper reports, each term scaled by what counts as a clear miss. Success: |ours - paper| /
/// 0.01; boundary and corner shares of captures (on a cell): |ours - paper| / 0.05 each; K:
/// |ours - paper|; lazy pursuers: 1 if the paper finds them and this seed has none, and the
/// lazy rate / 0.01 if the paper finds they disappear. The objective of a search is the sum
/// over its experiments (declared in `sweeps/self-play-search.toml` before it ran).
pub fn paper_distance(e: &ExperimentOverSeeds, seed: usize) -> f64 {
    let ours = |q: Quantity| e.quantities.get(&q).and_then(|x| x.values.get(seed)).copied();
    let mut d = 0.0;
    let mut term = |q: Quantity, scale: f64| {
        if let (Some(o), Some(p)) = (ours(q), e.paper.get(&q)) {
            d += (o - p).abs() / scale;
        }
    };
    term(Quantity::Success, 0.01);
    term(Quantity::Boundary, 0.05);
    term(Quantity::Corner, 0.05);
    term(Quantity::K, 1.0);
    match (e.paper_lazy, ours(Quantity::Lazy)) {
        (Some(true), Some(0.0)) => d += 1.0,
        (Some(false), Some(rate)) => d += rate / 0.01,
        _ => {}
    }
    d
}

/// The search objective at every point: per seed, the sum of the paper distances of the
/// point's experiments (seeds matched by position), summarised over seeds.
fn search(experiments: &[ExperimentOverSeeds], bootstrap: &Bootstrap) -> anyhow::Result<Vec<PointScore>> {
    let mut points: BTreeMap<String, Vec<&ExperimentOverSeeds>> = BTreeMap::new();
    for e in experiments {
        if let Some(p) = &e.point {
            points.entry(p.clone()).or_default().push(e);
        }
    }
    let mut out = Vec::new();
    for (point, exps) in points {
        let seeds = exps.iter().map(|e| e.seeds.len()).min().unwrap_or(0);
        if seeds == 0 {
            continue;
        }
        let values: Vec<f64> = (0..seeds).map(|s| exps.iter().map(|e| paper_distance(e, s)).sum()).collect();
        out.push(PointScore {
            point,
            settings: exps[0].settings.clone(),
            distance: OverSeeds::of(&values, bootstrap)?,
            nearer_than_first: None,
        });
    }
    if let Some((first, rest)) = out.split_first_mut() {
        let first = Scores::of_runs(&first.distance.values)?;
        for p in rest {
            let this = Scores::of_runs(&p.distance.values)?;
            p.nearer_than_first = Some(probability_of_improvement(&first, &this)?);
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

/// Runs `pursuit report`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.reps == 0 {
        bail!("--reps 0: give at least 1 bootstrap replicate");
    }
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("report"));
    let claim = super::claim(
        &out,
        &REPORT,
        "report",
        args.overwrite,
        &[args.dir.join("jobs"), args.configs.clone()],
    )?;
    let (jobs, unfinished) = jobs(&args.dir)?;
    let bootstrap = Bootstrap { reps: args.reps, ..Bootstrap::default() };
    let mut groups: BTreeMap<(String, Option<String>), Vec<Measured<'_>>> = BTreeMap::new();
    for job in &jobs {
        let quantities = measure(job).with_context(|| format!("{} seed {}", job.experiment, job.seed))?;
        let episodes = TrainSummary::read(&job.dir.join("run"))?.episodes;
        let m = Measured { job, quantities, episodes };
        groups.entry((job.experiment.clone(), job.point.clone())).or_default().push(m);
    }
    let mut experiments = Vec::new();
    for ((experiment, point), rows) in &groups {
        let file = args.configs.join(format!("{experiment}.toml"));
        let scenario =
            file.is_file().then(|| Scenario::read(Some(&file), &[], Uses::game("report"))).transpose()?;
        let mut quantities = BTreeMap::new();
        let mut paper = BTreeMap::new();
        for q in Quantity::ALL {
            let values: Vec<f64> = rows.iter().filter_map(|m| m.quantities.get(&q).copied()).collect();
            if !values.is_empty() {
                quantities.insert(q, OverSeeds::of(&values, &bootstrap)?);
            }
            if let Some(p) = paper_value(scenario.as_ref(), q) {
                paper.insert(q, p);
            }
        }
        let paper_lazy = scenario
            .as_ref()
            .and_then(|s| s.paper.as_ref()?.lazy.as_deref())
            .map(|l| !l.contains("disappear"));
        let settings = suite_sets(&rows[0].job.dir)?;
        experiments.push(ExperimentOverSeeds {
            settings,
            paper_lazy,
            experiment: experiment.clone(),
            point: point.clone(),
            seeds: rows.iter().map(|m| m.job.seed).collect(),
            quantities,
            paper,
            episodes: rows.iter().map(|m| m.episodes).collect(),
        });
    }
    let search = search(&experiments, &bootstrap)?;
    let report = SweepReport { bootstrap, experiments, search, unfinished };
    let shown = out.clone();
    claim.write(|tmp| write(tmp, &report)).with_context(|| format!("writing {}", shown.display()))?;
    crate::say(format!(
        "{} jobs of {} experiment{} -> {}",
        jobs.len(),
        report.experiments.len(),
        if report.experiments.len() == 1 { "" } else { "s" },
        out.join("report.md").display()
    ))?;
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
    let cells = chart(
        "captures-on-cells",
        "where captures happen: the cell's blocked neighbours",
        "share of captures",
        &[Quantity::Boundary, Quantity::Corner, Quantity::Interior],
    )?;
    let near = chart(
        "captures-near-edge",
        "where captures happen: within one cell of the edge",
        "share of captures",
        &[Quantity::NearBoundary, Quantity::NearCorner, Quantity::NearInterior],
    )?;

    let mut b = vec![Block::Para(format!(
        "Every number is the mean over seeds with its 95% confidence interval from the stratified bootstrap ({} replicates, rliable's method; `pursuit_analysis::uncertainty`). IQM is the interquartile mean. The values of every seed are in `seeds.json`, and in marl-eval's format in `marl-eval.json`.",
        report.bootstrap.reps
    ))];
    if !report.unfinished.is_empty() {
        b.push(Block::Para(format!(
            "{} job folders are not finished and are left out.",
            report.unfinished.len()
        )));
    }
    for e in &report.experiments {
        b.push(Block::Heading(2, title(e), e.experiment.clone()));
        let rows = Quantity::ALL
            .iter()
            .filter_map(|&q| {
                let x = e.quantities.get(&q)?;
                let d = digits(q);
                let seeds: Vec<String> = x.values.iter().map(|v| format!("{v:.d$}")).collect();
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
                "seeds".into(),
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
        .map(|p| {
            vec![
                p.point.clone(),
                p.settings.join(" "),
                estimate(&p.distance, 2),
                p.distance.iqm.show(2),
                p.nearer_than_first.map_or("-".to_owned(), |v| format!("{v:.2}")),
            ]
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
            let m = &p.distance.mean;
            vec![Some(Bar {
                point: m.point,
                low: m.low,
                high: m.high,
                seeds: p.distance.values.clone(),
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
        for (i, seed) in e.seeds.iter().enumerate() {
            let mut metrics = Map::new();
            for (q, x) in &e.quantities {
                if let Some(v) = x.values.get(i) {
                    metrics.insert(q.name(), json!([v]));
                }
            }
            let mut step = metrics.clone();
            step.insert("step_count".into(), json!(e.episodes.get(i).copied().unwrap_or(0)));
            runs.insert(
                format!("seed_{seed}"),
                json!({"step_0": Value::Object(step), "absolute_metrics": Value::Object(metrics)}),
            );
        }
        tasks.insert(title(e), json!({"maddpg": Value::Object(runs)}));
    }
    json!({"pursuit": Value::Object(tasks)})
}
