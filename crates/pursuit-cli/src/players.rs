//! Building the players named on the command line, whichever crate implements them.

use anyhow::{Context, bail};
use pursuit_env::{Game, PlayerSpec, Policy, Side};
use pursuit_marl::player::LearnedPlayer;
use pursuit_solver::players::{BestResponse, OptimalEvader, OptimalPursuers};
use std::sync::{Arc, OnceLock};

/// The two sides of a game.
pub struct Players {
    /// The pursuer team.
    pub pursuers: Box<dyn Policy>,
    /// The evader.
    pub evader: Box<dyn Policy>,
}

/// Builds the players `pursuers` and `evader` for `game`. `optimal` solves the game exactly
/// (once, shared by both sides); `best-response` is built against the pursuers.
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
    let pursuers: Box<dyn Policy> = match p_spec {
        PlayerSpec::Learned(dir) => learned(&dir, Side::Pursuers).context("--pursuers")?,
        PlayerSpec::Optimal => Box::new(OptimalPursuers::new(solved().context("--pursuers optimal")?)),
        PlayerSpec::BestResponse => {
            bail!("--pursuers best-response: the best response plays the evader only")
        }
        spec => spec.build_scripted(Side::Pursuers).expect("scripted"),
    };
    let evader: Box<dyn Policy> = match e_spec {
        PlayerSpec::Learned(dir) => learned(&dir, Side::Evader).context("--evader")?,
        PlayerSpec::Optimal => Box::new(OptimalEvader::new(solved().context("--evader optimal")?)),
        PlayerSpec::BestResponse => Box::new(
            BestResponse::new(game, pursuers.as_ref())
                .with_context(|| format!("--evader best-response against --pursuers {}", pursuers.name()))?,
        ),
        spec => spec.build_scripted(Side::Evader).expect("scripted"),
    };
    Ok(Players { pursuers, evader })
}
