//! The `k` nearest neighbours of every row of a feature matrix (squared Euclidean distances),
//! for t-SNE's affinities: exact up to [`EXACT_MAX_ROWS`] rows (distinct rows, for rows of
//! bits), by random-projection trees above.
//!
//! Exact: blocks of rows against every row by one matrix product each
//! (`|x - y|^2 = |x|^2 - 2 x.y + |y|^2`), `O(n^2 d)`.
//!
//! Approximate (Annoy's method, which openTSNE uses for the same purpose): a forest of trees,
//! each splitting its rows by the hyperplane halfway between two of them drawn at random, down
//! to leaves of at most [`LEAF_ROWS`] rows. A row's candidates are the rows that share a leaf
//! with it in any tree; the `k` nearest candidates are kept. The game features are one-hot and
//! mostly zeros, so a row's products with its candidates go through its nonzero entries only.
//! The trees are seeded; the result does not depend on the number of threads.
//!
//! Rows whose every entry is 0 or 1 (the paper's sequence features) are first packed into bits
//! ([`Bits`]): their squared distance is the number of bits that differ, one `popcount` per 64
//! columns instead of 64 products, and exact in integers. The distances are then small
//! integers, so a row's `k` nearest come from a histogram of its distances instead of a sort.
//! Both paths give the same neighbours (the distances are integers either way). Such rows
//! also repeat (games that went the same way): their neighbours are exact whenever at most
//! [`EXACT_MAX_ROWS`] of them are distinct, however many rows there are, since only the
//! distinct rows are compared (100,000 greedy games have 12,758).

use crate::sparse::Csr;
use ndarray::{ArrayView2, s};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rayon::prelude::*;

/// Above this many rows (distinct rows, for rows of bits) the neighbours are approximate.
pub const EXACT_MAX_ROWS: usize = 20_000;

/// The most rows of a leaf of a random-projection tree (at least `k + 1` are kept).
pub const LEAF_ROWS: usize = 128;

/// A row's neighbours: `(squared distance, row)`, nearest first, ties by row.
pub type Neighbours = Vec<(f64, u32)>;

fn by_distance(a: &(f64, u32), b: &(f64, u32)) -> std::cmp::Ordering {
    a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
}

/// Keeps the `k` nearest of `all`, sorted.
fn keep_nearest(mut all: Neighbours, k: usize) -> Neighbours {
    if all.len() > k {
        all.select_nth_unstable_by(k, by_distance);
        all.truncate(k);
        // A row's candidates can be every row: keep only the k.
        all.shrink_to_fit();
    }
    all.sort_by(by_distance);
    all
}

/// The `k` nearest other rows of every row (`k < rows`): exact up to [`EXACT_MAX_ROWS`] rows,
/// or distinct rows when every entry is 0 or 1; else from `trees` random-projection trees
/// seeded by `seed`.
pub fn nearest(data: ArrayView2<'_, f64>, k: usize, trees: usize, seed: u64) -> Vec<Neighbours> {
    match Bits::of(data) {
        Some(bits) => {
            let distinct = Distinct::of(&bits);
            if distinct.len() <= EXACT_MAX_ROWS {
                exact_bits(&distinct, k)
            } else {
                approximate(data, k, trees, seed, Some(&bits))
            }
        }
        None if data.nrows() <= EXACT_MAX_ROWS => exact(data, k),
        None => approximate(data, k, trees, seed, None),
    }
}

/// Rows of zeros and ones, 64 columns to a word.
pub struct Bits {
    words: usize,
    columns: usize,
    bits: Vec<u64>,
}

impl Bits {
    /// The rows as bits, or `None` if an entry is neither 0 nor 1.
    pub fn of(data: ArrayView2<'_, f64>) -> Option<Bits> {
        let (n, columns) = data.dim();
        let words = columns.div_ceil(64).max(1);
        let mut bits = vec![0u64; n * words];
        for (row, out) in data.outer_iter().zip(bits.chunks_mut(words)) {
            for (j, &v) in row.iter().enumerate() {
                if v == 1.0 {
                    out[j / 64] |= 1 << (j % 64);
                } else if v != 0.0 {
                    return None;
                }
            }
        }
        Some(Bits { words, columns, bits })
    }

