//! Exact squared Euclidean distance transform on a grid (Felzenszwalb &
//! Huttenlocher, "Distance Transforms of Sampled Functions", 2012): one pass
//! down the columns, one along the rows, each the lower envelope of parabolas.
//! Used by the inflation layer (docs/design.md §4.9) instead of stamping a kernel around
//! every obstacle cell, which is too slow at 0.05 m.
//!
//! The row pass runs in integers: on a binary image every parabola has an
//! integer height, so where two of them cross is a fraction compared by cross
//! multiplication, exactly, with no division on the loop's critical path. The
//! squared distances are exact integers either way, so the result is the one
//! the floating-point envelope gives (a test compares the two).

use rayon::prelude::*;

/// Squared distance given to cells with no source at all (an empty window).
// Small enough that `FAR + q²` keeps sub-cell precision in f64 for windows of
// up to ~10⁴ cells a side.
pub const FAR_CELLS2: f64 = 1e10;

/// [`FAR_CELLS2`] as an integer: with sides ≤ 4096 cells, cross products of
/// heights (≤ 10¹⁰ + 2²⁴) and spans (≤ 2¹³) stay far below 2⁶³.
const FAR_CELLS2_INT: i64 = FAR_CELLS2 as i64;

/// Column gap of a cell with no source in its column.
const NO_SOURCE: u32 = u32::MAX;

/// Reusable buffers, so the transform allocates only when the grid grows.
#[derive(Debug, Clone, Default)]
pub struct Edt {
    column: Vec<i64>,
    hull_idx: Vec<usize>,
    /// Crossing of hull parabola k with the one before: `num / den`, den > 0.
    hull_num: Vec<i64>,
    hull_den: Vec<i64>,
    /// Distance in cells to the nearest source along the column.
    gap: Vec<u32>,
}

impl Edt {
    /// Fills `dist2` (len `w * h`, row-major) with the squared distance, in cells,
    /// from each cell centre to the nearest cell centre where `is_source` holds.
    #[cfg(test)]
    pub fn transform(&mut self, w: usize, h: usize, is_source: &[bool], dist2: &mut [f64]) {
        // A vector of `()` allocates nothing.
        let mut nothing = vec![(); w * h];
        self.transform_then(w, h, is_source, dist2, &mut nothing, |_, _, _| {});
    }

    /// As [`Edt::transform`], then calls `after_row(y, row y of dist2, row y
    /// of extra)` on each row as soon as it is done, on the thread that did it
    /// (so work on the distances shares the row pass's threads and caches).
    /// `extra` has `w * h` elements.
    pub fn transform_then<T: Send>(
        &mut self,
        w: usize,
        h: usize,
        is_source: &[bool],
        dist2: &mut [f64],
        extra: &mut [T],
        after_row: impl Fn(usize, &[f64], &mut [T]) + Sync,
    ) {
        let n = w.max(h);
        self.column.resize(n, 0);
        self.hull_idx.resize(n, 0);
        self.hull_num.resize(n + 1, 0);
        self.hull_den.resize(n + 1, 1);
        // Columns: on a binary image the 1-D transform is the squared distance
        // to the nearest source in the column (FAR without one), two sweeps
        // over whole rows at a time (Meijster et al. 2000, phase 1); row-major
        // and branch-free, unlike the parabola envelope per column.
        let gap = &mut self.gap;
        gap.clear();
        gap.resize(w * h, NO_SOURCE);
        for y in 0..h {
            let (done, rest) = gap.split_at_mut(y * w);
            let row = &mut rest[..w];
            let sources = &is_source[y * w..(y + 1) * w];
            if y == 0 {
                for (g, &s) in row.iter_mut().zip(sources) {
                    *g = if s { 0 } else { NO_SOURCE };
                }
            } else {
                let above = &done[(y - 1) * w..];
                for ((g, &s), &a) in row.iter_mut().zip(sources).zip(above) {
                    *g = if s { 0 } else { a.saturating_add(1) };
                }
            }
        }
        for y in (0..h.saturating_sub(1)).rev() {
            let (head, below) = gap.split_at_mut((y + 1) * w);
            for (g, &b) in head[y * w..].iter_mut().zip(&below[..w]) {
                *g = (*g).min(b.saturating_add(1));
            }
        }
        // Rows, on the column result: independent, so on rayon's threads
        // (each with its own envelope buffers; the result is the same for any
        // thread count).
        if w == 0 {
            return;
        }
        if h * w >= PARALLEL_MIN_CELLS {
            dist2
                .par_chunks_mut(w)
                .zip(self.gap.par_chunks(w))
                .zip(extra.par_chunks_mut(w))
                .enumerate()
                .for_each_init(
                    || RowScratch::new(n),
                    |scratch, (y, ((out, gaps), more))| {
                        scratch.row(gaps, out);
                        after_row(y, out, more);
                    },
                );
        } else {
            let mut scratch = RowScratch {
                column: std::mem::take(&mut self.column),
                hull_idx: std::mem::take(&mut self.hull_idx),
                hull_num: std::mem::take(&mut self.hull_num),
                hull_den: std::mem::take(&mut self.hull_den),
            };
            let rows = dist2.chunks_mut(w).zip(self.gap.chunks(w));
            for (y, ((out, gaps), more)) in rows.zip(extra.chunks_mut(w)).enumerate() {
                scratch.row(gaps, out);
                after_row(y, out, more);
            }
            self.column = scratch.column;
            self.hull_idx = scratch.hull_idx;
            self.hull_num = scratch.hull_num;
            self.hull_den = scratch.hull_den;
        }
    }
}

