//! Learned players: the actors of a trained run, playing by the argmax of their logits (the
//! paper's deterministic test-time policies).

use crate::mlp::{Mlp, Workspace};
use pursuit_env::{Game, Move, Policy, Pos, Side, State};
use rand::RngCore;
use std::sync::Arc;

/// How close the best two logits of a row must be, relative to its largest (plus one), for
/// [`LearnedPlayer::act_many`] to evaluate the row again alone. The two evaluations of a row
/// differ by the rounding of a few sums of 128 products (about 1e-6 of the logits' size,
/// measured: `batched_moves_equal_the_moves_one_state_at_a_time`); this is a thousand times that.
pub const NEAR_TIE: f32 = 1e-3;

/// Whether the best two of `logits` are within [`NEAR_TIE`] of each other.
fn near_tie(logits: &[f32]) -> bool {
    let (mut first, mut second, mut scale) = (f32::NEG_INFINITY, f32::NEG_INFINITY, 0.0f32);
    for &l in logits {
        if l.is_nan() {
            // Evaluated again alone too.
            return true;
        }
        scale = scale.max(l.abs());
        if l > first {
            (first, second) = (l, first);
        } else if l > second {
            second = l;
        }
    }
    // Infinite logits give a NaN margin or tolerance: evaluated again alone too.
    let (margin, tolerance) = (first - second, NEAR_TIE * (1.0 + scale));
    margin.is_nan() || tolerance.is_nan() || margin <= tolerance
}

/// The actors of one side.
#[derive(Clone)]
pub struct LearnedPlayer {
    name: String,
    side: Side,
    /// One actor per agent of the whole game (pursuers, then the evader).
    actors: Arc<Vec<Mlp>>,
    ws: Workspace,
    obs: Vec<f32>,
}

impl LearnedPlayer {
    /// The learned player of `side`, named `name` (e.g. `learned:runs/e1`).
    pub fn new(name: String, side: Side, actors: Arc<Vec<Mlp>>) -> Self {
        Self { name, side, actors, ws: Workspace::default(), obs: Vec::new() }
    }
}

impl Policy for LearnedPlayer {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn side(&self) -> Side {
        self.side
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        self.obs.resize(game.obs_dim(), 0.0);
        for (slot, agent) in self.side.agents(game).enumerate() {
            game.observe(&state.positions, agent, &mut self.obs);
            let logits = self.actors[agent].forward(&self.obs, 1, &mut self.ws);
            let best = crate::gumbel::argmax(logits);
            moves[slot] = game.move_at(best).expect("one logit per move of the game (checked when loaded)");
        }
    }

