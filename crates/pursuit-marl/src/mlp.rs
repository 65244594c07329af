//! A dense network with ReLU hidden layers: `y = W_L relu(... relu(W_1 x + b_1) ...) + b_L`.
//!
//! Parameters live in one flat vector, layer by layer `[W_1 [out, in] row-major, b_1 [out],
//! W_2, b_2, ...]`, so the optimiser, soft updates and checkpoints treat a network as one slice.
//! A [`Workspace`] holds every activation of a batch and is reused across calls: nothing is
//! allocated per call once it has seen its largest batch.

use crate::linalg::{View, matmul};
use rand::Rng;

/// A multi-layer perceptron: layer sizes and parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    /// All parameters, layer by layer: weights `[out, in]` row-major, then biases `[out]`.
    pub params: Vec<f32>,
}

/// Activations of one batch, kept for the backward pass.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    batch: usize,
    /// `acts[0]` is the input `[batch, sizes[0]]`; `acts[l + 1]` the output of layer `l`.
    acts: Vec<Vec<f32>>,
    /// Gradient buffers per layer input, `[batch, sizes[l]]`.
    deltas: Vec<Vec<f32>>,
}

impl Mlp {
    /// A network with layer sizes `sizes` (input first), initialised as PyTorch's `nn.Linear`:
    /// weights and biases uniform in `+-1/sqrt(fan_in)`.
    pub fn new<R: Rng + ?Sized>(sizes: &[usize], rng: &mut R) -> Self {
        assert!(sizes.len() >= 2 && sizes.iter().all(|&s| s > 0), "at least one layer of positive sizes");
        let mut params = Vec::new();
        for w in sizes.windows(2) {
            let bound = 1.0 / (w[0] as f32).sqrt();
            params.extend((0..w[0] * w[1] + w[1]).map(|_| rng.random_range(-bound..bound)));
        }
        Self { sizes: sizes.to_vec(), params }
    }

    /// A network from its layer sizes and flat parameters, if their number fits the sizes.
    pub fn from_params(sizes: &[usize], params: Vec<f32>) -> Option<Self> {
        let expected: usize = sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        (sizes.len() >= 2 && sizes.iter().all(|&s| s > 0) && params.len() == expected)
            .then(|| Self { sizes: sizes.to_vec(), params })
    }

    /// Layer sizes, input first.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Input width.
    pub fn inputs(&self) -> usize {
        self.sizes[0]
    }

    /// Output width.
    pub fn outputs(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.params.len()
    }

