//! Exact Euclidean distance transform of an occupancy grid (docs/design.md §4.7, for the
//! likelihood field): Felzenszwalb & Huttenlocher, "Distance Transforms of
//! Sampled Functions" (2012): the 1-D transform is the lower envelope of
//! parabolas rooted at the samples, applied to rows then columns.

/// Stand-in for +∞ in the distance transform: finite so that the parabola
/// intersections never compute ∞ − ∞.
const FAR_SQ: f64 = 1e20;

/// 1-D squared distance transform of sampled function `f` (in cells²).
fn edt_1d(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let qf = q as f64;
        loop {
            let vk = v[k] as f64;
            let s = ((f[q] + qf * qf) - (f[v[k]] + vk * vk)) / (2.0 * qf - 2.0 * vk);
            if s <= z[k] && k > 0 {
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
    for (q, o) in out.iter_mut().enumerate() {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let d = qf - v[k] as f64;
        *o = d * d + f[v[k]];
    }
}

/// Exact squared Euclidean distance (in cells²) from every cell to the nearest
/// occupied cell; `FAR_SQ`-ish where there is none.
pub fn squared_distance_cells(width: usize, height: usize, occupied: &[bool]) -> Vec<f64> {
    let n = width.max(height);
    let (mut v, mut z) = (vec![0usize; n + 1], vec![0.0f64; n + 2]);
    let (mut line, mut out) = (vec![0.0f64; n], vec![0.0f64; n]);
    let mut grid: Vec<f64> = occupied
        .iter()
        .map(|&o| if o { 0.0 } else { FAR_SQ })
        .collect();
    for y in 0..height {
        let row = &mut grid[y * width..(y + 1) * width];
        line[..width].copy_from_slice(row);
        edt_1d(&line[..width], &mut out[..width], &mut v, &mut z);
        row.copy_from_slice(&out[..width]);
    }
    for x in 0..width {
        for y in 0..height {
            line[y] = grid[y * width + x];
        }
        edt_1d(&line[..height], &mut out[..height], &mut v, &mut z);
        for y in 0..height {
            grid[y * width + x] = out[y];
        }
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute_force(width: usize, height: usize, occ: &[bool]) -> Vec<f64> {
        let obstacles: Vec<(usize, usize)> = (0..width * height)
            .filter(|&i| occ[i])
            .map(|i| (i % width, i / width))
            .collect();
        (0..width * height)
            .map(|i| {
                let (x, y) = ((i % width) as f64, (i / width) as f64);
                obstacles
                    .iter()
                    .map(|&(ox, oy)| (x - ox as f64).powi(2) + (y - oy as f64).powi(2))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        // Exact EDT: integer squared distances must agree to rounding (1e-9 cells²).
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for trial in 0..20 {
            let (w, h) = (rng.random_range(1..40), rng.random_range(1..40));
            let density = [0.01, 0.05, 0.3][trial % 3];
            let mut occ: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
            occ[0] = true; // at least one obstacle so that brute force is finite
            let fast = squared_distance_cells(w, h, &occ);
            let slow = brute_force(w, h, &occ);
            for (a, b) in fast.iter().zip(&slow) {
                assert!((a - b).abs() < 1e-9, "trial {trial}: {a} vs {b}");
            }
        }
    }
}