    fn rows(&self) -> usize {
        self.bits.len() / self.words
    }

    fn row(&self, i: usize) -> &[u64] {
        &self.bits[i * self.words..(i + 1) * self.words]
    }

    /// `|x_i - x_j|^2`: the bits that differ.
    fn distance(&self, i: usize, j: usize) -> u32 {
        differing(self.row(i), self.row(j))
    }

    /// `x_i . x_j`: the bits both have.
    fn dot(&self, i: usize, j: usize) -> u32 {
        self.row(i).iter().zip(self.row(j)).map(|(a, b)| (a & b).count_ones()).sum()
    }

    /// The distance from row `i` to every row, compiled for the widest instructions the
    /// processor has (`pulp` picks them at run time, as in `pursuit_marl::linalg`): the
    /// default x86-64 target has no `popcnt` and counts bits in a dozen instructions.
    pub(crate) fn distances(&self, i: usize, out: &mut [u32]) {
        struct Row<'a> {
            bits: &'a Bits,
            i: usize,
            out: &'a mut [u32],
        }
        impl pulp::WithSimd for Row<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) {
                let own = self.bits.row(self.i);
                for (d, row) in self.out.iter_mut().zip(self.bits.bits.chunks_exact(self.bits.words)) {
                    *d = differing(own, row);
                }
            }
        }
        pulp::Arch::new().dispatch(Row { bits: self, i, out });
    }
}

/// The bits that differ between two rows of bits; inlined, so that it takes the instructions of
/// its caller ([`Bits::distances`] runs with `popcnt`).
#[inline(always)]
fn differing(a: &[u64], b: &[u64]) -> u32 {
    a.iter().zip(b).map(|(a, b)| (a ^ b).count_ones()).sum()
}

/// Rows of bits, each distinct one once, and the rows equal to each.
struct Distinct {
    /// The distinct rows, in the order they first occur.
    rows: Bits,
    /// The rows equal to each distinct row, ascending.
    members: Vec<Vec<u32>>,
    /// The distinct row of every row.
    of_row: Vec<usize>,
}

impl Distinct {
    /// Groups the equal rows of `bits`.
    fn of(bits: &Bits) -> Distinct {
        let (first, of_row) = crate::distinct::group_equal((0..bits.rows()).map(|i| bits.row(i)));
        let words = first.iter().flat_map(|&i| bits.row(i)).copied().collect();
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); first.len()];
        for (i, &g) in of_row.iter().enumerate() {
            members[g].push(i as u32);
        }
        Distinct { rows: Bits { words: bits.words, columns: bits.columns, bits: words }, members, of_row }
    }

    /// How many distinct rows there are.
    fn len(&self) -> usize {
        self.members.len()
    }
}

/// Exact neighbours of rows of bits, through their distinct rows (the game features repeat:
/// 100,000 greedy games have 12,758 distinct rows). For each distinct row: its distance to
/// every distinct row, a histogram of them counting each row as often as it occurs, and from
/// it the `k + 1` nearest rows, itself included, ties by row. A row's `k` nearest others are
/// the first `k` of its distinct row's list without itself: the same as [`exact`] on every row.
fn exact_bits(distinct: &Distinct, k: usize) -> Vec<Neighbours> {
    let Distinct { rows, members, of_row } = distinct;
    let (d, n) = (members.len(), of_row.len());
    let want = (k + 1).min(n);
    let lists: Vec<Neighbours> = (0..d)
        .into_par_iter()
        .with_min_len(16)
        .map_init(
            || (vec![0u32; d], vec![0usize; rows.columns + 1]),
            |(dist, counts), g| {
                rows.distances(g, dist);
                counts.iter_mut().for_each(|c| *c = 0);
                for (h, &e) in dist.iter().enumerate() {
                    counts[e as usize] += members[h].len();
                }
                // The distance of the want-th nearest, and how many at it are kept.
                let (mut below, mut at) = (0usize, 0usize);
                while below + counts[at] < want {
                    below += counts[at];
                    at += 1;
                }
                let mut out: Neighbours = Vec::with_capacity(want);
                let mut tied: Vec<u32> = Vec::new();
                for (h, &e) in dist.iter().enumerate() {
                    let e = e as usize;
                    if e < at {
                        out.extend(members[h].iter().map(|&j| (e as f64, j)));
                    } else if e == at {
                        tied.extend_from_slice(&members[h]);
                    }
                }
                tied.sort_unstable();
                out.extend(tied[..want - below].iter().map(|&j| (at as f64, j)));
                out.sort_by(by_distance);
                out
            },
        )
        .collect();
    (0..n)
        .into_par_iter()
        .map(|i| lists[of_row[i]].iter().filter(|&&(_, j)| j as usize != i).take(k).copied().collect())
        .collect()
}

