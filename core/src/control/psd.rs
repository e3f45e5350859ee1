//! Scaled-triangle vectorization for clarabel's PSD cone (docs/design.md §8): the upper
//! triangle taken column by column, off-diagonal entries multiplied by √2, so that
//! ⟨svec X, svec Y⟩ = trace(X Y). Clarabel's own helper is private.

use nalgebra::DMatrix;

/// Length of svec for an n×n matrix.
pub const fn svec_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// svec(X): [X00, √2 X01, X11, √2 X02, √2 X12, X22, …] (upper triangle, by column).
/// Reads only the upper triangle.
pub fn svec(x: &DMatrix<f64>) -> Vec<f64> {
    let n = x.nrows().min(x.ncols());
    let mut out = Vec::with_capacity(svec_len(n));
    for j in 0..n {
        for i in 0..=j {
            let scale = if i == j {
                1.0
            } else {
                std::f64::consts::SQRT_2
            };
            out.push(scale * x[(i, j)]);
        }
    }
    out
}

/// Inverse of `svec`: the symmetric n×n matrix. Missing entries (short input) are 0.
pub fn smat(v: &[f64], n: usize) -> DMatrix<f64> {
    let mut x = DMatrix::zeros(n, n);
    let mut idx = 0;
    for j in 0..n {
        for i in 0..=j {
            let value = v.get(idx).copied().unwrap_or(0.0);
            let entry = if i == j {
                value
            } else {
                value / std::f64::consts::SQRT_2
            };
            x[(i, j)] = entry;
            x[(j, i)] = entry;
            idx += 1;
        }
    }
    x
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;

    #[test]
    fn layout_matches_clarabel_example_and_inner_product() {
        // Clarabel's SDP example: rows of -A for a 3×3 cone are
        // X00, √2 X01, X11, √2 X02, √2 X12, X22.
        let x = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 4.0, 2.0, 3.0, 5.0, 4.0, 5.0, 6.0]);
        let s2 = std::f64::consts::SQRT_2;
        assert_eq!(svec(&x), vec![1.0, 2.0 * s2, 3.0, 4.0 * s2, 5.0 * s2, 6.0]);
        // Isometry: ⟨svec X, svec Y⟩ = trace(XY) (1e-12).
        let y = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.5, -1.0, 1.0, 3.0, 0.5, 3.0, -2.0]);
        let dot: f64 = svec(&x).iter().zip(svec(&y)).map(|(a, b)| a * b).sum();
        assert!((dot - (&x * &y).trace()).abs() < 1e-12);
        // Round trip.
        assert!((smat(&svec(&y), 3) - &y).abs().max() < 1e-15);
        assert_eq!(svec_len(9), 45);
    }
}
