//! The repulsion by FFT-accelerated interpolation (Linderman et al. 2019, FIt-SNE; openTSNE's
//! `fft` method), for many points.
//!
//! The embedding's bounding square is cut into boxes at most [`BOX_WIDTH`] wide (at least
//! [`MIN_BOXES`] a side), each with [`NODES`] x [`NODES`] equispaced interpolation nodes. Every
//! point spreads three charges `[1, y_x, y_y]` onto the nodes of its box with Lagrange
//! weights; a kernel between all pairs of nodes (a uniform grid, so a convolution) is applied
//! by 2-D FFT; the potentials are interpolated back to the points with the same weights.
//! - The repulsion, as FIt-SNE: with the squared Cauchy kernel `q^2 = 1 / (1 + d^2)^2`, the
//!   potentials `phi` give `sum_j q_ij^2 (y_i - y_j) = y_i phi_1 - (phi_x, phi_y)`.
//! - The normalisation `Z = sum_{i != j} q_ij`, unlike FIt-SNE, with the Cauchy kernel `q`
//!   itself: `Z` is the charge 1's energy in it, `sum_nodes c (q * c)`, read off the
//!   charge's spectrum by Parseval's identity, so it needs no transform back. FIt-SNE's
//!   `sum_j q_ij^2 (1 + |y_i - y_j|^2)` from four potentials cancels large terms (`|y_i|^2
//!   phi_1` against `phi_|y|^2`), and `q` is smoother than `q^2`: this `Z` is two to three
//!   times nearer the exact one (the tests), and one charge fewer.
//!
//! The grid is transformed in single precision: the charges and potentials are real, their
//! rows go to half spectra and back (`realfft`), and only the columns of frequencies up to
//! half the grid are transformed (the others mirror them). At 100,000 points this took the
//! repulsion from 44 s to 17 s of t-SNE's time; the error it adds is far below the
//! interpolation's (the tests: the worst force is off by the same 3.6% and 10.4% as with the
//! double-precision grid). The cost per iteration is `O(n)` plus the FFTs of a grid set by the
//! embedding's extent.
//!
//! Once the embedding is wider than [`MIN_BOXES`] boxes, the boxes are exactly [`BOX_WIDTH`]
//! wide, so the kernels between nodes depend only on the grid's size: their transforms are
//! kept in the [`Workspace`] and reused until the size changes, as are the grids themselves
//! (allocating them each iteration cost a tenth of the time in page faults at 100,000 points).
//!
//! Deterministic: the grid is filled a column of boxes at a time (each column's rows belong to
//! its own task, its points added in index order); every other step is per point or per FFT row,
//! and `Z`'s parts are added in the order of the columns.