/// The trees [`nearest`] grows for `rows` rows (openTSNE's count for Annoy:
/// `5 + sqrt(rows) / 20`).
pub fn default_trees(rows: usize) -> usize {
    5 + ((rows as f64).sqrt() / 20.0).round() as usize
}

/// Exact neighbours by blocks of matrix products.
pub fn exact(data: ArrayView2<'_, f64>, k: usize) -> Vec<Neighbours> {
    let n = data.nrows();
    let norms: Vec<f64> = data.outer_iter().map(|r| r.dot(&r)).collect();
    // Rows per block: the block's products with every row take `rows * n` doubles.
    let rows = ((4 << 20) / n.max(1)).clamp(1, 256);
    let blocks: Vec<usize> = (0..n).step_by(rows).collect();
    blocks
        .par_iter()
        .flat_map_iter(|&lo| {
            let hi = (lo + rows).min(n);
            let products = data.slice(s![lo..hi, ..]).dot(&data.t()); // [hi - lo, n]
            let norms = &norms;
            (lo..hi).map(move |i| {
                let row = products.row(i - lo);
                let all = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| ((norms[i] + norms[j] - 2.0 * row[j]).max(0.0), j as u32))
                    .collect();
                keep_nearest(all, k)
            })
        })
        .collect()
}