    /// `(weights, biases)` ranges of layer `l` in `params`.
    fn layer(&self, l: usize) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let mut at = 0;
        for w in self.sizes.windows(2).take(l) {
            at += w[0] * w[1] + w[1];
        }
        let (i, o) = (self.sizes[l], self.sizes[l + 1]);
        (at..at + i * o, at + i * o..at + i * o + o)
    }

    fn prepare(&self, ws: &mut Workspace, batch: usize) {
        if ws.acts.len() != self.sizes.len() || ws.batch < batch {
            ws.acts = self.sizes.iter().map(|&s| vec![0.0; s * batch]).collect();
            ws.deltas = self.sizes.iter().map(|&s| vec![0.0; s * batch]).collect();
        }
        ws.batch = ws.batch.max(batch);
    }

    /// Forward pass of `x` (`[batch, inputs]` row-major); returns `[batch, outputs]`, and keeps
    /// the activations in `ws` for [`Mlp::backward`].
    pub fn forward<'w>(&self, x: &[f32], batch: usize, ws: &'w mut Workspace) -> &'w [f32] {
        assert_eq!(x.len(), batch * self.inputs(), "input is [batch, inputs]");
        self.prepare(ws, batch);
        ws.acts[0][..x.len()].copy_from_slice(x);
        let layers = self.sizes.len() - 1;
        for l in 0..layers {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (wr, br) = self.layer(l);
            let (before, after) = ws.acts.split_at_mut(l + 1);
            let input = &before[l][..batch * i]; // [batch, in]
            let out = &mut after[0][..batch * o]; // [batch, out]
            // out = input [batch, in] * W^T [in, out], then the bias (and the ReLU) in one pass.
            // It adds the same two numbers, in one rounding, as accumulating the product onto
            // rows of biases did, so the bits are the same wherever `k` fits one of gemm's depth
            // blocks (every width here; R1's weights checked), without the copy of the bias into
            // every row first (5% of an update in `perf`).
            matmul(out, View::rows(input, batch, i), View::transposed(&self.params[wr], i, o), false);
            let bias = &self.params[br];
            if l + 1 < layers {
                for row in out.chunks_exact_mut(o) {
                    for (v, &b) in row.iter_mut().zip(bias) {
                        *v = (*v + b).max(0.0);
                    }
                }
            } else {
                for row in out.chunks_exact_mut(o) {
                    for (v, &b) in row.iter_mut().zip(bias) {
                        *v += b;
                    }
                }
            }
        }
        &ws.acts[layers][..batch * self.outputs()]
    }

    /// The output `[batch, outputs]` of the last [`Mlp::forward`] with `ws` (of `batch` rows).
    pub fn output<'w>(&self, batch: usize, ws: &'w Workspace) -> &'w [f32] {
        let layers = self.sizes.len() - 1;
        assert!(ws.acts.len() == self.sizes.len() && ws.batch >= batch, "no forward pass of {batch} rows");
        &ws.acts[layers][..batch * self.outputs()]
    }

    /// Backward pass for the batch last given to [`Mlp::forward`] with `ws`: `dy` is the
    /// gradient of the loss with respect to the output (`[batch, outputs]`). Adds the parameter
    /// gradients into `grads` (`[n_params]`) if given, and writes the gradient with respect to
    /// the input columns `cols` into `dx` (`[batch, cols.len()]`) if asked. The actor's update
    /// needs only the critic's gradient with respect to its own 5 action columns, so it skips
    /// the critic's weight gradients and the other 28 input columns.
    pub fn backward(
        &self,
        dy: &[f32],
        batch: usize,
        ws: &mut Workspace,
        mut grads: Option<&mut [f32]>,
        dx: Option<(&mut [f32], std::ops::Range<usize>)>,
    ) {
        assert_eq!(dy.len(), batch * self.outputs(), "dy is [batch, outputs]");
        if let Some(g) = &grads {
            assert_eq!(g.len(), self.n_params(), "one gradient per parameter");
        }
        if let Some((_, cols)) = &dx {
            assert!(cols.start < cols.end && cols.end <= self.inputs(), "dx columns within the inputs");
        }
        let layers = self.sizes.len() - 1;
        ws.deltas[layers][..dy.len()].copy_from_slice(dy);
        let mut dx = dx;
        for l in (0..layers).rev() {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (wr, br) = self.layer(l);
            let (lower, upper) = ws.deltas.split_at_mut(l + 1);
            let delta = &upper[0][..batch * o]; // [batch, out]
            let input = &ws.acts[l][..batch * i]; // [batch, in]
            if let Some(grads) = grads.as_deref_mut() {
                // dW [out, in] += delta^T [out, batch] * input [batch, in]
                matmul(
                    &mut grads[wr.clone()],
                    View::transposed(delta, o, batch),
                    View::rows(input, batch, i),
                    true,
                );
                // db [out] += column sums of delta
                let db = &mut grads[br];
                for row in delta.chunks_exact(o) {
                    for (g, &d) in db.iter_mut().zip(row) {
                        *g += d;
                    }
                }
            }
            if l > 0 {
                // d input [batch, in] = delta [batch, out] * W [out, in], then through the ReLU.
                let prev = &mut lower[l][..batch * i];
                matmul(prev, View::rows(delta, batch, o), View::rows(&self.params[wr], o, i), false);
                for (d, &a) in prev.iter_mut().zip(input) {
                    *d = if a > 0.0 { *d } else { 0.0 };
                }
            } else if let Some((dx, cols)) = dx.take() {
                // dx [batch, cols] = delta [batch, out] * W[:, cols] [out, cols]
                let w = View::strided(&self.params[wr.start + cols.start..wr.end], o, cols.len(), i, 1);
                matmul(&mut dx[..batch * cols.len()], View::rows(delta, batch, o), w, false);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// loss = sum(y * r): its gradient with respect to y is r.
    fn loss(net: &Mlp, x: &[f32], batch: usize, r: &[f32]) -> f64 {
        let mut ws = Workspace::default();
        net.forward(x, batch, &mut ws).iter().zip(r).map(|(&y, &w)| f64::from(y) * f64::from(w)).sum()
    }

    #[test]
    fn gradients_match_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let net = Mlp::new(&[6, 9, 7, 5], &mut rng);
        let batch = 4;
        let x: Vec<f32> = (0..batch * 6).map(|_| rng.random_range(-1.0..1.0)).collect();
        let r: Vec<f32> = (0..batch * 5).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut ws = Workspace::default();
        net.forward(&x, batch, &mut ws);
        let mut grads = vec![0.0; net.n_params()];
        let mut dx = vec![0.0; x.len()];
        net.backward(&r, batch, &mut ws, Some(&mut grads), Some((&mut dx, 0..6)));
        // Without parameter gradients, the same input gradient; for some columns, those columns.
        let mut dx_only = vec![0.0; x.len()];
        net.backward(&r, batch, &mut ws, None, Some((&mut dx_only, 0..6)));
        assert_eq!(dx, dx_only);
        let mut dx_cols = vec![0.0; batch * 2];
        net.backward(&r, batch, &mut ws, None, Some((&mut dx_cols, 3..5)));
        for b in 0..batch {
            assert_eq!(dx_cols[b * 2..b * 2 + 2], dx[b * 6 + 3..b * 6 + 5]);
        }
        let h = 1e-2f32;
        let mut worst = 0.0f64;
        for p in 0..net.n_params() {
            let (mut plus, mut minus) = (net.clone(), net.clone());
            plus.params[p] += h;
            minus.params[p] -= h;
            let fd = (loss(&plus, &x, batch, &r) - loss(&minus, &x, batch, &r)) / (2.0 * f64::from(h));
            worst = worst.max((fd - f64::from(grads[p])).abs() / (1.0 + fd.abs()));
        }
        assert!(worst < 2e-3, "parameter gradients off by {worst}");
        for j in 0..x.len() {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            let fd = (loss(&net, &xp, batch, &r) - loss(&net, &xm, batch, &r)) / (2.0 * f64::from(h));
            assert!((fd - f64::from(dx[j])).abs() < 2e-3 * (1.0 + fd.abs()), "input {j}: {fd} vs {}", dx[j]);
        }
    }

    #[test]
    fn a_workspace_serves_smaller_batches_and_the_same_input_gives_the_same_output() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let net = Mlp::new(&[6, 128, 128, 5], &mut rng);
        assert_eq!(net.n_params(), 6 * 128 + 128 + 128 * 128 + 128 + 128 * 5 + 5);
        let x: Vec<f32> = (0..16 * 6).map(|i| (i as f32).sin()).collect();
        let mut ws = Workspace::default();
        let big = net.forward(&x, 16, &mut ws).to_vec();
        let small = net.forward(&x[..6], 1, &mut ws).to_vec();
        // gemm blocks a batch of 1 differently from a batch of 16, so the last bits may differ;
        // the same batch size always gives the same bits.
        for (a, b) in big[..5].iter().zip(&small) {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
        assert_eq!(net.forward(&x, 16, &mut ws).to_vec(), big);
        assert_eq!(net.forward(&x[..6], 1, &mut Workspace::default()).to_vec(), small);
    }
}
