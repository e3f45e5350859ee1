//! The per-pixel stages of ground removal (docs/design.md §4.5) in one pass over blocks
//! of columns, on rayon's threads: level-frame points, the angle image α and
//! its Savitzky–Golay smoothing. Every output pixel of these stages depends
//! only on pixels of its own column (the rotation of its column, the pixel
//! below, the window down the column), so a block of columns is computed
//! without its neighbours and the blocks run in parallel. Each pixel takes
//! the same f32/f64 operations in the same order as the serial
//! [`super::ground`] functions (the reference in the tests), so the result is
//! the same bit for bit whatever the thread count.

use rayon::prelude::*;

use super::ground::{SG5, level_from_sensor};
use super::range_image::RangeImage;

/// Smallest block of columns worth a task of its own.
const MIN_BLOCK_COLS: usize = 64;
/// Blocks per thread: a few, so that a thread that starts late (the other
/// core busy with the simulator or another stage) still gets a share.
const BLOCKS_PER_THREAD: usize = 3;

/// The outputs of the pass, whole images (row-major, `rows × cols`).
#[derive(Debug)]
pub struct ColumnOutputs<'a> {
    /// As [`super::ground::level_points`].
    pub points: &'a mut Vec<[f32; 3]>,
    /// As [`super::ground::angle_image`].
    pub alpha: &'a mut Vec<f32>,
    /// As [`super::ground::smooth_columns`] of `alpha`.
    pub alpha_smooth: &'a mut Vec<f32>,
}

/// One block's share of the images: a run of columns `c0..c0 + width`, one
/// slice per row of each output.
struct Block<'a> {
    c0: usize,
    points: Vec<&'a mut [[f32; 3]]>,
    alpha: Vec<&'a mut [f32]>,
    smooth: Vec<&'a mut [f32]>,
}

/// Level points, α and smoothed α of `image` with the repaired `ranges_m`;
/// `azimuth_trig` is `(sin, cos)` of every column azimuth. The image's
/// shape is assumed validated (`RangeImage::validate`).
pub fn level_alpha_smooth(
    image: &RangeImage,
    ranges_m: &[f32],
    azimuth_trig: &[(f64, f64)],
    out: ColumnOutputs<'_>,
) {
    let (rows, cols) = (image.rows, image.cols);
    let n = rows * cols;
    // Every pixel is written below, so the buffers only need their length.
    out.points.resize(n, [0.0; 3]);
    out.alpha.resize(n, f32::NAN);
    out.alpha_smooth.resize(n, f32::NAN);
    if n == 0 || ranges_m.len() < n || azimuth_trig.len() < cols {
        return;
    }
    let row_trig: Vec<(f64, f64)> = image
        .row_elevation_rad
        .iter()
        .map(|e| e.sin_cos())
        .collect();
    let threads = rayon::current_num_threads();
    let block_count = if threads <= 1 {
        1
    } else {
        (threads * BLOCKS_PER_THREAD)
            .min(cols / MIN_BLOCK_COLS)
            .max(1)
    };
    let bounds: Vec<usize> = (0..=block_count).map(|k| k * cols / block_count).collect();
    let points = split_rows(&mut out.points[..n], cols, &bounds);
    let alpha = split_rows(&mut out.alpha[..n], cols, &bounds);
    let smooth = split_rows(&mut out.alpha_smooth[..n], cols, &bounds);
    let mut blocks: Vec<Block<'_>> = points
        .into_iter()
        .zip(alpha)
        .zip(smooth)
        .zip(bounds.windows(2))
        .map(|(((points, alpha), smooth), w)| Block {
            c0: w[0],
            points,
            alpha,
            smooth,
        })
        .collect();
    let ctx = Context {
        image,
        ranges_m,
        azimuth_trig,
        row_trig: &row_trig,
        rows,
        cols,
    };
    if block_count == 1 {
        // One thread: no rayon region at all.
        blocks.iter_mut().for_each(|b| ctx.run(b));
    } else {
        blocks.par_iter_mut().for_each(|b| ctx.run(b));
    }
}