/// Approximate neighbours from a forest of random-projection trees; `bits` is the rows as bits,
/// if they are.
pub fn approximate(
    data: ArrayView2<'_, f64>,
    k: usize,
    trees: usize,
    seed: u64,
    bits: Option<&Bits>,
) -> Vec<Neighbours> {
    let n = data.nrows();
    let data = data.as_standard_layout();
    let norms: Vec<f64> = data.outer_iter().map(|r| r.dot(&r)).collect();
    let sparse = if bits.is_some() { Csr::new(data.ncols()) } else { Csr::of(data.view()) };
    let dot = |i: usize, j: usize| -> f64 {
        match bits {
            Some(bits) => f64::from(bits.dot(i, j)),
            None => sparse.dot_dense(i, data.row(j)),
        }
    };
    let distance = |i: usize, j: usize| -> f64 {
        match bits {
            Some(bits) => f64::from(bits.distance(i, j)),
            None => (norms[i] + norms[j] - 2.0 * dot(i, j)).max(0.0),
        }
    };
    let leaf = LEAF_ROWS.max(k + 1);
    // Every tree: the leaf of each row, as a permutation of the rows cut into leaves.
    let forest: Vec<(Vec<u32>, Vec<u32>, Vec<u32>)> = (0..trees.max(1))
        .into_par_iter()
        .map(|t| {
            let mut rng =
                Xoshiro256PlusPlus::seed_from_u64(seed ^ (t as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            grow(n, leaf, &mut rng, &|i, a, b| {
                // Which side of the hyperplane halfway between rows a and b: the sign of
                // (x_a - x_b).x_i - (|x_a|^2 - |x_b|^2) / 2.
                dot(i, a) - dot(i, b) - (norms[a] - norms[b]) / 2.0
            })
        })
        .collect();
    (0..n)
        .into_par_iter()
        .map_init(
            || vec![u32::MAX; n],
            |seen, i| {
                let mut all: Neighbours = Vec::with_capacity(trees * leaf);
                for (order, start, leaf_of) in &forest {
                    let l = leaf_of[i] as usize;
                    for &j in &order[start[l] as usize..start[l + 1] as usize] {
                        if j as usize == i || seen[j as usize] == i as u32 {
                            continue;
                        }
                        seen[j as usize] = i as u32;
                        all.push((distance(i, j as usize), j));
                    }
                }
                keep_nearest(all, k)
            },
        )
        .collect()
}

/// One random-projection tree over `n` rows: the rows in leaf order, where each leaf starts,
/// and the leaf of each row. `side(i, a, b)` is positive on `a`'s side of the split between
/// rows `a` and `b`. A split that leaves one side empty (coincident rows) cuts the rows in half.
fn grow(
    n: usize,
    leaf: usize,
    rng: &mut impl RngCore,
    side: &dyn Fn(usize, usize, usize) -> f64,
) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut leaves: Vec<(usize, usize)> = Vec::new();
    let mut stack = vec![(0usize, n)];
    while let Some((lo, hi)) = stack.pop() {
        if hi - lo <= leaf {
            leaves.push((lo, hi));
            continue;
        }
        let pick = |rng: &mut dyn RngCore| lo + (rng.next_u64() % (hi - lo) as u64) as usize;
        let a = order[pick(rng)] as usize;
        let mut b = order[pick(rng)] as usize;
        for _ in 0..8 {
            if b != a {
                break;
            }
            b = order[pick(rng)] as usize;
        }
        let part = &mut order[lo..hi];
        let sides: Vec<bool> = part.iter().map(|&i| side(i as usize, a, b) > 0.0).collect();
        let mut left: Vec<u32> = Vec::with_capacity(part.len());
        let mut right: Vec<u32> = Vec::with_capacity(part.len());
        for (&i, &s) in part.iter().zip(&sides) {
            if s { left.push(i) } else { right.push(i) }
        }
        let mid = if left.is_empty() || right.is_empty() {
            part.len() / 2
        } else {
            let mid = left.len();
            part[..mid].copy_from_slice(&left);
            part[mid..].copy_from_slice(&right);
            mid
        };
        stack.push((lo + mid, hi));
        stack.push((lo, lo + mid));
    }
    leaves.sort_unstable();
    let mut start = Vec::with_capacity(leaves.len() + 1);
    let mut leaf_of = vec![0u32; n];
    for (l, &(lo, hi)) in leaves.iter().enumerate() {
        start.push(lo as u32);
        for &i in &order[lo..hi] {
            leaf_of[i as usize] = l as u32;
        }
    }
    start.push(n as u32);
    (order, start, leaf_of)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    /// One-hot rows like the game features: 30 positions of 6 symbols, from a few templates
    /// with random changes, so that there are near neighbours and exact duplicates.
    fn one_hot(n: usize, seed: u64) -> Array2<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let templates: Vec<Vec<usize>> =
            (0..8).map(|_| (0..30).map(|_| (rng.next_u64() % 6) as usize).collect()).collect();
        let mut x = Array2::<f64>::zeros((n, 180));
        for i in 0..n {
            let t = &templates[(rng.next_u64() % 8) as usize];
            for (p, &sym) in t.iter().enumerate() {
                let sym = if rng.next_u64() % 5 == 0 { (rng.next_u64() % 6) as usize } else { sym };
                x[[i, p * 6 + sym]] = 1.0;
            }
        }
        x
    }

    #[test]
    fn the_forest_finds_most_exact_neighbours_and_is_seeded() {
        let x = one_hot(3000, 1);
        let k = 30;
        let want = exact(x.view(), k);
        let bits = Bits::of(x.view()).expect("one-hot rows");
        let got = approximate(x.view(), k, default_trees(3000), 7, Some(&bits));
        // The bits change how distances are computed, not what they are.
        assert_eq!(got, approximate(x.view(), k, default_trees(3000), 7, None));
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        assert_eq!(one.install(|| approximate(x.view(), k, default_trees(3000), 7, Some(&bits))), got);
        // Recall, counted by distance (ties make the row indices arbitrary): a found neighbour
        // is right when it is no farther than the exact k-th.
        let mut right = 0;
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(g.len(), k);
            let kth = w[k - 1].0;
            right += g.iter().filter(|(d, _)| *d <= kth + 1e-9).count();
        }
        let recall = right as f64 / (3000 * k) as f64;
        assert!(recall > 0.9, "recall {recall}");
    }

    #[test]
    fn exact_neighbours_are_the_nearest_by_brute_force() {
        let x = one_hot(200, 3);
        let near = exact(x.view(), 5);
        for (i, row) in near.iter().enumerate() {
            let mut all: Neighbours = (0..200)
                .filter(|&j| j != i)
                .map(|j| ((&x.row(i) - &x.row(j)).mapv(|v| v * v).sum(), j as u32))
                .collect();
            all.sort_by(by_distance);
            assert_eq!(row, &all[..5], "row {i}");
        }
    }

    #[test]
    fn rows_of_bits_give_the_same_exact_neighbours() {
        // 130 columns: three words, the last one partly used.
        let x = one_hot(500, 4).slice(s![.., ..130]).to_owned();
        let bits = Distinct::of(&Bits::of(x.view()).expect("zeros and ones"));
        for k in [1, 7, 40] {
            assert_eq!(exact_bits(&bits, k), exact(x.view(), k), "k = {k}");
        }
        let mut y = x.clone();
        y[[3, 5]] = 0.5;
        assert!(Bits::of(y.view()).is_none(), "an entry of 0.5 is not a bit");
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        assert_eq!(one.install(|| exact_bits(&bits, 7)), exact_bits(&bits, 7));
    }

    /// Rows that repeat more often than `k + 1` times, and fewer times: the list of the
    /// distinct row is shared, and ties at the last distance are broken by row either way.
    #[test]
    fn repeated_rows_give_the_exact_neighbours() {
        // 12 distinct rows, about 50 copies of each, in a shuffled order.
        let templates = one_hot(12, 5);
        let x = Array2::from_shape_fn((600, 180), |(i, j)| templates[[(i * 7 + i / 13) % 12, j]]);
        let distinct = Distinct::of(&Bits::of(x.view()).unwrap());
        assert_eq!(distinct.len(), 12);
        for k in [3, 49, 60, 130] {
            assert_eq!(exact_bits(&distinct, k), exact(x.view(), k), "k = {k}");
        }
    }

    /// Above [`EXACT_MAX_ROWS`] rows, rows of bits with few distinct ones still get exact
    /// neighbours (checked by brute force on every 97th row).
    #[test]
    fn many_rows_with_few_distinct_ones_get_exact_neighbours() {
        let n = EXACT_MAX_ROWS + 5000;
        let templates = one_hot(3000, 8);
        let x = Array2::from_shape_fn((n, 180), |(i, j)| templates[[(i * 31) % 3000, j]]);
        let k = 40;
        let near = nearest(x.view(), k, 1, 0);
        let bits = Bits::of(x.view()).unwrap();
        for i in (0..n).step_by(97) {
            let mut all: Neighbours =
                (0..n).filter(|&j| j != i).map(|j| (f64::from(bits.distance(i, j)), j as u32)).collect();
            all.sort_by(by_distance);
            assert_eq!(near[i], all[..k], "row {i}");
        }
    }

    #[test]
    fn coincident_rows_still_give_leaves_and_k_neighbours() {
        let x = Array2::<f64>::ones((700, 5));
        let got = approximate(x.view(), 10, 3, 1, Bits::of(x.view()).as_ref());
        assert!(got.iter().all(|g| g.len() == 10 && g.iter().all(|(d, _)| *d == 0.0)));
    }
}