use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Interpolation nodes per box and dimension (openTSNE's `n_interpolation_points`).
pub const NODES: usize = 3;
/// The fewest boxes a side (openTSNE's `min_num_intervals`).
pub const MIN_BOXES: usize = 50;
/// The widest box, in embedding units (openTSNE's `1 / ints_in_interval`).
pub const BOX_WIDTH: f64 = 1.0;
/// The most boxes a side: an embedding wider than this many [`BOX_WIDTH`]s (a t-SNE that
/// diverged; real ones of a million points span a few hundred) gets wider boxes instead of a
/// grid that grows with its square without bound.
pub const MAX_BOXES: usize = 600;

/// The bytes of the grids [`repulsion`] keeps at the most boxes: per node of the `m x m`
/// grid (`m = NODES * MAX_BOXES`), the charges and potentials (3 f32 each), both half spectra
/// (3 complex f32 each, over a padded grid twice as wide) and the kernels' two spectra.
pub const MAX_GRID_BYTES: u64 = {
    let m = (NODES * MAX_BOXES) as u64;
    m * m * (12 + 12 + 2 * 3 * 8 * 2 + 2 * 4 * 2)
};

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

/// Charges a node carries: `1`, `y_x` and `y_y`.
const CHARGES: usize = 3;

type C32 = Complex<f32>;

/// The transforms of one grid size, and the kernels' spectra at its node spacing.
struct Plans {
    size: usize,
    spacing: u64,
    r2c: Arc<dyn RealToComplex<f32>>,
    c2r: Arc<dyn ComplexToReal<f32>>,
    forward: Arc<dyn Fft<f32>>,
    inverse: Arc<dyn Fft<f32>>,
    /// `[size / 2 + 1, size]`: the spectrum of the squared Cauchy kernel `q^2` (real: the
    /// kernel is even), divided by `size^2` so that a forward and an inverse transform need no
    /// other scaling; rows are the column frequency, columns the row frequency.
    squared: Vec<f32>,
    /// The same for the Cauchy kernel `q`, whose product with the charge `1` gives `Z`.
    cauchy: Vec<f32>,
}

/// The grids of [`repulsion`], kept from one iteration to the next (allocating them each
/// iteration cost a tenth of the time in page faults at 100,000 points), and the transforms of
/// the grid size last used.
#[derive(Default)]
pub(super) struct Workspace {
    plans: Option<Plans>,
    /// `[m, m]` charges.
    charge: Vec<[f32; CHARGES]>,
    /// `CHARGES` planes of `[m, size / 2 + 1]`: the rows' half spectra.
    rows: Vec<C32>,
    /// `CHARGES` planes of `[size / 2 + 1, m]`: the same, transposed.
    columns: Vec<C32>,
    /// `[m, m]` potentials.
    potential: Vec<[f32; CHARGES]>,
}

/// `to = from^T` for a `rows x cols` matrix, a band of `to`'s rows per task, read by tiles that
/// stay in cache (a plain transpose reads one of the two a cache line per element).
fn transpose<T: Copy + Send + Sync>(from: &[T], to: &mut [T], rows: usize, cols: usize) {
    const TILE: usize = 32;
    debug_assert_eq!(from.len(), rows * cols);
    debug_assert_eq!(to.len(), rows * cols);
    to.par_chunks_mut(TILE * rows).enumerate().for_each(|(band, out)| {
        let c0 = band * TILE;
        let height = out.len() / rows;
        for r0 in (0..rows).step_by(TILE) {
            for r in r0..(r0 + TILE).min(rows) {
                for (k, &v) in from[r * cols + c0..r * cols + c0 + height].iter().enumerate() {
                    out[k * rows + r] = v;
                }
            }
        }
    });
}

/// The smallest even `2^a 3^b 5^c` at least `n`: real transforms of even length cost half a
/// complex one, and other primes send rustfft to Rader's algorithm, several times slower.
fn even_smooth_at_least(n: usize) -> usize {
    (n.div_ceil(2)..)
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
        * 2
}

impl Plans {
    /// The transforms of `size` and the kernels between nodes `h` apart. The kernels are
    /// tabulated at every offset of the circular grid (`u` and `u - size` are the same offset;
    /// the potentials read only meet offsets below `m`, so `m` itself does not matter) and
    /// transformed in double precision, both at once as the real and imaginary parts of one
    /// grid (their spectra are real, so they do not mix).
    fn new(size: usize, h: f64) -> Self {
        let half = size / 2 + 1;
        let offset = |u: usize| if u <= size / 2 { u as f64 } else { u as f64 - size as f64 };
        let mut grid = vec![Complex::<f64>::new(0.0, 0.0); size * size];
        grid.par_chunks_mut(size).enumerate().for_each(|(r, row)| {
            let dx = offset(r) * h;
            for (c, v) in row.iter_mut().enumerate() {
                let dy = offset(c) * h;
                let q = 1.0 / (1.0 + dx * dx + dy * dy);
                *v = Complex::new(q, q * q);
            }
        });
        let mut planner = FftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(size);
        let rows = |data: &mut [Complex<f64>]| {
            data.par_chunks_mut(size).for_each_init(
                || vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()],
                |scratch, row| fft.process_with_scratch(row, scratch),
            );
        };
        rows(&mut grid);
        let mut columns = vec![Complex::<f64>::new(0.0, 0.0); size * size];
        transpose(&grid, &mut columns, size, size);
        drop(grid);
        // Only the column frequencies up to size / 2 are read (the rest mirror them).
        columns.truncate(half * size);
        rows(&mut columns);
        let scale = 1.0 / (size * size) as f64;
        let cauchy = columns.par_iter().map(|v| (v.re * scale) as f32).collect();
        let squared = columns.par_iter().map(|v| (v.im * scale) as f32).collect();
        let mut real = RealFftPlanner::<f32>::new();
        let mut complex = FftPlanner::<f32>::new();
        Self {
            size,
            spacing: h.to_bits(),
            r2c: real.plan_fft_forward(size),
            c2r: real.plan_fft_inverse(size),
            forward: complex.plan_fft_forward(size),
            inverse: complex.plan_fft_inverse(size),
            squared,
            cauchy,
        }
    }
}