/// Cuts every row of `image` at `bounds`: piece k of every row, top row
/// first, goes to block k.
fn split_rows<'a, T>(image: &'a mut [T], cols: usize, bounds: &[usize]) -> Vec<Vec<&'a mut [T]>> {
    let rows = image.len() / cols.max(1);
    let mut blocks: Vec<Vec<&'a mut [T]>> = bounds
        .windows(2)
        .map(|_| Vec::with_capacity(rows))
        .collect();
    for row in image.chunks_exact_mut(cols) {
        let mut rest = row;
        for (block, w) in blocks.iter_mut().zip(bounds.windows(2)) {
            let (piece, tail) = std::mem::take(&mut rest).split_at_mut(w[1] - w[0]);
            block.push(piece);
            rest = tail;
        }
    }
    blocks
}

/// What every block reads.
struct Context<'a> {
    image: &'a RangeImage,
    ranges_m: &'a [f32],
    azimuth_trig: &'a [(f64, f64)],
    row_trig: &'a [(f64, f64)],
    rows: usize,
    cols: usize,
}

impl Context<'_> {
    fn run(&self, block: &mut Block<'_>) {
        let width = block.points.first().map_or(0, |r| r.len());
        self.level_points(block, width);
        self.angles(block, width);
        self.smooth(block, width);
    }

    /// As `ground::level_points_with`, for the block's columns.
    fn level_points(&self, block: &mut Block<'_>, width: usize) {
        let (image, cols) = (self.image, self.cols);
        for k in 0..width {
            let c = block.c0 + k;
            let (sa, ca) = self.azimuth_trig[c];
            let m = level_from_sensor(image.col_pitch_rad[c], image.col_roll_rad[c]);
            for (r, (&(se, ce), row)) in self.row_trig.iter().zip(&mut block.points).enumerate() {
                let d = f64::from(self.ranges_m[r * cols + c]);
                if d <= 0.0 {
                    row[k] = [0.0; 3];
                    continue;
                }
                let v = [d * ce * ca, d * ce * sa, d * se];
                let p = |k: usize| m[k][0] * v[0] + m[k][1] * v[1] + m[k][2] * v[2];
                row[k] = [
                    p(0) as f32,
                    p(1) as f32,
                    (p(2) + image.sensor_height_m) as f32,
                ];
            }
        }
    }

    /// As `ground::angle_image`, for the block's columns.
    fn angles(&self, block: &mut Block<'_>, width: usize) {
        let (rows, cols, c0) = (self.rows, self.cols, block.c0);
        let ranges = |r: usize| &self.ranges_m[r * cols + c0..r * cols + c0 + width];
        if rows < 2 {
            block.alpha.iter_mut().for_each(|row| row.fill(f32::NAN));
            return;
        }
        let rho_of = |r: usize, points: &[[f32; 3]], out: &mut Vec<f32>| {
            out.clear();
            out.extend(
                ranges(r)
                    .iter()
                    .zip(points)
                    .map(|(&d, p)| if d > 0.0 { p[0].hypot(p[1]) } else { 0.0 }),
            );
        };
        let (mut rho_here, mut rho_below) = (Vec::with_capacity(width), Vec::with_capacity(width));
        rho_of(0, block.points[0], &mut rho_here);
        for r in 0..rows - 1 {
            let (here, below) = (&block.points[r], &block.points[r + 1]);
            rho_of(r + 1, below, &mut rho_below);
            let (d_here, d_below) = (ranges(r), ranges(r + 1));
            for (k, a) in block.alpha[r].iter_mut().enumerate() {
                *a = if d_here[k] <= 0.0 || d_below[k] <= 0.0 {
                    f32::NAN
                } else {
                    let dz = (here[k][2] - below[k][2]).abs();
                    let drho = (rho_here[k] - rho_below[k]).abs();
                    dz.atan2(drho)
                };
            }
            std::mem::swap(&mut rho_here, &mut rho_below);
        }
        // The bottom row takes the α of the pair above it.
        if let [.., above, last] = &mut block.alpha[..] {
            last.copy_from_slice(above);
        }
    }

    /// As `ground::smooth_columns`, for the block's columns.
    fn smooth(&self, block: &mut Block<'_>, width: usize) {
        let rows = self.rows;
        for (out, alpha) in block.smooth.iter_mut().zip(&block.alpha) {
            out.copy_from_slice(alpha);
        }
        if rows < 5 {
            return;
        }
        for r in 2..rows - 2 {
            let window: [&[f32]; 5] = std::array::from_fn(|k| &*block.alpha[r + k - 2]);
            let out_row = &mut block.smooth[r];
            for (k, o) in out_row.iter_mut().enumerate().take(width) {
                let mut acc = 0.0;
                let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                let mut complete = true;
                for (w, row) in SG5.iter().zip(&window) {
                    let v = row[k];
                    complete &= v.is_finite();
                    acc += w * v;
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
                if complete {
                    *o = (acc / 35.0).clamp(lo, hi);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::ground::{AzimuthTrig, angle_image, level_points, smooth_columns};
    use crate::perception::range_image::repair_small_holes;
    use crate::perception::testscene::Scene;

    fn bits3(v: &[[f32; 3]]) -> Vec<[u32; 3]> {
        v.iter().map(|p| p.map(f32::to_bits)).collect()
    }
    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The serial reference: the three `ground` functions one after another.
    fn serial(image: &RangeImage, ranges: &[f32]) -> (Vec<[f32; 3]>, Vec<f32>, Vec<f32>) {
        let (mut points, mut alpha, mut smooth) = (Vec::new(), Vec::new(), Vec::new());
        level_points(image, ranges, &mut points);
        angle_image(&points, ranges, image.rows, image.cols, &mut alpha);
        smooth_columns(&alpha, image.rows, image.cols, &mut smooth);
        (points, alpha, smooth)
    }

    #[test]
    fn the_column_pass_equals_the_serial_stages_bit_for_bit() {
        // Exact equality (bits, NaN included) with the serial functions in a
        // 1-, 2- and 3-thread pool, on crowded and pitched test scans, with
        // buffers reused from a different scan (stale contents must not leak).
        let mut scans: Vec<RangeImage> = [(24, 9), (3, 1), (40, 5)]
            .iter()
            .map(|&(people, seed)| Scene::crowd(people, seed).render(seed).image)
            .collect();
        // A narrow image (fewer columns than a block) and one with holes.
        let mut narrow = scans[0].clone();
        narrow.cols = 50;
        narrow.ranges_m = (0..narrow.rows)
            .flat_map(|r| scans[0].ranges_m[r * 1800..r * 1800 + 50].to_vec())
            .collect();
        for v in [
            &mut narrow.col_azimuth_rad,
            &mut narrow.col_pitch_rad,
            &mut narrow.col_roll_rad,
        ] {
            v.truncate(50);
        }
        scans.push(narrow);
        let mut holes = scans[1].clone();
        for (i, d) in holes.ranges_m.iter_mut().enumerate() {
            if i % 7 == 3 || i % 11 == 0 {
                *d = 0.0;
            }
        }
        scans.push(holes);
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let (mut points, mut alpha, mut smooth) = (vec![[9.0; 3]; 5], vec![1.0; 7], vec![]);
            let mut trig = AzimuthTrig::default();
            for image in &scans {
                let mut ranges = Vec::new();
                repair_small_holes(&image.ranges_m, image.rows, image.cols, 0.3, &mut ranges);
                let want = serial(image, &ranges);
                pool.install(|| {
                    let t = trig.of(&image.col_azimuth_rad).to_vec();
                    level_alpha_smooth(
                        image,
                        &ranges,
                        &t,
                        ColumnOutputs {
                            points: &mut points,
                            alpha: &mut alpha,
                            alpha_smooth: &mut smooth,
                        },
                    );
                });
                assert_eq!(bits3(&points), bits3(&want.0), "points, {threads} threads");
                assert_eq!(bits(&alpha), bits(&want.1), "alpha, {threads} threads");
                assert_eq!(bits(&smooth), bits(&want.2), "smooth, {threads} threads");
                assert!(want.2.iter().any(|a| a.is_finite()));
            }
        }
    }
}
