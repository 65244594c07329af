//! The set loss: how far a policy is from playing *one of* a set of optimal moves, for the exact
//! solver's teaching in league training ([`crate::teacher`]) and for the capacity check
//! ([`crate::imitate`]). One implementation serves both.
//!
//! A state usually has several optimal moves (ties in `V+` or `V-`), and any of them keeps the
//! guarantee, so the loss asks for *an* optimal move: for agents `0..k` with move probabilities
//! `p_a` (the softmax of their logits) and a set `S` of joint moves (bit `j` for the joint code
//! `j = sum_a m_a A^a` over the game's `A` moves, five in 2-D and seven in 3-D, agent 0 in the
//! lowest digit),
//!
//! `L = -log P`, `P = sum over J in S of prod_a p_a(J_a)`,
//!
//! and with `q_a[m]` the mass of the joint moves of `S` in which agent `a` plays `m`, the
//! gradient with respect to agent `a`'s logits is `dL/dz_a[m] = p_a[m] - q_a[m] / P`.

use crate::MAX_ACTIONS;

/// One agent's move probabilities: the game's moves first, zeros beyond them.
pub type Probs = [f32; MAX_ACTIONS];

/// The softmax of one row of logits (one per move of the game, at most [`MAX_ACTIONS`]), with
/// zeros after them.
pub fn softmax(logits: &[f32]) -> Probs {
    let top = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut p = [0.0f32; MAX_ACTIONS];
    let mut sum = 0.0;
    for (q, &l) in p.iter_mut().zip(logits) {
        *q = (l - top).exp();
        sum += *q;
    }
    for q in &mut p[..logits.len()] {
        *q /= sum;
    }
    p
}

/// The precision a set loss sums its joint masses in: [`f64`] for a team (its joint products
/// can be small) and for the capacity check, [`f32`] for the teacher's evader term, which has
/// been summed in single precision since the robust runs were trained (kept, so that they
/// reproduce to the byte). The formula is the same.
pub trait Mass:
    Copy + std::ops::Add<Output = Self> + std::ops::Mul<Output = Self> + std::ops::Div<Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// One.
    const ONE: Self;
    /// The smallest total a loss divides by.
    const FLOOR: Self;
    /// A probability in this precision.
    fn of(p: f32) -> Self;
    /// As a gradient's `f32`.
    fn to_f32(self) -> f32;
    /// `-ln(self)` as the loss.
    fn neg_ln(self) -> f64;
    /// The larger of the two.
    fn max(self, other: Self) -> Self;
}

impl Mass for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const FLOOR: Self = 1e-30;
    fn of(p: f32) -> Self {
        p
    }
    fn to_f32(self) -> f32 {
        self
    }
    fn neg_ln(self) -> f64 {
        f64::from(-self.ln())
    }
    fn max(self, other: Self) -> Self {
        f32::max(self, other)
    }
}

impl Mass for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const FLOOR: Self = 1e-30;
    fn of(p: f32) -> Self {
        f64::from(p)
    }
    fn to_f32(self) -> f32 {
        self as f32
    }
    fn neg_ln(self) -> f64 {
        -self.ln()
    }
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
}

