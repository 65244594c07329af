//! The repulsion by FFT-accelerated interpolation (Linderman et al. 2019, FIt-SNE; openTSNE's
//! `fft` method), for many points.
//!
//! The embedding's bounding square is cut into boxes at most [`BOX_WIDTH`] wide (at least
//! [`MIN_BOXES`] a side), each with [`NODES`] x [`NODES`] equispaced interpolation nodes. Every
//! point spreads four charges `[1, y_x, y_y, |y|^2]` onto the nodes of its box with Lagrange
//! weights; the squared Cauchy kernel `1 / (1 + d^2)^2` between all pairs of nodes (a uniform
//! grid, so a convolution) is applied by 2-D FFT; the potentials are interpolated back to the
//! points with the same weights. From the four potentials `phi`:
//! - `sum_j q_ij^2 (y_i - y_j) = y_i phi_1 - (phi_x, phi_y)`, and
//! - `sum_j q_ij = sum_j q_ij^2 (1 + |y_i - y_j|^2) = (1 + |y_i|^2) phi_1 - 2 y_i.(phi_x, phi_y) + phi_|y|^2`,
//!
//! the point itself adding 1 to the second (taken off in `Z`) and nothing to the first.
//! The cost per iteration is `O(n)` plus the FFTs of a grid set by the embedding's extent.
//!
//! Once the embedding is wider than [`MIN_BOXES`] boxes, the boxes are exactly [`BOX_WIDTH`]
//! wide, so the kernel between nodes depends only on the grid's size: its transform is kept in
//! the [`Workspace`] and reused until the size changes, as are the grids themselves (allocating
//! them each iteration cost a tenth of the time in page faults at 100,000 points).
//!
//! Deterministic: the grid is filled a column of boxes at a time (each column's rows belong to
//! its own task, its points added in index order); every other step is per point or per FFT row.