/// Every point's `sum_j q_ij^2 (y_i - y_j)` and `Z = sum_{i != j} q_ij`.
pub(super) fn repulsion(y: &[[f64; 2]], work: &mut Workspace) -> (Vec<[f64; 2]>, f64) {
    let n = y.len();
    // Both sums are unchanged by a translation; about the centre of the bounding box the
    // charges `y` stay small, and so does the cancellation in `y_i phi_1 - (phi_x, phi_y)`.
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
    } else if span <= MAX_BOXES as f64 * BOX_WIDTH {
        ((span / BOX_WIDTH).ceil() as usize, BOX_WIDTH)
    } else {
        (MAX_BOXES, span / MAX_BOXES as f64)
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
    let charge = &mut work.charge;
    charge.clear();
    charge.resize(m * m, [0.0; CHARGES]);
    charge.par_chunks_mut(NODES * m).zip(&by_column).for_each(|(rows, points)| {
        for &i in points {
            // The column's rows start at its first node, so the point's rows are 0..NODES.
            let [(_, wx), (by, wy)] = coeffs[i as usize];
            let p = y[i as usize];
            let q = [1.0, p[0], p[1]];
            for a in 0..NODES {
                for b in 0..NODES {
                    let w = wx[a] * wy[b];
                    let cell = &mut rows[a * m + by + b];
                    for c in 0..CHARGES {
                        cell[c] += (w * q[c]) as f32;
                    }
                }
            }
        }
    });

    // The kernels between nodes act on a grid at least twice as wide, zero-padded: the
    // circular embedding of their Toeplitz matrices, so that a circular convolution is the
    // sum over nodes. The grid is transformed in single precision (FIt-SNE's own choice is
    // double; here single halves the time and the memory, and the unit tests bound the
    // error); the charges and the potentials are real, so their rows are transformed to half
    // spectra and back, and a column is transformed only up to the frequency `size / 2`.
    let size = even_smooth_at_least(2 * m - 1);
    let half = size / 2 + 1;
    if work.plans.as_ref().is_none_or(|p| p.size != size || p.spacing != h.to_bits()) {
        work.plans = Some(Plans::new(size, h));
    }
    let plans = work.plans.as_ref().expect("made above");
    let zero = C32::new(0.0, 0.0);
    // The rows: every charge's row of nodes, zero-padded, to its half spectrum.
    let rows = &mut work.rows;
    rows.resize(CHARGES * m * half, zero);
    let charge = &work.charge;
    rows.par_chunks_mut(half).enumerate().for_each_init(
        || (vec![0.0f32; size], vec![zero; plans.r2c.get_scratch_len()]),
        |(input, scratch), (index, out)| {
            let (c, r) = (index / m, index % m);
            for (v, cell) in input.iter_mut().zip(&charge[r * m..(r + 1) * m]) {
                *v = cell[c];
            }
            input[m..].fill(0.0);
            plans.r2c.process_with_scratch(input, out, scratch).expect("the lengths of the plan");
        },
    );
    let columns = &mut work.columns;
    columns.resize(CHARGES * half * m, zero);
    for c in 0..CHARGES {
        transpose(
            &rows[c * m * half..(c + 1) * m * half],
            &mut columns[c * half * m..(c + 1) * half * m],
            m,
            half,
        );
    }
    // The columns: each zero-padded to its spectrum, multiplied by the kernel's, and back,
    // keeping the m nodes that exist. `Z` is the charge 1's energy in the Cauchy kernel,
    // `sum_nodes c (q * c) = sum_k |C_k|^2 K_k` by Parseval (the half spectrum's columns
    // between 0 and size / 2 stand for their mirror images too); the point itself, `q = 1`,
    // is taken off below.
    let parts: Vec<f64> = columns
        .par_chunks_mut(m)
        .enumerate()
        .map_init(
            || (vec![zero; size], vec![zero; plans.forward.get_inplace_scratch_len()]),
            |(line, scratch), (index, column)| {
                let (c, k) = (index / half, index % half);
                line[..m].copy_from_slice(column);
                line[m..].fill(zero);
                plans.forward.process_with_scratch(line, scratch);
                let mut z = 0.0;
                if c == 0 {
                    let mirrored = if k == 0 || 2 * k == size { 1.0 } else { 2.0 };
                    let cauchy = &plans.cauchy[k * size..(k + 1) * size];
                    let energy: f64 = line
                        .iter()
                        .zip(cauchy)
                        .map(|(v, &q)| f64::from(q) * (f64::from(v.re).powi(2) + f64::from(v.im).powi(2)))
                        .sum();
                    z = mirrored * energy;
                }
                for (v, &q2) in line.iter_mut().zip(&plans.squared[k * size..(k + 1) * size]) {
                    *v *= q2;
                }
                plans.inverse.process_with_scratch(line, scratch);
                column.copy_from_slice(&line[..m]);
                z
            },
        )
        .collect();
    let z = parts.iter().sum::<f64>() - n as f64;
    for c in 0..CHARGES {
        transpose(
            &columns[c * half * m..(c + 1) * half * m],
            &mut rows[c * m * half..(c + 1) * m * half],
            half,
            m,
        );
    }
    // The rows back from their half spectra: the potentials of the m x m nodes.
    let potential = &mut work.potential;
    potential.resize(m * m, [0.0; CHARGES]);
    let rows = &work.rows;
    potential.par_chunks_mut(m).enumerate().for_each_init(
        || (vec![zero; half], vec![0.0f32; size], vec![zero; plans.c2r.get_scratch_len()]),
        |(input, output, scratch), (r, out)| {
            for c in 0..CHARGES {
                input.copy_from_slice(&rows[(c * m + r) * half..(c * m + r + 1) * half]);
                // A real signal's spectrum is real at frequencies 0 and size / 2; single
                // precision leaves a rounding error there, which is not part of it.
                input[0].im = 0.0;
                input[half - 1].im = 0.0;
                plans.c2r.process_with_scratch(input, output, scratch).expect("the lengths of the plan");
                for (cell, &v) in out.iter_mut().zip(output.iter()) {
                    cell[c] = v;
                }
            }
        },
    );
    let potential = &work.potential;

    // Back to the points: `sum_j q_ij^2 (y_i - y_j) = y_i phi_1 - (phi_x, phi_y)`.
    let repel = (0..n)
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            let [(bx, wx), (by, wy)] = coeffs[i];
            let mut phi = [0.0; CHARGES];
            for a in 0..NODES {
                for b in 0..NODES {
                    let w = wx[a] * wy[b];
                    let cell = potential[(bx + a) * m + by + b];
                    for c in 0..CHARGES {
                        phi[c] += w * f64::from(cell[c]);
                    }
                }
            }
            let p = y[i];
            [p[0] * phi[0] - phi[1], p[1] * phi[0] - phi[2]]
        })
        .collect();
    (repel, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An embedding that spread far (a diverged t-SNE) gets wider boxes, not a grid that grows
    /// with its square (issue 25, item 8: the grid was in no estimate and had no bound).
    #[test]
    fn the_grid_stays_within_its_bound_however_wide_the_embedding() {
        let y: Vec<[f64; 2]> = (0..500).map(|i| [(i as f64) * 40.0, ((i * 7) % 500) as f64 * 40.0]).collect();
        let mut work = Workspace::default();
        let (f, z) = repulsion(&y, &mut work);
        assert!(z.is_finite() && f.iter().all(|v| v[0].is_finite() && v[1].is_finite()));
        let m = NODES * MAX_BOXES;
        assert_eq!(work.charge.len(), m * m);
        let held =
            (work.charge.len() + work.potential.len()) * 12 + (work.rows.len() + work.columns.len()) * 8;
        assert!(held as u64 <= MAX_GRID_BYTES, "{held} bytes");
    }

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
        // A compact cloud (the minimum 50 boxes) and spread ones (more boxes than that; 300 is
        // as wide as 100,000 games' embedding), with clusters and coincident points.
        for spread in [2.0, 80.0, 300.0] {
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
            // openTSNE's grid (3 nodes a box, boxes at most 1 wide) is exact to about 1e-5 when
            // the boxes are small, which also bounds what single precision adds; when they are 1
            // wide and the points dense within a box, the largest force is off by a few percent
            // (measured here: 3.6% at a spread of 80, 10.4% at 300, the same as with the
            // double-precision grid and openTSNE's formula for Z) and Z by under 1% (0.19%,
            // 0.95%; 0.51% and 2.5% by openTSNE's formula).
            let (tol_z, tol_f) = match spread {
                s if s < 10.0 => (1e-6, 2e-5),
                s if s < 100.0 => (4e-3, 5e-2),
                _ => (2e-2, 0.12),
            };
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
