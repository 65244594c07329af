//! What the report reads back of each experiment: the output of every step of the plan, each
//! as the typed struct of the crate that wrote it, and checked to belong together. A step in
//! the plan whose output is missing or damaged is an error naming the file, never a "-" in the
//! report.

use super::{Experiment, Pairing, Step, StepName};
use anyhow::{Context, bail};
use pursuit_analysis::outputs::Headline;
use pursuit_analysis::strategies::Strategy;
use pursuit_analysis::tables::{ClusterRow, LazyRow, read_clusters, read_lazy, read_strategies};
use pursuit_env::{Game, RecordSet, Summary};
use pursuit_io::files::read_json;
use pursuit_marl::logs::TrainSummary;
use pursuit_solver::exploit::ExploitFile;
use pursuit_solver::output::SolveSummary;

/// The outputs of one experiment's steps.
pub(crate) struct Results {
    /// The test games (learned pursuers against the learned evader), read and verified once for
    /// every part of the report that counts, draws or replays them.
    pub(crate) games: RecordSet,
    /// Their rules.
    pub(crate) game: Game,
    /// The training run's summary.
    pub(crate) train: TrainSummary,
    /// The test games' summary.
    pub(crate) test: Summary,
    /// The games against the greedy evader.
    pub(crate) greedy: Summary,
    /// The analysis of the test games.
    pub(crate) analysis: Headline,
    /// Its strategies (none when the clustering was skipped).
    pub(crate) strategies: Vec<Strategy>,
    /// Its clustered games (none when the clustering was skipped).
    pub(crate) clusters: Vec<ClusterRow>,
    /// Its lazy flags, one row per pursuer and game.
    pub(crate) lazy: Vec<LazyRow>,
    /// The exact solution's summary (bounded grids).
    pub(crate) solve: Option<SolveSummary>,
    /// Both sides of the learned pair against their best responses (where they fit).
    pub(crate) exploit: Option<ExploitFile>,
    /// Both sides of the learned pair against learned best responses (a lower bound).
    pub(crate) learned: Option<ExploitFile>,
    /// Both sides of the capacity check's actors (robust experiments).
    pub(crate) imitated: Option<ExploitFile>,
    /// The optimal pursuers' games and their analysis, per evader (the first experiment of
    /// each game only: [`super::optimal_play_of`]).
    pub(crate) optimal: Vec<(Pairing, OptimalGames)>,
}

/// Games of the optimal pursuers (random ties) against one evader, analysed as learned games
/// are.
pub(crate) struct OptimalGames {
    /// Their summary.
    pub(crate) summary: Summary,
    /// Their analysis.
    pub(crate) analysis: Headline,
}

impl Results {
    /// Reads the outputs of the steps of `e` in `steps`.
    pub(crate) fn read(e: &Experiment, steps: &[Step]) -> anyhow::Result<Self> {
        let has = |name: StepName| steps.iter().any(|s| s.experiment == e.name && s.name == name);
        let analysis = e.test().join("analysis");
        let games = pursuit_env::records::read_folder(&e.test())
            .with_context(|| format!("reading the test games of {}", e.name))?;
        let game =
            games.game.clone().validate().with_context(|| format!("{}: the test games' rules", e.name))?;
        if games.game != *e.game.config() {
            bail!("{}: the test games were played on another game than {}", e.name, e.file.display());
        }
        let headline = Headline::read(&analysis)?;
        let clustered = headline.k.is_some();
        let exploit_file = |dir: &str| -> anyhow::Result<ExploitFile> {
            Ok(read_json(&e.dir.join(dir).join("exploit.json"))?)
        };
        let results = Self {
            train: TrainSummary::read(&e.run())?,
            test: read_json(&e.test().join("summary.json"))?,
            greedy: read_json(&e.dir.join("test-greedy/summary.json"))?,
            strategies: if clustered { read_strategies(&analysis)? } else { Vec::new() },
            clusters: if clustered { read_clusters(&analysis)? } else { Vec::new() },
            lazy: read_lazy(&analysis)?,
            analysis: headline,
            solve: has(StepName::Solve).then(|| read_json(&e.dir.join("solve/summary.json"))).transpose()?,
            exploit: has(StepName::Exploit).then(|| exploit_file("exploit")).transpose()?,
            learned: has(StepName::LearnedExploit).then(|| exploit_file("exploit-learned")).transpose()?,
            imitated: has(StepName::CapacityExploit).then(|| exploit_file("exploit-imitate")).transpose()?,
            optimal: Pairing::ALL
                .into_iter()
                .filter(|&p| has(StepName::OptimalAnalysis(p)))
                .map(|p| -> anyhow::Result<_> {
                    let dir = e.dir.join(p.dir());
                    let games = OptimalGames {
                        summary: read_json(&dir.join("summary.json"))?,
                        analysis: Headline::read(&dir.join("analysis"))?,
                    };
                    if games.summary.games != games.analysis.games {
                        bail!(
                            "{}: {}/summary.json counts {} games and its analysis {}",
                            e.name,
                            p.dir(),
                            games.summary.games,
                            games.analysis.games
                        );
                    }
                    Ok((p, games))
                })
                .collect::<anyhow::Result<_>>()?,
            games,
            game,
        };
        results.verify(e)?;
        Ok(results)
    }

    /// The outputs describe the same games: the summaries count the test games, the analysis
    /// and the exploitability were of those games and starts.
    fn verify(&self, e: &Experiment) -> anyhow::Result<()> {
        let n = self.games.games.len();
        let check = |what: &str, count: usize| -> anyhow::Result<()> {
            if count != n {
                bail!("{}: {what} counts {count} games, but the test folder holds {n}", e.name);
            }
            Ok(())
        };
        check("test/summary.json", self.test.games)?;
        check("test-greedy/summary.json", self.greedy.games)?;
        check("test/analysis/analysis.json", self.analysis.games)?;
        if let Some(p) = self.exploit_pursuers() {
            check("exploit/exploit.json", p.games)?;
        }
        if let Some(f) = &self.learned {
            let (p, ev) = (f.pursuers_learned.as_ref(), f.evader_learned.as_ref());
            let (Some(p), Some(ev)) = (p, ev) else {
                bail!("{}: exploit-learned/exploit.json lacks a side's learned best response", e.name);
            };
            if !(p.bound.is_lower_bound() && ev.bound.is_lower_bound()) {
                bail!("{}: exploit-learned/exploit.json is not labelled a lower bound", e.name);
            }
            check("exploit-learned/exploit.json", p.games)?;
            check("exploit-learned/exploit.json", ev.games)?;
        }
        Ok(())
    }

    /// The learned pursuers against their best-response evader.
    pub(crate) fn exploit_pursuers(&self) -> Option<&pursuit_solver::exploit::ExploitReport> {
        self.exploit.as_ref().and_then(|f| f.pursuers.as_ref())
    }

    /// The learned evader against its best-response pursuers and the optimal pursuers.
    pub(crate) fn exploit_evader(&self) -> Option<&pursuit_solver::exploit::EvaderExploitReport> {
        self.exploit.as_ref().and_then(|f| f.evader.as_ref())
    }
}
