//! Building the players named on the command line, whichever crate implements them.

use anyhow::{Context, bail};
use pursuit_env::{Game, PlayerSpec, Policy, Side};
use pursuit_marl::player::LearnedPlayer;
use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
use pursuit_solver::players::{OptimalEvader, OptimalPursuers};
use std::sync::{Arc, OnceLock};

/// The two sides of a game.
pub struct Players {
    /// The pursuer team.
    pub pursuers: Box<dyn Policy>,
    /// The evader.
    pub evader: Box<dyn Policy>,
}

/// Builds the players `pursuers` and `evader` for `game`. `optimal` solves the game exactly
/// (once, shared by both sides); `best-response` is built against the player of the other side.
pub fn build(game: &Game, pursuers: &str, evader: &str) -> anyhow::Result<Players> {
    let p_spec: PlayerSpec = pursuers.parse().context("--pursuers")?;
    let e_spec: PlayerSpec = evader.parse().context("--evader")?;
    let solution = OnceLock::new();
    let solved = || -> anyhow::Result<Arc<pursuit_solver::Solution>> {
        if let Some(s) = solution.get() {
            return Ok(Arc::clone(s));
        }
        let s = Arc::new(pursuit_solver::solve(game).context("the optimal player needs the exact solution")?);
        Ok(Arc::clone(solution.get_or_init(|| s)))
    };
    let learned = |dir: &std::path::Path, side: Side| -> anyhow::Result<Box<dyn Policy>> {
        let actors = pursuit_marl::run::load_actors(dir, game)
            .with_context(|| format!("loading the learned players of {}", dir.display()))?;
        Ok(Box::new(LearnedPlayer::new(format!("learned:{}", dir.display()), side, Arc::new(actors))))
    };
    // A best response is built against the other side, so that side comes first.
    if p_spec == PlayerSpec::BestResponse && e_spec == PlayerSpec::BestResponse {
        bail!(
            "--pursuers best-response and --evader best-response: a best response needs a fixed player to answer"
        );
    }
    let scripted = |spec: &PlayerSpec, side: Side| -> Box<dyn Policy> {
        spec.build_scripted(side).expect("random and greedy are the scripted players")
    };
    let fixed_pursuers = |spec: PlayerSpec| -> anyhow::Result<Box<dyn Policy>> {
        Ok(match spec {
            PlayerSpec::Learned(dir) => learned(&dir, Side::Pursuers).context("--pursuers")?,
            PlayerSpec::Optimal => Box::new(OptimalPursuers::new(solved().context("--pursuers optimal")?)),
            PlayerSpec::BestResponse => unreachable!("handled with the evader"),
            spec => scripted(&spec, Side::Pursuers),
        })
    };
    let fixed_evader = |spec: PlayerSpec| -> anyhow::Result<Box<dyn Policy>> {
        Ok(match spec {
            PlayerSpec::Learned(dir) => learned(&dir, Side::Evader).context("--evader")?,
            PlayerSpec::Optimal => Box::new(OptimalEvader::new(game, solved().context("--evader optimal")?)),
            PlayerSpec::BestResponse => unreachable!("handled with the pursuers"),
            spec => scripted(&spec, Side::Evader),
        })
    };
    let (pursuers, evader): (Box<dyn Policy>, Box<dyn Policy>) = match (p_spec, e_spec) {
        (PlayerSpec::BestResponse, e) => {
            let evader = fixed_evader(e)?;
            let pursuers = BestResponsePursuers::new(game, evader.as_ref())
                .with_context(|| format!("--pursuers best-response against --evader {}", evader.name()))?;
            (Box::new(pursuers), evader)
        }
        (p, PlayerSpec::BestResponse) => {
            let pursuers = fixed_pursuers(p)?;
            let evader = BestResponseEvader::new(game, pursuers.as_ref())
                .with_context(|| format!("--evader best-response against --pursuers {}", pursuers.name()))?;
            (pursuers, Box::new(evader))
        }
        (p, e) => (fixed_pursuers(p)?, fixed_evader(e)?),
    };
    Ok(Players { pursuers, evader })
}