use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Interpolation nodes per box and dimension (openTSNE's `n_interpolation_points`).
pub const NODES: usize = 3;
/// The fewest boxes a side (openTSNE's `min_num_intervals`).
pub const MIN_BOXES: usize = 50;
/// The widest box, in embedding units (openTSNE's `1 / ints_in_interval`).
pub const BOX_WIDTH: f64 = 1.0;

/// Node offsets within a box, as fractions of its width.
const OFFSETS: [f64; NODES] = [0.5 / NODES as f64, 1.5 / NODES as f64, 2.5 / NODES as f64];

/// The first node (in one dimension) of the box of coordinate `x`, and the Lagrange weights of
/// that box's nodes at `x`.
fn weights(x: f64, lo: f64, width: f64, boxes: usize) -> (usize, [f64; NODES]) {
    let u = (x - lo) / width;
    let b = (u.max(0.0).floor() as usize).min(boxes - 1);
    let t = u - b as f64;
    let mut w = [0.0; NODES];
    for k in 0..NODES {
        let mut v = 1.0;
        for j in 0..NODES {
            if j != k {
                v *= (t - OFFSETS[j]) / (OFFSETS[k] - OFFSETS[j]);
            }
        }
        w[k] = v;
    }
    (b * NODES, w)
}

/// The grids of [`repulsion`], kept from one iteration to the next, and the transform of the
/// kernel with the grid size and node spacing it was made for.
#[derive(Default)]
pub(super) struct Workspace {
    kernel: Vec<Complex<f64>>,
    kernel_for: Option<(usize, u64)>,
    grid: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

/// Rows, then a transpose, then rows: the transposed 2-D transform of a square `size x size`
/// grid, left in `data` (`scratch` is the transpose's other grid). Applying it to a transposed
/// spectrum with the inverse plan gives the grid back in its own orientation, so convolutions
/// never transpose back.
///
/// Only the first `from` rows of the input are transformed in the first pass (the rest must be
/// zeros, whose transform is zeros: the zero padding of the charges), and only the first `to`
/// rows of the output are computed (the rest are left unfinished: the padding of the
/// potentials, which is never read).
fn fft2(
    data: &mut Vec<Complex<f64>>,
    scratch: &mut Vec<Complex<f64>>,
    size: usize,
    plan: &Arc<dyn Fft<f64>>,
    from: usize,
    to: usize,
) {
    let rows = |data: &mut [Complex<f64>]| {
        data.par_chunks_mut(size).for_each_init(
            || vec![Complex::new(0.0, 0.0); plan.get_inplace_scratch_len()],
            |scratch, row| plan.process_with_scratch(row, scratch),
        );
    };
    rows(&mut data[..from * size]);
    transpose(data, scratch, size);
    std::mem::swap(data, scratch);
    rows(&mut data[..to * size]);
}

/// `to = from^T` for square `size x size` grids, a band of rows of `to` per task, read by tiles
/// that stay in cache (a plain transpose reads one of the grids a cache line per element).
fn transpose(from: &[Complex<f64>], to: &mut Vec<Complex<f64>>, size: usize) {
    const TILE: usize = 32;
    to.resize(size * size, Complex::new(0.0, 0.0));
    to.par_chunks_mut(TILE * size).enumerate().for_each(|(band, rows)| {
        let r0 = band * TILE;
        let height = rows.len() / size;
        for c0 in (0..size).step_by(TILE) {
            for c in c0..(c0 + TILE).min(size) {
                let column = &from[c * size + r0..c * size + r0 + height];
                for (r, &v) in column.iter().enumerate() {
                    rows[r * size + c] = v;
                }
            }
        }
    });
}

thread_local! {
    /// FFT plans, made once per size and thread.
    static PLANNER: std::cell::RefCell<FftPlanner<f64>> = std::cell::RefCell::new(FftPlanner::new());
}

/// The smallest `2^a 3^b 5^c` at least `n`.
fn smooth_at_least(n: usize) -> usize {
    (n..)
        .find(|&v| {
            let mut v = v;
            for p in [2, 3, 5] {
                while v % p == 0 {
                    v /= p;
                }
            }
            v == 1
        })
        .expect("a smooth number exists")
}

/// Every point's `sum_j q_ij^2 (y_i - y_j)` and `Z = sum_{i != j} q_ij`.
pub(super) fn repulsion(y: &[[f64; 2]], work: &mut Workspace) -> (Vec<[f64; 2]>, f64) {
    let n = y.len();
    // Both sums are unchanged by a translation; about the centre of the bounding box, the
    // charges `y` and `|y|^2` stay small, and so does the cancellation in `Z`'s formula.
    let (min, max) = y.iter().fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), p| {
        ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
    });
    let centre = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
    let y: Vec<[f64; 2]> = y.iter().map(|p| [p[0] - centre[0], p[1] - centre[1]]).collect();
    let y = &y[..];
    // The bounding square of the centred points (subtracting a constant keeps the order, so
    // these are their extremes exactly).
    let lo = (min[0] - centre[0]).min(min[1] - centre[1]);
    let hi = (max[0] - centre[0]).max(max[1] - centre[1]);
    let span = (hi - lo).max(1e-9);
    // At least MIN_BOXES boxes, and as wide as possible up to BOX_WIDTH: a narrow embedding is
    // cut into MIN_BOXES, a wide one into boxes exactly BOX_WIDTH wide (the last one may reach
    // past the points).
    let (boxes, width) = if span <= MIN_BOXES as f64 * BOX_WIDTH {
        (MIN_BOXES, span / MIN_BOXES as f64)
    } else {
        ((span / BOX_WIDTH).ceil() as usize, BOX_WIDTH)
    };
    let m = boxes * NODES; // nodes a side
    let h = width / NODES as f64; // node spacing
    let coeffs: Vec<[(usize, [f64; NODES]); 2]> =
        y.par_iter().map(|p| [weights(p[0], lo, width, boxes), weights(p[1], lo, width, boxes)]).collect();

    // Spread the charges, a column of boxes per task: its NODES rows of the grid.
    let mut by_column: Vec<Vec<u32>> = vec![Vec::new(); boxes];
    for (i, c) in coeffs.iter().enumerate() {
        by_column[c[0].0 / NODES].push(i as u32);
    }
    let mut charge = vec![[0.0f64; 4]; m * m];
    charge.par_chunks_mut(NODES * m).zip(&by_column).for_each(|(rows, points)| {
        for &i in points {
            // The column's rows start at its first node, so the point's rows are 0..NODES.
            let [(_, wx), (by, wy)] = coeffs[i as usize];
            let p = y[i as usize];
            let q = [1.0, p[0], p[1], p[0] * p[0] + p[1] * p[1]];
            for a in 0..NODES {
                for b in 0..NODES {
                    let w = wx[a] * wy[b];
                    let cell = &mut rows[a * m + by + b];
                    for c in 0..4 {
                        cell[c] += w * q[c];
                    }
                }
            }
        }
    });

    // The kernel between nodes, on a grid at least twice as wide (the circular embedding of
    // the Toeplitz matrix), rounded up to a size with factors 2, 3 and 5 only: other primes
    // send rustfft to Rader's algorithm, several times slower.
    let size = smooth_at_least(2 * m);
    let (forward, inverse) = PLANNER.with(|p| {
        let mut p = p.borrow_mut();
        (p.plan_fft_forward(size), p.plan_fft_inverse(size))
    });
    // The kernel at every offset of the circular grid (`u` and `u - size` are the same offset).
    // The potentials read (rows and columns below m) only meet offsets below m, so the kernel
    // depends on the size and the spacing alone, not on m.
    if work.kernel_for != Some((size, h.to_bits())) {
        let offset = |u: usize| if u <= size / 2 { u as f64 } else { u as f64 - size as f64 };
        let mut kernel = std::mem::take(&mut work.kernel);
        kernel.clear();
        kernel.resize(size * size, Complex::new(0.0, 0.0));
        kernel.par_chunks_mut(size).enumerate().for_each(|(r, row)| {
            let dx = offset(r) * h;
            for (c, v) in row.iter_mut().enumerate() {
                let dy = offset(c) * h;
                let k = 1.0 / (1.0 + dx * dx + dy * dy);
                *v = Complex::new(k * k, 0.0);
            }
        });
        fft2(&mut kernel, &mut work.scratch, size, &forward, size, size);
        work.kernel = kernel;
        work.kernel_for = Some((size, h.to_bits()));
    }
    let kernel = &work.kernel;
    // Two charges per complex grid (real and imaginary parts): the kernel is real, so the two
    // convolutions do not mix.
    let scale = 1.0 / (size * size) as f64;
    let mut potential = vec![[0.0f64; 4]; m * m];
    for pair in 0..2 {
        let grid = &mut work.grid;
        grid.clear();
        grid.resize(size * size, Complex::new(0.0, 0.0));
        for r in 0..m {
            for c in 0..m {
                let q = charge[r * m + c];
                grid[r * size + c] = Complex::new(q[2 * pair], q[2 * pair + 1]);
            }
        }
        fft2(grid, &mut work.scratch, size, &forward, m, size);
        grid.par_iter_mut().zip(kernel).for_each(|(g, k)| *g *= k);
        fft2(grid, &mut work.scratch, size, &inverse, size, m);
        for r in 0..m {
            for c in 0..m {
                let v = grid[r * size + c] * scale;
                potential[r * m + c][2 * pair] = v.re;
                potential[r * m + c][2 * pair + 1] = v.im;
            }
        }
    }

    // Back to the points.
    let parts: Vec<([f64; 2], f64)> = (0..n)
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            let [(bx, wx), (by, wy)] = coeffs[i];
            let mut phi = [0.0; 4];
            for a in 0..NODES {
                for b in 0..NODES {
                    let w = wx[a] * wy[b];
                    let cell = potential[(bx + a) * m + by + b];
                    for c in 0..4 {
                        phi[c] += w * cell[c];
                    }
                }
            }
            let p = y[i];
            let z =
                (1.0 + p[0] * p[0] + p[1] * p[1]) * phi[0] - 2.0 * (p[0] * phi[1] + p[1] * phi[2]) + phi[3];
            ([p[0] * phi[0] - phi[1], p[1] * phi[0] - phi[2]], z)
        })
        .collect();
    let z = parts.iter().map(|p| p.1).sum::<f64>() - n as f64;
    (parts.into_iter().map(|p| p.0).collect(), z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact sums over every pair.
    fn exact(y: &[[f64; 2]]) -> (Vec<[f64; 2]>, f64) {
        let mut z = 0.0;
        let f = (0..y.len())
            .map(|i| {
                let mut f = [0.0, 0.0];
                for j in (0..y.len()).filter(|&j| j != i) {
                    let dx = [y[i][0] - y[j][0], y[i][1] - y[j][1]];
                    let q = 1.0 / (1.0 + dx[0] * dx[0] + dx[1] * dx[1]);
                    z += q;
                    f[0] += q * q * dx[0];
                    f[1] += q * q * dx[1];
                }
                f
            })
            .collect();
        (f, z)
    }

    #[test]
    fn interpolation_matches_the_exact_sums() {
        // A compact cloud (the minimum 50 boxes) and a spread one (more boxes than that), with
        // clusters and coincident points.
        for spread in [2.0, 80.0] {
            // Five Gaussian blobs (by Box-Muller on a fixed sequence), one point repeated.
            let y: Vec<[f64; 2]> = (0..1500)
                .map(|i| {
                    if i % 97 == 0 {
                        return [0.1 * spread, 0.1 * spread];
                    }
                    let c = (i % 5) as f64;
                    let u = ((i as f64 * 0.618_034).fract() + 1e-9).min(1.0);
                    let v = (i as f64 * 0.414_214).fract();
                    let r = (-2.0 * u.ln()).sqrt() * spread / 20.0;
                    let a = std::f64::consts::TAU * v;
                    [spread * 0.2 * c + r * a.cos(), spread * 0.1 * (c - 2.0).powi(2) + r * a.sin()]
                })
                .collect();
            let (f, z) = repulsion(&y, &mut Workspace::default());
            let (ef, ez) = exact(&y);
            let scale = ef.iter().map(|v| v[0].abs().max(v[1].abs())).fold(0.0, f64::max);
            let worst = f
                .iter()
                .zip(&ef)
                .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
                .fold(0.0, f64::max);
            // openTSNE's grid (3 nodes a box, boxes at most 1 wide) is exact to about 1e-5 when
            // the boxes are small, and to a few percent of the largest force, 1% of Z, when they
            // are 1 wide and the points dense within a box (measured here: 3.9%, 0.4%).
            let (tol_z, tol_f) = if spread < 10.0 { (1e-5, 1e-4) } else { (1e-2, 6e-2) };
            assert!((z - ez).abs() < tol_z * ez, "spread {spread}: Z {z} vs {ez}");
            assert!(worst < tol_f * scale, "spread {spread}: worst force error {}", worst / scale);
        }
    }

    #[test]
    fn the_grid_does_not_depend_on_the_threads() {
        let y: Vec<[f64; 2]> =
            (0..3000).map(|i| [(i as f64 * 0.37).sin() * 30.0, (i as f64 * 0.11).cos() * 20.0]).collect();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let mut work = Workspace::default();
        let (a, za) = repulsion(&y, &mut work);
        // A second call reuses the kernel's transform and the grids: the same result.
        let (again, _) = repulsion(&y, &mut work);
        assert_eq!(a, again);
        let (b, zb) = one.install(|| repulsion(&y, &mut Workspace::default()));
        assert_eq!(za.to_bits(), zb.to_bits());
        assert!(
            a.iter()
                .zip(&b)
                .all(|(p, q)| p[0].to_bits() == q[0].to_bits() && p[1].to_bits() == q[1].to_bits())
        );
    }
}
