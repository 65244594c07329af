//! Adam (Kingma and Ba), as PyTorch's `torch.optim.Adam` with default betas, gradient-norm
//! clipping as `clip_grad_norm_`, and the soft target update of Eq. 19.

/// Adam's state for one parameter vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Adam {
    /// Learning rate.
    pub lr: f32,
    /// First-moment decay (0.9).
    pub beta1: f32,
    /// Second-moment decay (0.999).
    pub beta2: f32,
    /// Denominator guard (1e-8).
    pub eps: f32,
    /// Steps taken.
    pub t: u64,
    /// First moments.
    pub m: Vec<f32>,
    /// Second moments.
    pub v: Vec<f32>,
}

impl Adam {
    /// Adam with learning rate `lr` for `n` parameters.
    pub fn new(n: usize, lr: f32) -> Self {
        Self { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8, t: 0, m: vec![0.0; n], v: vec![0.0; n] }
    }

    /// One step: `p -= lr * m_hat / (sqrt(v_hat) + eps)`.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(params.len(), self.m.len());
        assert_eq!(grads.len(), self.m.len());
        self.t += 1;
        let t = self.t as i32;
        let (b1, b2) = (self.beta1, self.beta2);
        let c1 = 1.0 - b1.powi(t);
        let c2 = 1.0 - b2.powi(t);
        for (((p, &g), m), v) in params.iter_mut().zip(grads).zip(&mut self.m).zip(&mut self.v) {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            // PyTorch's form: p -= (lr / c1) * m / (sqrt(v) / sqrt(c2) + eps).
            *p -= (self.lr / c1) * *m / ((*v).sqrt() / c2.sqrt() + self.eps);
        }
    }
}

/// Scales `grads` so their L2 norm is at most `max_norm` (as PyTorch: by
/// `max_norm / (norm + 1e-6)` when the norm exceeds it); returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut [f32], max_norm: f32) -> f32 {
    let norm = grads.iter().map(|&g| f64::from(g) * f64::from(g)).sum::<f64>().sqrt() as f32;
    if norm > max_norm {
        let scale = max_norm / (norm + 1e-6);
        for g in grads.iter_mut() {
            *g *= scale;
        }
    }
    norm
}

/// The soft target update of Eq. 19: `target = tau * source + (1 - tau) * target`.
pub fn soft_update(target: &mut [f32], source: &[f32], tau: f32) {
    assert_eq!(target.len(), source.len());
    for (t, &s) in target.iter_mut().zip(source) {
        *t = tau * s + (1.0 - tau) * *t;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_adam_step_moves_each_parameter_by_about_lr_against_its_gradient() {
        let mut p = vec![1.0f32, -2.0, 0.5];
        let mut adam = Adam::new(3, 0.01);
        adam.step(&mut p, &[0.3, -4.0, 0.0]);
        // m_hat = g, v_hat = g^2: the step is lr * g / (|g| + eps).
        assert!((p[0] - (1.0 - 0.01)).abs() < 1e-6);
        assert!((p[1] - (-2.0 + 0.01)).abs() < 1e-6);
        assert_eq!(p[2], 0.5);
    }

    #[test]
    fn adam_follows_its_recurrence_over_steps() {
        // Reference computed in f64 from the recurrence, for three steps of gradients.
        let grads = [[0.5f32, -1.0], [0.25, 2.0], [-0.75, 0.5]];
        let mut p = vec![0.0f32, 0.0];
        let mut adam = Adam::new(2, 0.1);
        let (mut m, mut v, mut q) = ([0.0f64; 2], [0.0f64; 2], [0.0f64; 2]);
        for (t, g) in grads.iter().enumerate() {
            adam.step(&mut p, g);
            let t = t as i32 + 1;
            for i in 0..2 {
                let g = f64::from(g[i]);
                m[i] = 0.9 * m[i] + 0.1 * g;
                v[i] = 0.999 * v[i] + 0.001 * g * g;
                let (mh, vh) = (m[i] / (1.0 - 0.9f64.powi(t)), v[i] / (1.0 - 0.999f64.powi(t)));
                q[i] -= 0.1 * mh / (vh.sqrt() + 1e-8);
            }
        }
        for i in 0..2 {
            assert!((f64::from(p[i]) - q[i]).abs() < 1e-5, "{} vs {}", p[i], q[i]);
        }
    }

    #[test]
    fn clipping_caps_the_norm_and_keeps_the_direction() {
        let mut g = vec![3.0f32, 4.0];
        assert_eq!(clip_grad_norm(&mut g, 0.5), 5.0);
        let norm = (g[0] * g[0] + g[1] * g[1]).sqrt();
        assert!((norm - 0.5).abs() < 1e-5 && (g[0] / g[1] - 0.75).abs() < 1e-6);
        let mut small = vec![0.1f32, 0.1];
        clip_grad_norm(&mut small, 0.5);
        assert_eq!(small, vec![0.1, 0.1]);
    }

    #[test]
    fn soft_update_moves_the_target_by_tau() {
        let mut t = vec![0.0f32, 10.0];
        soft_update(&mut t, &[1.0, 0.0], 0.01);
        assert!((t[0] - 0.01).abs() < 1e-7 && (t[1] - 9.9).abs() < 1e-6);
    }
}
