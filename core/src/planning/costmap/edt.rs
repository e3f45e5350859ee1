//! Exact squared Euclidean distance transform on a grid (Felzenszwalb &
//! Huttenlocher, "Distance Transforms of Sampled Functions", 2012): one pass
//! down the columns, one along the rows, each the lower envelope of parabolas.
//! Used by the inflation layer (SPEC §4.9) instead of stamping a kernel around
//! every obstacle cell, which is too slow at 0.05 m.

/// Squared distance given to cells with no source at all (an empty window).
// Small enough that `FAR + q²` keeps sub-cell precision in f64 for windows of
// up to ~10⁴ cells a side.
pub const FAR_CELLS2: f64 = 1e10;

/// Reusable buffers, so the transform allocates only when the grid grows.
#[derive(Debug, Clone, Default)]
pub struct Edt {
    column: Vec<f64>,
    out: Vec<f64>,
    hull_idx: Vec<usize>,
    hull_z: Vec<f64>,
    /// Distance in cells to the nearest source along the column.
    gap: Vec<u32>,
}

impl Edt {
    /// Fills `dist2` (len `w * h`, row-major) with the squared distance, in cells,
    /// from each cell centre to the nearest cell centre where `is_source` holds.
    pub fn transform(&mut self, w: usize, h: usize, is_source: &[bool], dist2: &mut [f64]) {
        let n = w.max(h);
        self.column.resize(n, 0.0);
        self.out.resize(n, 0.0);
        self.hull_idx.resize(n, 0);
        self.hull_z.resize(n + 1, 0.0);
        // Columns: on a binary image the 1-D transform is the squared distance
        // to the nearest source in the column (FAR without one), two sweeps
        // over whole rows at a time (Meijster et al. 2000, phase 1); row-major
        // and branch-light, unlike the parabola envelope per column.
        let gap = &mut self.gap;
        gap.clear();
        gap.resize(w * h, u32::MAX);
        for y in 0..h {
            for x in 0..w {
                let k = y * w + x;
                gap[k] = if is_source[k] {
                    0
                } else if y > 0 {
                    gap[k - w].saturating_add(1)
                } else {
                    u32::MAX
                };
            }
        }
        for y in (0..h.saturating_sub(1)).rev() {
            for x in 0..w {
                let k = y * w + x;
                gap[k] = gap[k].min(gap[k + w].saturating_add(1));
            }
        }
        for (d, &g) in dist2.iter_mut().zip(gap.iter()) {
            // Gaps are < 2²⁴ cells (MAX_CELLS_PER_SIDE), so g² is exact in f64.
            *d = if g == u32::MAX {
                FAR_CELLS2
            } else {
                f64::from(g) * f64::from(g)
            };
        }
        // Rows, on the column result.
        for y in 0..h {
            let row = &mut dist2[y * w..(y + 1) * w];
            self.column[..w].copy_from_slice(row);
            self.line(w);
            row.copy_from_slice(&self.out[..w]);
        }
    }

    /// 1-D transform of `self.column[..n]` into `self.out[..n]`.
    fn line(&mut self, n: usize) {
        if n == 0 {
            return;
        }
        let f = &self.column;
        let (v, z) = (&mut self.hull_idx, &mut self.hull_z);
        let mut k = 0usize;
        v[0] = 0;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in 1..n {
            let qf = q as f64;
            loop {
                let p = v[k];
                let pf = p as f64;
                // Where the parabola from q overtakes the one from p.
                let s = ((f[q] + qf * qf) - (f[p] + pf * pf)) / (2.0 * (qf - pf));
                // z[0] = −∞, so k never drops below 0.
                if s <= z[k] {
                    k -= 1;
                } else {
                    k += 1;
                    v[k] = q;
                    z[k] = s;
                    z[k + 1] = f64::INFINITY;
                    break;
                }
            }
        }
        k = 0;
        for q in 0..n {
            let qf = q as f64;
            while z[k + 1] < qf {
                k += 1;
            }
            let d = qf - v[k] as f64;
            self.out[q] = d * d + f[v[k]];
        }
    }
}
