//! The sparsity pattern of the MNA matrix, fixed once per circuit.

/// Handle of one matrix entry, handed out while the pattern is built and
/// mapped to its value index by [`MatrixPattern::value_index`]. Entries
/// touching ground share slot 0, whose value is discarded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Slot(pub(crate) usize);

/// Collects the (row, column) entries devices will write, before the pattern is frozen.
#[derive(Debug, Default)]
pub struct PatternBuilder {
    size: usize,
    entries: Vec<(usize, usize)>,
}

impl PatternBuilder {
    /// A builder for `size` unknowns (indices 1..=size; 0 is ground).
    pub fn new(size: usize) -> Self {
        PatternBuilder {
            size,
            entries: Vec::new(),
        }
    }

    /// Number of unknowns.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Requests the entry (row, col) (1-based; 0 is ground and yields the
    /// discarded slot). Requesting an entry twice is allowed: both slots
    /// address the same value.
    pub fn entry(&mut self, row: usize, col: usize) -> Slot {
        debug_assert!(
            row <= self.size && col <= self.size,
            "unknown index out of range"
        );
        if row == 0 || col == 0 {
            return Slot(0);
        }
        self.entries.push((row - 1, col - 1));
        Slot(self.entries.len())
    }

    /// Freezes the pattern (compressed sparse columns, sorted, deduplicated)
    /// and returns the map from provisional slots to value indices.
    pub fn finish(mut self) -> MatrixPattern {
        let n = self.size;
        // Every diagonal is present, so gmin can always be added and the
        // ordering sees a structurally full diagonal where it exists.
        for i in 0..n {
            self.entries.push((i, i));
        }
        let mut order: Vec<usize> = (0..self.entries.len()).collect();
        order.sort_unstable_by_key(|&k| (self.entries[k].1, self.entries[k].0));
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(order.len());
        let mut map = vec![0usize; self.entries.len() + 1];
        let mut last: Option<(usize, usize)> = None;
        for &k in &order {
            let (r, c) = self.entries[k];
            if last != Some((r, c)) {
                row_idx.push(r);
                col_ptr[c + 1] += 1;
                last = Some((r, c));
            }
            map[k + 1] = row_idx.len() - 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let nnz = row_idx.len();
        map[0] = nnz;
        let diag = (0..n)
            .map(|i| {
                let lo = col_ptr[i];
                let hi = col_ptr[i + 1];
                lo + row_idx[lo..hi].binary_search(&i).expect("diagonal present")
            })
            .collect();
        MatrixPattern {
            size: n,
            col_ptr,
            row_idx,
            map,
            nnz,
            diag,
        }
    }
}

/// The frozen pattern: CSC structure and the slot map.
#[derive(Clone, Debug)]
pub struct MatrixPattern {
    size: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    map: Vec<usize>,
    nnz: usize,
    diag: Vec<usize>,
}

impl MatrixPattern {
    /// Number of unknowns (matrix dimension).
    pub fn size(&self) -> usize {
        self.size
    }
    /// Number of structurally non-zero entries.
    pub fn nnz(&self) -> usize {
        self.nnz
    }
    /// Column pointers of the CSC structure.
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }
    /// Row indices of the CSC structure.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
    /// The value index of a slot; ground entries map to the trash index `nnz`.
    #[inline]
    pub fn value_index(&self, s: Slot) -> usize {
        self.map[s.0]
    }
    /// The slot-to-value map (index 0 is the trash slot).
    pub fn slot_map(&self) -> &[usize] {
        &self.map
    }
    /// The value index of diagonal entry `i` (1-based unknown index).
    pub fn diagonal_index(&self, i: usize) -> usize {
        self.diag[i - 1]
    }
    /// A zeroed value array of the right length (nnz plus one trash slot).
    pub fn new_values(&self) -> Vec<f64> {
        vec![0.0; self.nnz + 1]
    }
    /// y += α·A·x for the matrix with `values` on this pattern; `x` and `y`
    /// are indexed by unknown (1-based, index 0 = ground, not read or written).
    pub fn multiply_add(&self, values: &[f64], x: &[f64], y: &mut [f64], alpha: f64) {
        for c in 0..self.size {
            let xc = alpha * x[c + 1];
            if xc != 0.0 {
                for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                    y[self.row_idx[k] + 1] += values[k] * xc;
                }
            }
        }
    }
    /// Value at (row, col), 1-based, for diagnostics and tests.
    pub fn get(&self, values: &[f64], row: usize, col: usize) -> f64 {
        let (r, c) = (row - 1, col - 1);
        let lo = self.col_ptr[c];
        let hi = self.col_ptr[c + 1];
        match self.row_idx[lo..hi].binary_search(&r) {
            Ok(k) => values[lo + k],
            Err(_) => 0.0,
        }
    }
}
