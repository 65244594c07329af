//! Multi-agent reinforcement learning for the pursuit game (the paper's Eqs. 16-19,
//! Algorithm 1).
//!
//! The networks are small (6 -> 128 -> 128 -> 5 actors, 33 -> 128 -> 128 -> 1 critics) and
//! are updated in batches of 1024. On this workload the Rust frameworks are slower than
//! PyTorch: measured once on the project's 2-core machine, when this crate's design was chosen,
//! for one full 3-agent MADDPG update at batch 1024, PyTorch 2.15 took 23 ms on 2 threads (34 ms
//! on 1), candle 0.11 70-78 ms (40-42 ms once
//! glibc's malloc was tuned), burn 0.22 24-30 ms, and a plain hand-written MLP over the `gemm`
//! crate 16 ms on one thread; for batch-1 inference of the three actors PyTorch takes 101 us,
//! candle 12-13 us, burn 15-16 us, the hand-written MLP 5 us. So the networks here are a small,
//! tested module of our own over `gemm` ([`linalg`], [`mlp`]), with every buffer allocated
//! once and reused (the allocator effect above), and [`adam`] for the optimiser. Today's
//! figures beside PyTorch's, measured in one run each (`pursuit bench update` and
//! `bench/maddpg_torch.py`), are in the README's Speed table; the machine's speed varies by
//! the hour, so only ratios from one run compare.

pub mod adam;
pub mod agent;
pub mod checkpoint;
pub mod config;
pub mod exploitability;
pub mod gumbel;
pub mod imitate;
pub mod league;
pub mod learned_br;
pub mod linalg;
pub mod logs;
pub mod mlp;
pub mod player;
pub mod replay;
pub mod run;
pub mod set_loss;
pub mod state;
pub mod streams;
pub mod teacher;
pub mod trainer;

/// The most actions per agent: the moves of a 3-D game (`stay`, `up`, `down`, `left`, `right`,
/// `ascend`, `descend`). A game's agents have `game.n_moves()` actions (five in 2-D): every actor
/// has that many logits and every one-hot action that many columns (shapes are written
/// `[rows, actions]` in comments); fixed-size rows hold up to this many.
pub const MAX_ACTIONS: usize = pursuit_env::Move::MAX_COUNT;
