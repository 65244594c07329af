//! The one matrix product everything is built on: a bounds-checked, safe wrapper over the
//! `gemm` project's single-precision crate (`gemm-f32`); with the count of its floating-point
//! operations and this processor's peak, so that `pursuit bench update` can say how near the
//! update runs to the machine's limit.
//!
//! `gemm` is built with its AVX-512 kernels (the `x86-v4` feature) and chooses between them and
//! its AVX2 + FMA ones at run time, on the first product: [`kernel`] reports the same choice.

use std::sync::atomic::{AtomicU64, Ordering};

/// Floating-point operations (`2 m n k` per product) of every [`matmul`] so far, all threads.
static FLOPS: AtomicU64 = AtomicU64::new(0);

/// Floating-point operations of every [`matmul`] since the program started (a multiply and an
/// add count two). One relaxed atomic add per product: a few hundred per update.
pub fn flops() -> u64 {
    FLOPS.load(Ordering::Relaxed)
}

/// The instruction set `gemm` runs its kernels with on this processor: `"avx512f"`, `"fma"`
/// (AVX2 + FMA) or `"scalar"`, by the same test `gemm` makes (gemm-common's `gemm_def!`).
pub fn kernel() -> &'static str {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return "avx512f";
        }
        if std::arch::is_x86_feature_detected!("fma") {
            return "fma";
        }
    }
    "scalar"
}

/// This processor's single-precision peak, floating-point operations per second on `threads`
/// threads, measured: each thread runs twelve independent chains of fused multiply-adds on the
/// widest vectors the processor has (`pulp` picks AVX-512, AVX2 or scalar at run time, as `gemm`
/// does), for about `seconds`. Twelve chains cover the FMA latency of two ports.
pub fn peak_flops(threads: usize, seconds: f64) -> f64 {
    struct Chains {
        iters: u64,
    }
    impl pulp::WithSimd for Chains {
        type Output = (f32, u64);
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, simd: S) -> (f32, u64) {
            let a = simd.splat_f32s(0.999_999);
            let b = simd.splat_f32s(1e-7);
            let mut acc = [simd.splat_f32s(1.0); 12];
            for _ in 0..self.iters {
                for x in acc.iter_mut() {
                    *x = simd.mul_add_f32s(*x, a, b);
                }
            }
            let lanes = (std::mem::size_of::<S::f32s>() / 4) as u64;
            let total = acc.iter().fold(simd.splat_f32s(0.0), |s, &x| simd.add_f32s(s, x));
            (simd.reduce_sum_f32s(total), self.iters * 12 * lanes * 2)
        }
    }
    let arch = pulp::Arch::new();
    let run = |iters: u64| -> (f64, u64) {
        let t0 = std::time::Instant::now();
        let ops: u64 = std::thread::scope(|scope| {
            let jobs: Vec<_> = (0..threads.max(1))
                .map(|_| scope.spawn(move || std::hint::black_box(arch.dispatch(Chains { iters }))))
                .collect();
            jobs.into_iter().map(|j| j.join().map_or(0, |r| r.1)).sum()
        });
        (t0.elapsed().as_secs_f64(), ops)
    };
    // Calibrate on a short run, then time one of about `seconds`.
    let mut iters = 1 << 16;
    let mut secs = run(iters).0;
    while secs < 0.05 {
        iters *= 4;
        secs = run(iters).0;
    }
    let target = ((iters as f64) * seconds.max(0.05) / secs) as u64;
    let (secs, ops) = run(target.max(iters));
    ops as f64 / secs
}

/// A matrix view into a flat slice: element `(r, c)` is `data[r * row_stride + c * col_stride]`.
///
/// Its fields are private, so a view is only made by the constructors here, and [`matmul`]
/// checks, in arithmetic that cannot overflow, that every element a view reaches lies in its
/// slice before `gemm` reads it.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    /// The elements.
    data: &'a [f32],
    /// Rows.
    rows: usize,
    /// Columns.
    cols: usize,
    /// Distance between rows.
    row_stride: usize,
    /// Distance between columns.
    col_stride: usize,
}

impl<'a> View<'a> {
    /// A row-major `[rows, cols]` matrix.
    pub fn rows(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self { data, rows, cols, row_stride: cols, col_stride: 1 }
    }

    /// The transpose of a row-major `[cols, rows]` matrix, without copying.
    pub fn transposed(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self { data, rows, cols, row_stride: 1, col_stride: rows }
    }

    /// A `[rows, cols]` matrix with rows `row_stride` apart and columns `col_stride` apart
    /// (e.g. some columns of a wider row-major matrix).
    pub fn strided(data: &'a [f32], rows: usize, cols: usize, row_stride: usize, col_stride: usize) -> Self {
        Self { data, rows, cols, row_stride, col_stride }
    }

