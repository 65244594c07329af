//! A training run's folder: what `pursuit train` writes and learned players read.
//!
//! | file | content |
//! |---|---|
//! | `weights.safetensors` | `actor.{i}` and `critic.{i}` of every agent ([`crate::checkpoint`]) |
//! | `config.json` | the resolved scenario (game and training settings) |
//! | `metrics.csv` | one row per episode: `episode,steps,captured,return_<agent>...` |
//! | `losses.csv` | `update,agent,critic_loss,actor_loss` |
//! | `summary.json` | episodes, updates, time, the success rate of the last 1000 episodes |
//! | `curves.png`, `curves.svg` | learning curves: success, episode length, returns, critic losses |

use crate::checkpoint::{self, CheckpointError};
use crate::mlp::Mlp;
use crate::trainer::Trainer;
use pursuit_env::Game;
use std::path::Path;

/// The weights file of a run folder.
pub fn weights_path(dir: &Path) -> std::path::PathBuf {
    dir.join("weights.safetensors")
}

/// Saves every agent's actor and critic into `dir/weights.safetensors`.
pub fn save_weights(dir: &Path, trainer: &Trainer) -> Result<(), CheckpointError> {
    let mut nets: Vec<(String, &Mlp)> = Vec::new();
    for (i, a) in trainer.agents.iter().enumerate() {
        nets.push((format!("actor.{i}"), &a.actor));
        nets.push((format!("critic.{i}"), &a.critic));
    }
    checkpoint::save(&weights_path(dir), &nets)
}

/// The actors of the run in `dir`, checked against `game` (one per agent, `obs_dim -> 5`).
pub fn load_actors(dir: &Path, game: &Game) -> Result<Vec<Mlp>, CheckpointError> {
    checkpoint::load(&weights_path(dir), "actor", game.n_agents(), game.obs_dim(), 5)
}