    /// One forward pass per actor over the whole batch, with the moves of `act` row by row.
    ///
    /// The product's kernel depends on the batch's shape (`gemm` picks other microkernels for
    /// one row than for 4096, and sums in another order), so a row's logits can differ in
    /// their last bits between the two. Where the best two logits of a row are within
    /// [`NEAR_TIE`] of each other (relative to the row's largest), that difference could
    /// change the argmax: such a row is evaluated again alone, as `act` evaluates it, and takes
    /// that move. Elsewhere the argmax is the same whatever the rounding. The best response
    /// checks the result against `act` on a sample of states.
    fn act_many(&mut self, game: &Game, positions: &[Pos], _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let (agents, od) = (game.n_agents(), game.obs_dim());
        let batch = positions.len() / agents;
        let side = self.side.agents(game);
        let width = side.len();
        self.obs.resize(batch * od, 0.0);
        let mut near = Vec::new();
        for (slot, agent) in side.enumerate() {
            for (s, row) in positions.chunks_exact(agents).zip(self.obs.chunks_exact_mut(od)) {
                game.observe(s, agent, row);
            }
            let actor = &self.actors[agent];
            let na = actor.outputs();
            near.clear();
            let logits = actor.forward(&self.obs[..batch * od], batch, &mut self.ws); // [batch, moves]
            for (r, l) in logits.chunks_exact(na).enumerate() {
                if near_tie(l) {
                    near.push(r);
                    continue;
                }
                moves[r * width + slot] = game
                    .move_at(crate::gumbel::argmax(l))
                    .expect("one logit per move of the game (checked when loaded)");
            }
            let mut one = Workspace::default();
            for &r in &near {
                let l = actor.forward(&self.obs[r * od..(r + 1) * od], 1, &mut one); // [1, moves]
                moves[r * width + slot] = game
                    .move_at(crate::gumbel::argmax(l))
                    .expect("one logit per move of the game (checked when loaded)");
            }
        }
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(Self::new(self.name.clone(), self.side, Arc::clone(&self.actors)))
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_env::GameConfig;
    use pursuit_env::seed::{Stream, stream_rng};

    /// Actors of the paper's shape with weights scaled up as training scales them, on E7's
    /// game: the batched moves equal `act`'s on every state asked, and the two evaluations of
    /// a row differ by far less than [`NEAR_TIE`].
    #[test]
    fn batched_moves_equal_the_moves_one_state_at_a_time() {
        let game = GameConfig { n_pursuers: 3, ..GameConfig::default() }.validate().unwrap();
        let mut rng = stream_rng(5, Stream::Pursuers);
        let actors: Vec<Mlp> = (0..game.n_agents())
            .map(|_| {
                let mut a = Mlp::new(&[game.obs_dim(), 128, 128, game.n_moves()], &mut rng);
                a.params.iter_mut().for_each(|p| *p *= 3.0);
                a
            })
            .collect();
        let actors = Arc::new(actors);
        let cells = game.free_cells();
        let batch = 4096;
        let positions: Vec<Pos> =
            (0..batch * game.n_agents()).map(|i| cells[(i * 7919 + i / 3) % cells.len()]).collect();
        let mut worst = 0.0f32;
        for side in [Side::Pursuers, Side::Evader] {
            let mut player = LearnedPlayer::new("learned".into(), side, Arc::clone(&actors));
            let width = side.agents(&game).len();
            let mut many = vec![Move::Stay; batch * width];
            player.act_many(&game, &positions, &mut rng, &mut many);
            let mut one = vec![Move::Stay; width];
            for (r, s) in positions.chunks_exact(game.n_agents()).enumerate() {
                let state = State { positions: s.to_vec(), t: 0, status: pursuit_env::Status::Running };
                player.act(&game, &state, &mut rng, &mut one);
                assert_eq!(&many[r * width..(r + 1) * width], &one[..], "state {r}");
            }
            // The size of the rounding between the two evaluations.
            let (od, na) = (game.obs_dim(), game.n_moves());
            for agent in side.agents(&game) {
                let mut obs = vec![0.0; batch * od];
                for (s, row) in positions.chunks_exact(game.n_agents()).zip(obs.chunks_exact_mut(od)) {
                    game.observe(s, agent, row);
                }
                let (mut ws, mut ws1) = (Workspace::default(), Workspace::default());
                let all = actors[agent].forward(&obs, batch, &mut ws).to_vec();
                for r in 0..batch {
                    let l = actors[agent].forward(&obs[r * od..(r + 1) * od], 1, &mut ws1);
                    let scale = 1.0 + l.iter().fold(0.0f32, |m, x| m.max(x.abs()));
                    for (a, b) in all[r * na..(r + 1) * na].iter().zip(l) {
                        worst = worst.max((a - b).abs() / scale);
                    }
                }
            }
        }
        assert!(worst < NEAR_TIE / 100.0, "the two evaluations differ by {worst} of the logits' size");
        // Which rows are evaluated again.
        assert!(near_tie(&[1.0, 1.001, 0.5]) && !near_tie(&[1.0, 1.003, 0.5]));
        assert!(near_tie(&[f32::NAN, 1.0]) && near_tie(&[f32::INFINITY, 1.0]) && !near_tie(&[2.0]));
        eprintln!(
            "largest difference between a batch's row and the row alone: {worst:e} of the logits' size"
        );
    }
}