    /// Rows.
    pub fn n_rows(&self) -> usize {
        self.rows
    }

    /// Columns.
    pub fn n_cols(&self) -> usize {
        self.cols
    }

    /// The transpose, without copying.
    fn t(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
            ..self
        }
    }

    /// Whether every element lies in the slice: the last one,
    /// `(rows - 1) * row_stride + (cols - 1) * col_stride`, is below its length (computed with
    /// checked arithmetic: an overflow does not fit), and strides fit `isize`, as `gemm` takes
    /// them.
    fn fits(&self) -> bool {
        if self.rows == 0 || self.cols == 0 {
            return true;
        }
        let last = (self.rows - 1)
            .checked_mul(self.row_stride)
            .and_then(|r| (self.cols - 1).checked_mul(self.col_stride).and_then(|c| r.checked_add(c)));
        last.is_some_and(|l| l < self.data.len())
            && isize::try_from(self.row_stride).is_ok()
            && isize::try_from(self.col_stride).is_ok()
    }

    fn at(&self, r: usize, c: usize) -> f32 {
        self.data[r * self.row_stride + c * self.col_stride]
    }
}

/// `out[m, n] = (accumulate ? out : 0) + a[m, k] * b[k, n]`, `out` row-major.
///
/// # Panics
/// If the shapes disagree or a view reaches past its slice.
pub fn matmul(out: &mut [f32], a: View<'_>, b: View<'_>, accumulate: bool) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(b.rows, k, "inner dimensions differ");
    assert!(m.checked_mul(n).is_some_and(|mn| out.len() >= mn), "output too small");
    assert!(a.fits() && b.fits(), "a view reaches past its slice");
    if m == 0 || n == 0 {
        return;
    }
    FLOPS.fetch_add((2 * m as u64).saturating_mul(n as u64).saturating_mul(k as u64), Ordering::Relaxed);
    if k == 0 {
        if !accumulate {
            out[..m * n].fill(0.0);
        }
        return;
    }
    // Thin shapes by hand: `gemm` spends most of its time packing for a matrix-vector product
    // (the critic's 128 -> 1 output layer and its gradients), where a plain
    // loop runs at memory speed. Measured on the 3-agent update, these paths and two loops of
    // `mlp.rs` made to vectorise took it from 25 to 21 ms on one thread.
    if n == 1 && a.col_stride == 1 && b.row_stride == 1 {
        // out[r] = a[r, :] . b[:, 0]
        let col = &b.data[..k];
        for r in 0..m {
            let d = dot(&a.data[r * a.row_stride..r * a.row_stride + k], col);
            out[r] = if accumulate { out[r] + d } else { d };
        }
        return;
    }
    if k == 1 && b.col_stride == 1 {
        // out[r, :] = a[r, 0] b[0, :]
        let row = &b.data[..n];
        for (r, o) in out[..m * n].chunks_exact_mut(n).enumerate() {
            let x = a.data[r * a.row_stride];
            for (o, &y) in o.iter_mut().zip(row) {
                *o = if accumulate { *o + x * y } else { x * y };
            }
        }
        return;
    }
    if m == 1 && b.col_stride == 1 {
        // out[0, :] = sum_t a[0, t] b[t, :]
        let o = &mut out[..n];
        if !accumulate {
            o.fill(0.0);
        }
        for t in 0..k {
            let x = a.data[t * a.col_stride];
            for (o, &y) in o.iter_mut().zip(&b.data[t * b.row_stride..t * b.row_stride + n]) {
                *o += x * y;
            }
        }
        return;
    }
    // `gemm`'s kernels prefer a column-major output, so for a row-major one (every product
    // here but a column, `n == 1`) this computes `out^T = b^T a^T` instead: the swap that
    // `gemm::gemm` makes before calling the same single-precision function (gemm 0.19's
    // `gemm.rs`; that facade is not a dependency, see Cargo.toml). Its other normalisations,
    // of negative strides, never apply here.
    let (rows, cols, dst_cs, dst_rs, lhs, rhs) =
        if 1 < n { (n, m, n, 1, b.t(), a.t()) } else { (m, n, 1, n, a, b) };
    // SAFETY: every element `gemm` reads or writes lies inside its slice: the output is
    // `m x n` row-major (`rows x cols` with strides `dst_rs`, `dst_cs`, the same elements)
    // within `out.len() >= m * n` (checked without overflow above); a view `v` of `a` and `b`
    // reaches at most `(v.rows - 1) * v.row_stride + (v.cols - 1) * v.col_stride < len`,
    // checked by `fits` in arithmetic that cannot wrap, and their transposes read the same
    // elements. A view is made only by this module's constructors (its fields are private), so
    // nothing changes it between the check and the call. The slices do not overlap (`out` is
    // borrowed mutably). `fits` checks that the strides fit `isize`; `n <= m * n <= out.len()`
    // does for `dst_cs`.
    #[allow(unsafe_code)]
    unsafe {
        gemm_f32::gemm::f32::get_gemm_fn()(
            rows,
            cols,
            k,
            out.as_mut_ptr(),
            dst_cs as isize,
            dst_rs as isize,
            accumulate,
            lhs.data.as_ptr(),
            lhs.col_stride as isize,
            lhs.row_stride as isize,
            rhs.data.as_ptr(),
            rhs.col_stride as isize,
            rhs.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm_common::Parallelism::None,
        );
    }
}

