//! Rows kept by their nonzero entries (compressed sparse rows). The paper's sequence features
//! are one-hot and mostly zeros (about 30 ones in 405 varying columns), so K-means
//! ([`crate::kmeans`]) and the random-projection forest ([`crate::neighbours`]) take their
//! products through a row's nonzeros only.

use ndarray::{ArrayView1, ArrayView2};

/// Rows by their nonzero entries: row `i`'s columns are `index[start[i]..start[i + 1]]`, in
/// increasing order, with their values beside them.
pub(crate) struct Csr {
    columns: usize,
    start: Vec<usize>,
    index: Vec<u32>,
    value: Vec<f64>,
}

impl Csr {
    /// No rows yet, of `columns` columns.
    pub(crate) fn new(columns: usize) -> Self {
        Self { columns, start: vec![0], index: Vec::new(), value: Vec::new() }
    }

    /// Every row of `data`.
    pub(crate) fn of(data: ArrayView2<'_, f64>) -> Self {
        let mut csr = Self::new(data.ncols());
        for row in data.outer_iter() {
            csr.push(row.iter().enumerate().filter(|(_, v)| **v != 0.0).map(|(j, v)| (j as u32, *v)));
        }
        csr
    }

    /// Appends a row from its nonzero entries, `(column, value)` by increasing column.
    pub(crate) fn push(&mut self, entries: impl IntoIterator<Item = (u32, f64)>) {
        for (j, v) in entries {
            self.index.push(j);
            self.value.push(v);
        }
        self.start.push(self.index.len());
    }

    pub(crate) fn rows(&self) -> usize {
        self.start.len() - 1
    }

    pub(crate) fn columns(&self) -> usize {
        self.columns
    }

    /// Row `i`'s nonzero columns and values.
    pub(crate) fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let range = self.start[i]..self.start[i + 1];
        (&self.index[range.clone()], &self.value[range])
    }

    /// `x_i . v` for a vector `v` with every entry.
    pub(crate) fn dot_dense(&self, i: usize, v: ArrayView1<'_, f64>) -> f64 {
        let (index, value) = self.row(i);
        index.iter().zip(value).map(|(&j, &x)| x * v[j as usize]).sum()
    }
}