/// The set loss of `set` for agents with move probabilities `probs` (`[k]` rows of the game's
/// `actions` moves; `actions ^ k` at most 128, the joint codes a `u128` holds: three agents in
/// 2-D, two in 3-D), summed in precision `M`, and `scale` times its gradient added into the
/// logit gradients of the agents listed in `grads` (`(agent, [actions])`; the other agents'
/// probabilities are held fixed). An empty set gives no loss and no gradient.
pub fn set_loss<M: Mass>(
    probs: &[Probs],
    actions: usize,
    set: u128,
    scale: f32,
    grads: &mut [(usize, &mut [f32])],
) -> f64 {
    if set == 0 {
        return 0.0;
    }
    let k = probs.len();
    // q[a][m]: the mass of the optimal joint moves in which agent a plays m.
    let mut q = vec![[M::ZERO; MAX_ACTIONS]; k];
    let mut total = M::ZERO;
    let mut moves = vec![0usize; k];
    for code in (0..actions.pow(k as u32)).filter(|&j| set >> j & 1 == 1) {
        let (mut c, mut mass) = (code, M::ONE);
        for (a, slot) in moves.iter_mut().enumerate() {
            *slot = c % actions;
            c /= actions;
            mass = mass * M::of(probs[a][*slot]);
        }
        total = total + mass;
        for (qa, &m) in q.iter_mut().zip(&moves) {
            qa[m] = qa[m] + mass;
        }
    }
    let total = total.max(M::FLOOR);
    for (a, d) in grads.iter_mut() {
        for m in 0..actions {
            d[m] += scale * (probs[*a][m] - (q[*a][m] / total).to_f32());
        }
    }
    total.neg_ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gradient against finite differences of the loss, for one agent of a team (the
    /// other held fixed) and for one agent alone.
    #[test]
    fn the_gradient_matches_finite_differences() {
        let other = softmax(&[0.3, -0.2, 1.1, 0.0, -0.7]);
        // Optimal joint moves: (0, 2), (1, 2), (3, 0), (4, 4) as codes a0 + 5 a1.
        let team: u128 = [2 * 5, 1 + 2 * 5, 3, 4 + 4 * 5].iter().fold(0, |s, &j| s | 1 << j);
        let loss = |z: [f32; 5], alone: bool| -> f64 {
            let probs = if alone { vec![softmax(&z)] } else { vec![softmax(&z), other] };
            set_loss::<f64>(&probs, 5, if alone { 0b10110 } else { team }, 1.0, &mut [])
        };
        for alone in [false, true] {
            let z = [0.5f32, -0.1, 0.2, 0.9, -0.4];
            let probs = if alone { vec![softmax(&z)] } else { vec![softmax(&z), other] };
            let mut d = [0.0f32; 5];
            let l = set_loss::<f64>(&probs, 5, if alone { 0b10110 } else { team }, 1.0, &mut [(0, &mut d)]);
            assert!(l > 0.0 && (l - loss(z, alone)).abs() < 1e-6);
            for m in 0..5 {
                let h = 1e-3;
                let (mut up, mut down) = (z, z);
                up[m] += h;
                down[m] -= h;
                let numeric = ((loss(up, alone) - loss(down, alone)) / (2.0 * f64::from(h))) as f32;
                assert!((numeric - d[m]).abs() < 2e-3, "alone {alone}, logit {m}: {numeric} vs {}", d[m]);
            }
        }
        // No optimal move: no loss and no gradient.
        let mut d = [0.0f32; 5];
        assert_eq!(set_loss::<f64>(&[softmax(&[0.0; 5]); 2], 5, 0, 1.0, &mut [(0, &mut d)]), 0.0);
        assert_eq!(d, [0.0; 5]);
    }

    #[test]
    fn a_team_of_three_is_one_joint_set() {
        // Every joint move in which agent 2 plays 4: the loss is agent 2's own -log p_2[4].
        let probs = [
            softmax(&[0.1, 0.2, 0.3, 0.4, 0.5]),
            softmax(&[1.0, 0.0, 0.0, 0.0, 0.0]),
            softmax(&[0.0, 0.0, 0.0, 0.0, 2.0]),
        ];
        let set: u128 = (0..125).filter(|j| j / 25 == 4).fold(0, |s, j| s | 1 << j);
        let l = set_loss::<f64>(&probs, 5, set, 1.0, &mut []);
        let single = set_loss::<f32>(&probs, 5, set, 1.0, &mut []);
        assert!((l - single).abs() < 1e-5, "both precisions give the formula: {l} vs {single}");
        assert!((l + f64::from(probs[2][4]).ln()).abs() < 1e-6, "{l}");
    }
}