/// A dot product with eight running sums, so it vectorises.
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for j in 0..8 {
            acc[j] += x[j] * y[j];
        }
    }
    acc.iter().sum::<f32>() + tail
}

/// The naive triple loop, for tests.
pub fn matmul_naive(out: &mut [f32], a: View<'_>, b: View<'_>, accumulate: bool) {
    for i in 0..a.rows {
        for j in 0..b.cols {
            let mut s = if accumulate { out[i * b.cols + j] } else { 0.0 };
            for t in 0..a.cols {
                s += a.at(i, t) * b.at(t, j);
            }
            out[i * b.cols + j] = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn matches_the_naive_product(m in 1usize..20, k in 1usize..20, n in 1usize..20, ta: bool, tb: bool, acc: bool, seed in 0u64..1000) {
            let fill = |len: usize, s: u64| -> Vec<f32> { (0..len).map(|i| (((i as u64 * 2654435761 + s * 97) % 1000) as f32 / 500.0) - 1.0).collect() };
            let a_data = fill(m * k, seed);
            let b_data = fill(k * n, seed + 1);
            let a = if ta { View::transposed(&a_data, m, k) } else { View::rows(&a_data, m, k) };
            let b = if tb { View::transposed(&b_data, k, n) } else { View::rows(&b_data, k, n) };
            let mut x = fill(m * n, seed + 2);
            let mut y = x.clone();
            matmul(&mut x, a, b, acc);
            matmul_naive(&mut y, a, b, acc);
            for (p, q) in x.iter().zip(&y) {
                prop_assert!((p - q).abs() <= 1e-4 * (1.0 + q.abs()), "{p} vs {q}");
            }
        }
    }

    #[test]
    fn thin_shapes_match_the_naive_product() {
        // The hand-written paths: n = 1, k = 1 and m = 1 (both layouts), with and without
        // accumulation.
        for (m, k, n) in [(37, 129, 1), (37, 1, 130), (1, 70, 33), (1, 1, 1), (5, 17, 1), (1, 128, 5)] {
            let a_data: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
            let b_data: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.11).cos()).collect();
            for (a, b) in [
                (View::rows(&a_data, m, k), View::transposed(&b_data, k, n)),
                (View::transposed(&a_data, m, k), View::rows(&b_data, k, n)),
            ] {
                for acc in [false, true] {
                    let mut x: Vec<f32> = (0..m * n).map(|i| i as f32 * 0.01).collect();
                    let mut y = x.clone();
                    matmul(&mut x, a, b, acc);
                    matmul_naive(&mut y, a, b, acc);
                    for (p, q) in x.iter().zip(&y) {
                        assert!((p - q).abs() <= 1e-4 * (1.0 + q.abs()), "{m}x{k}x{n}: {p} vs {q}");
                    }
                }
            }
        }
    }

    /// Strides whose reach overflows a `usize` are refused, not wrapped into the slice (issue
    /// 25, item 6: `(rows - 1) * row_stride` wrapped, and the check passed).
    #[test]
    #[should_panic(expected = "reaches past")]
    fn a_view_whose_reach_overflows_is_refused() {
        let a = [1.0f32; 4];
        let b = [1.0f32; 4];
        let mut out = [0.0f32; 4];
        // (2 - 1) * 2^63 + (2 - 1) * 2^63 wraps to 0 < 4.
        let huge = View::strided(&a, 2, 2, 1 << 63, 1 << 63);
        matmul(&mut out, huge, View::rows(&b, 2, 2), false);
    }

    #[test]
    #[should_panic(expected = "output too small")]
    fn an_output_whose_size_overflows_is_refused() {
        let a = [1.0f32; 4];
        let mut out = [0.0f32; 4];
        matmul(&mut out, View::strided(&a, usize::MAX, 0, 0, 0), View::strided(&a, 0, 3, 0, 0), false);
    }

    #[test]
    #[should_panic(expected = "reaches past")]
    fn a_view_past_its_slice_is_refused() {
        let a = [0.0f32; 5];
        let b = [0.0f32; 6];
        let mut out = [0.0f32; 6];
        matmul(&mut out, View::rows(&a, 2, 3), View::rows(&b, 3, 2), false);
    }
}
