//! Straight-through Gumbel-softmax for discrete actions (as in the original MADDPG's discrete
//! tasks): the forward pass emits a hard one-hot action, the backward pass uses the gradient of
//! the soft sample `y = softmax((logits + g) / tau)`, `g` standard Gumbel noise.

use rand::Rng;

/// The index of the largest value (the first on ties).
pub fn argmax(xs: &[f32]) -> usize {
    (0..xs.len()).fold(0, |b, k| if xs[k] > xs[b] { k } else { b })
}

/// Draws `g = -ln(-ln(u))` for each entry of `out`.
pub fn gumbel_noise<R: Rng + ?Sized>(rng: &mut R, out: &mut [f32]) {
    for g in out {
        let u: f32 = rng.random_range(1e-10..1.0);
        *g = -(-u.ln()).ln();
    }
}

/// Forward: from `logits` and `noise` (`[actions]` each) writes the soft sample into `soft`
/// and the one-hot of its argmax into `hard`; returns the argmax.
pub fn forward(logits: &[f32], noise: &[f32], tau: f32, soft: &mut [f32], hard: &mut [f32]) -> usize {
    let mut max = f32::NEG_INFINITY;
    for ((s, &l), &g) in soft.iter_mut().zip(logits).zip(noise) {
        *s = (l + g) / tau;
        max = max.max(*s);
    }
    let mut sum = 0.0;
    for s in soft.iter_mut() {
        *s = (*s - max).exp();
        sum += *s;
    }
    for s in soft.iter_mut() {
        *s /= sum;
    }
    let best = argmax(soft);
    hard.fill(0.0);
    hard[best] = 1.0;
    best
}

/// Backward: the gradient with respect to the logits of a loss whose gradient with respect to
/// the (straight-through) action is `d_action`: `d_logits = y * (d - <d, y>) / tau`.
pub fn backward(soft: &[f32], d_action: &[f32], tau: f32, d_logits: &mut [f32]) {
    let dot: f32 = soft.iter().zip(d_action).map(|(y, d)| y * d).sum();
    for ((o, &y), &d) in d_logits.iter_mut().zip(soft).zip(d_action) {
        *o = y * (d - dot) / tau;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backward_matches_finite_differences_of_the_soft_sample() {
        let logits = [0.3f32, -1.0, 2.0, 0.0, 0.5];
        let noise = [0.1f32, 0.4, -0.2, 0.0, 0.3];
        let w = [1.0f32, -2.0, 0.5, 3.0, -1.0];
        let tau = 1.0;
        let f = |l: &[f32]| {
            let (mut s, mut h) = ([0.0; 5], [0.0; 5]);
            forward(l, &noise, tau, &mut s, &mut h);
            s.iter().zip(&w).map(|(a, b)| f64::from(a * b)).sum::<f64>()
        };
        let (mut s, mut h) = ([0.0; 5], [0.0; 5]);
        let best = forward(&logits, &noise, tau, &mut s, &mut h);
        assert_eq!(best, 2);
        assert_eq!(h, [0.0, 0.0, 1.0, 0.0, 0.0]);
        let mut d = [0.0; 5];
        backward(&s, &w, tau, &mut d);
        for k in 0..5 {
            let (mut p, mut m) = (logits, logits);
            p[k] += 1e-3;
            m[k] -= 1e-3;
            let fd = (f(&p) - f(&m)) / 2e-3;
            assert!((fd - f64::from(d[k])).abs() < 1e-3, "{k}: {fd} vs {}", d[k]);
        }
    }
}
