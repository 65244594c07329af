//! Retrograde dynamic programming for the two values of the simultaneous-move game.
//!
//! Let `W_k` be the set of states from which capture is guaranteed within `k` rounds, with
//! `W_0` the captured states, and `N(P)`, `N(e)` the placements and cells one move reaches.
//!
//! - Upper value (the pursuers commit first, the evader answers knowing their move):
//!   `s = (P, e) in W+_k  iff  s in W+_0  or  exists P' in N(P): for all e' in N(e): (P', e') in W+_{k-1}`.
//! - Lower value (the evader commits first):
//!   `s in W-_k  iff  s in W-_0  or  for all e' in N(e): exists P' in N(P): (P', e') in W-_{k-1}`.
//!
//! `V(s)` is the least `k` with `s in W_k`; a state in no `W_k` once the sets stop growing is
//! unreachable: the evader can avoid capture forever. Each set is a bit set over the evader's
//! cells per pursuer placement, so a sweep is two passes of word operations:
//! upper: `H(P') = AND_{m} W(P')[dest(e, m)]`, then `W(P) |= OR_{P' in N(P)} H(P')`;
//! lower: `A(P) = OR_{P' in N(P)} W(P')`, then `W(P)[e] |= AND_{m} A(P)[dest(e, m)]`.
//! Placements are split over the cores with rayon; every pass is a pure function of the
//! previous sets, so the result does not depend on the thread count.

use crate::space::Space;
use rayon::prelude::*;

/// Marks a state from which capture cannot be forced.
pub const UNREACHABLE: u16 = u16::MAX;

/// Which value to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// `V+`: the pursuers commit first.
    PursuersFirst,
    /// `V-`: the evader commits first.
    EvaderFirst,
}

/// Computes one value for every state: `values[placement * n_cells + e]`, in rounds, or
/// [`UNREACHABLE`]. Returns the values and the number of sweeps.
pub fn values(space: &Space, order: Order) -> (Vec<u16>, u32) {
    let (f, w, np) = (space.n_cells(), space.words, space.placements);
    let mut values = vec![UNREACHABLE; np * f];
    let mut won = space.captured.clone();
    let rows = &space.rows;
    for p in 0..np {
        rows.for_each(&won[p * w..(p + 1) * w], |e| values[p * f + e] = 0);
    }
    let mut scratch = vec![0u64; np * w];
    let mut next = vec![0u64; np * w];
    let mut k: u32 = 0;
    loop {
        k += 1;
        let succ = |p: usize| &space.succ[space.succ_start[p] as usize..space.succ_start[p + 1] as usize];
        match order {
            Order::PursuersFirst => {
                // H(P') = AND over the evader's moves of W(P').
                scratch
                    .par_chunks_mut(w)
                    .enumerate()
                    .for_each(|(p, h)| rows.all_moves_in(&won[p * w..(p + 1) * w], h));
                // W(P) | OR over the pursuers' moves of H(P').
                next.par_chunks_mut(w).enumerate().for_each(|(p, out)| {
                    out.copy_from_slice(&won[p * w..(p + 1) * w]);
                    for &q in succ(p) {
                        let q = q as usize;
                        for (o, &h) in out.iter_mut().zip(&scratch[q * w..(q + 1) * w]) {
                            *o |= h;
                        }
                    }
                });
            }
            Order::EvaderFirst => {
                // A(P) = OR over the pursuers' moves of W(P').
                scratch.par_chunks_mut(w).enumerate().for_each(|(p, a)| {
                    a.fill(0);
                    for &q in succ(p) {
                        let q = q as usize;
                        for (o, &x) in a.iter_mut().zip(&won[q * w..(q + 1) * w]) {
                            *o |= x;
                        }
                    }
                });
                // W(P) | AND over the evader's moves of A(P).
                next.par_chunks_mut(w).enumerate().for_each(|(p, out)| {
                    rows.all_moves_in(&scratch[p * w..(p + 1) * w], out);
                    for (o, &x) in out.iter_mut().zip(&won[p * w..(p + 1) * w]) {
                        *o |= x;
                    }
                });
            }
        }
        // Record the states that joined at this level.
        let level = k.min(u32::from(UNREACHABLE) - 1) as u16;
        let mut grew = false;
        let mut new = vec![0u64; w];
        for p in 0..np {
            for (j, x) in new.iter_mut().enumerate() {
                *x = next[p * w + j] & !won[p * w + j];
                grew |= *x != 0;
            }
            rows.for_each(&new, |e| values[p * f + e] = level);
        }
        std::mem::swap(&mut won, &mut next);
        if !grew {
            return (values, k);
        }
    }
}
