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
//!
//! The sets are tabulated for one placement of each orbit of the board's symmetries, its
//! representative `R` ([`Space`]): the row of a placement `Q = g^-1 R` is the representative's
//! row permuted, `W(Q)[e] = W(R)[g e]`. So the sweeps keep, beside each representative's row
//! (`H` for the upper value, `W` for the lower), its images under every symmetry, and the union
//! over the successors reads the image each successor needs. The images grow by the states that
//! joined at the last sweep alone, so permuting bits costs one write per state and symmetry
//! over the whole solve, not per sweep.
//!
//! Representatives are split over the cores with rayon; every pass is a pure function of the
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

/// Puts the images of the cells of `new` under every symmetry into `images` (symmetry `g`'s
/// row at `g * words`): the image row of `g` has cell `e` where the row has `g e`.
fn add_images(space: &Space, new: &[u64], images: &mut [u64]) {
    let w = space.words;
    for (o, &x) in images[..w].iter_mut().zip(new) {
        *o |= x; // the identity
    }
    if space.symmetries.count() > 1 {
        space.rows.for_each(new, |c| {
            for (g, inverse) in space.symmetries.inverse.iter().enumerate().skip(1) {
                space.rows.put(&mut images[g * w..(g + 1) * w], inverse[c] as usize);
            }
        });
    }
}

/// Computes one value for every state of a representative: `values[r * n_cells + e]`, in
/// rounds, or [`UNREACHABLE`] ([`Space::table_index`] finds any state's). Returns the values
/// and the number of sweeps.
pub fn values(space: &Space, order: Order) -> (Vec<u16>, u32) {
    let (f, w, nr, ng) = (space.n_cells(), space.words, space.reps.len(), space.symmetries.count());
    let rows = &space.rows;
    let mut values = vec![UNREACHABLE; nr * f];
    let mut won = space.captured.clone();
    values.par_chunks_mut(f).zip(won.par_chunks(w)).for_each(|(v, row)| rows.for_each(row, |e| v[e] = 0));
    // images[(r * ng + g) * w..]: the row (H or W) of the placement that `g` takes to `r`.
    let mut images = vec![0u64; nr * ng * w];
    if order == Order::EvaderFirst {
        images.par_chunks_mut(ng * w).zip(won.par_chunks(w)).for_each(|(im, row)| add_images(space, row, im));
    }
    let mut scratch = vec![0u64; nr * w];
    let mut next = vec![0u64; nr * w];
    let mut k: u32 = 0;
    let succ = |r: usize| &space.succ[space.succ_start[r] as usize..space.succ_start[r + 1] as usize];
    // The union into `out` of the images of the successors of `r` that changed at the last
    // sweep; whether it grew. The unions are cumulative (a set only grows), so the successors
    // that did not change add nothing new, and a late sweep, in which few states join, costs
    // little.
    let union = |images: &[u64], changed: &[bool], r: usize, out: &mut [u64]| {
        let mut grew = false;
        for &qg in succ(r) {
            let q = (qg / 64) as usize;
            if !changed[q] {
                continue;
            }
            let at = (q * ng + (qg % 64) as usize) * w;
            for (o, &x) in out.iter_mut().zip(&images[at..at + w]) {
                grew |= x & !*o != 0;
                *o |= x;
            }
        }
        grew
    };
    // Whether each representative's row grew at the last sweep (all of them, before the first).
    let mut changed = vec![true; nr];
    let mut grown = vec![false; nr];
    loop {
        k += 1;
        match order {
            Order::PursuersFirst => {
                // H(R) = AND over the evader's moves of W(R), and its images, grown by its new
                // cells (H(R) changes only where W(R) did).
                images
                    .par_chunks_mut(ng * w)
                    .zip(scratch.par_chunks_mut(w))
                    .zip(grown.par_iter_mut())
                    .enumerate()
                    .for_each(|(r, ((im, h), g))| {
                        *g = false;
                        if !changed[r] {
                            return;
                        }
                        rows.all_moves_in(&won[r * w..(r + 1) * w], h);
                        for (x, &old) in h.iter_mut().zip(&im[..w]) {
                            *x &= !old;
                            *g |= *x != 0;
                        }
                        if *g {
                            add_images(space, h, im);
                        }
                    });
                // W(R) | OR over the pursuers' moves of H(Q).
                next.par_chunks_mut(w).enumerate().for_each(|(r, out)| {
                    out.copy_from_slice(&won[r * w..(r + 1) * w]);
                    union(&images, &grown, r, out);
                });
            }
            Order::EvaderFirst => {
                // A(R) = OR over the pursuers' moves of W(Q), kept from sweep to sweep.
                scratch
                    .par_chunks_mut(w)
                    .zip(grown.par_iter_mut())
                    .enumerate()
                    .for_each(|(r, (a, g))| *g = union(&images, &changed, r, a));
                // W(R) | AND over the evader's moves of A(R), where A(R) grew.
                next.par_chunks_mut(w).enumerate().for_each(|(r, out)| {
                    if grown[r] {
                        rows.all_moves_in(&scratch[r * w..(r + 1) * w], out);
                        for (o, &x) in out.iter_mut().zip(&won[r * w..(r + 1) * w]) {
                            *o |= x;
                        }
                    } else {
                        out.copy_from_slice(&won[r * w..(r + 1) * w]);
                    }
                });
            }
        }
        // Record the states that joined at this level (and, for the lower value, add them to
        // W's images).
        let level = k.min(u32::from(UNREACHABLE) - 1) as u16;
        let lower = order == Order::EvaderFirst;
        values
            .par_chunks_mut(f)
            .zip(images.par_chunks_mut(ng * w))
            .zip(changed.par_iter_mut())
            .enumerate()
            .for_each_init(
                || vec![0u64; w],
                |new, (r, ((v, im), grew))| {
                    *grew = false;
                    for (j, x) in new.iter_mut().enumerate() {
                        *x = next[r * w + j] & !won[r * w + j];
                        *grew |= *x != 0;
                    }
                    if *grew {
                        rows.for_each(new, |e| v[e] = level);
                        if lower {
                            add_images(space, new, im);
                        }
                    }
                },
            );
        let grew = changed.par_iter().any(|&c| c);
        std::mem::swap(&mut won, &mut next);
        if !grew {
            return (values, k);
        }
    }
}