/// Grids at least this large run their row pass on rayon's threads (a 10 m
/// window at 5 cm has 40 000 cells; rayon's start-up costs a few µs).
const PARALLEL_MIN_CELLS: usize = 10_000;

/// One row's envelope buffers.
struct RowScratch {
    column: Vec<i64>,
    hull_idx: Vec<usize>,
    hull_num: Vec<i64>,
    hull_den: Vec<i64>,
}

impl RowScratch {
    fn new(n: usize) -> Self {
        RowScratch {
            column: vec![0; n],
            hull_idx: vec![0; n],
            hull_num: vec![0; n + 1],
            hull_den: vec![1; n + 1],
        }
    }

    /// The row pass of one row: `gaps` (column distances) into `out`.
    fn row(&mut self, gaps: &[u32], out: &mut [f64]) {
        let w = gaps.len();
        for (f, &g) in self.column[..w].iter_mut().zip(gaps) {
            // Gaps are < 2²⁴ cells (MAX_CELLS_PER_SIDE), so g² is exact.
            *f = if g == NO_SOURCE {
                FAR_CELLS2_INT
            } else {
                i64::from(g) * i64::from(g)
            };
        }
        line(
            &self.column[..w],
            &mut self.hull_idx,
            &mut self.hull_num,
            &mut self.hull_den,
            out,
        );
    }
}

/// 1-D transform of `f` into `out` (same length), `min_p (q − p)² + f[p]`.
fn line(f: &[i64], v: &mut [usize], num: &mut [i64], den: &mut [i64], out: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    // Crossing of the parabolas from p and q (p < q): `(a / b)` with b > 0.
    let crossing = |p: usize, q: usize| {
        let (pi, qi) = (p as i64, q as i64);
        ((f[q] + qi * qi) - (f[p] + pi * pi), 2 * (qi - pi))
    };
    // Hull parabolas v[0..=k]; parabola k owns (crossing k, crossing k + 1],
    // crossing 0 = −∞ and crossing k + 1 = +∞ (not stored).
    let mut k = 0usize;
    v[0] = 0;
    for q in 1..n {
        loop {
            let (a, b) = crossing(v[k], q);
            // s ≤ z[k] ⟺ a / b ≤ num[k] / den[k], both denominators > 0.
            if k > 0 && a * den[k] <= num[k] * b {
                k -= 1;
            } else {
                k += 1;
                v[k] = q;
                num[k] = a;
                den[k] = b;
                break;
            }
        }
    }
    let mut j = 0usize;
    for (q, o) in out.iter_mut().enumerate() {
        let qi = q as i64;
        // z[j + 1] < q ⟺ num < q · den.
        while j < k && num[j + 1] < qi * den[j + 1] {
            j += 1;
        }
        let d = qi - v[j] as i64;
        // ≤ 10¹⁰ + 2²⁴: exact in f64.
        *o = (d * d + f[v[j]]) as f64;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests fail loudly by design

    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The reference: the localization's floating-point transform (the
    /// same lower envelope of parabolas, an independent implementation).
    /// Its stand-in for "no source in the whole grid" is larger; those cells
    /// map to ours.
    fn float_transform(w: usize, h: usize, is_source: &[bool]) -> Vec<f64> {
        crate::localization::distance::squared_distance_cells(w, h, is_source)
            .into_iter()
            .map(|d| if d >= 1e15 { FAR_CELLS2 } else { d })
            .collect()
    }

    #[test]
    fn integer_envelope_equals_the_floating_point_one() {
        // Sparse grids (columns with no source: FAR heights), dense ones,
        // an empty one, thin ones, degenerate ones; the 200 × 200 ones take
        // the parallel row pass. Exact equality of every squared distance.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut edt = Edt::default();
        let mut compared = 0;
        for (w, h, density) in [
            (200, 200, 0.001),
            (200, 200, 0.02),
            (97, 61, 0.3),
            (64, 64, 0.0),
            (1, 50, 0.1),
            (50, 1, 0.1),
            (120, 130, 0.005),
            (5, 0, 0.1),
        ] {
            let source: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
            let mut got = vec![0.0; w * h];
            edt.transform(w, h, &source, &mut got);
            assert_eq!(got, float_transform(w, h, &source), "{w}×{h} at {density}");
            compared += w * h;
        }
        assert!(compared > 100_000);
        // No columns at all: nothing to fill, and no panic.
        edt.transform(0, 5, &[], &mut []);
    }
}
