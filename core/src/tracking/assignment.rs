//! Optimal rectangular assignment (Hungarian / Kuhn–Munkres with potentials,
//! O(n²m)), used for track–detection association and for CLEAR MOT matching
//! (docs/design.md §4.6).
//!
//! Hand-written rather than a crate: it is ~50 lines, our matrices are at most
//! a few dozen wide, and we need "forbidden" (gated-out) pairs with the rule
//! below, which the small crates on crates.io do not offer directly.
//!
//! Rule: among all matchings that use only allowed pairs, the solver returns one
//! with the **most pairs**, and among those the **least total cost**. Forbidden
//! pairs are marked with `f64::INFINITY`.

use thiserror::Error;

#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum AssignmentError {
    #[error("cost matrix has {len} entries, expected {rows} × {cols}")]
    DimensionMismatch {
        rows: usize,
        cols: usize,
        len: usize,
    },
    #[error("cost at row {row}, column {col} is NaN or −∞")]
    InvalidCost { row: usize, col: usize },
}

/// Solves the assignment for a row-major `rows × cols` cost matrix. Returns, for
/// each row, the column assigned to it (or `None`).
pub fn solve_assignment(
    rows: usize,
    cols: usize,
    costs: &[f64],
) -> Result<Vec<Option<usize>>, AssignmentError> {
    if costs.len() != rows * cols {
        return Err(AssignmentError::DimensionMismatch {
            rows,
            cols,
            len: costs.len(),
        });
    }
    let mut finite_abs_sum = 0.0;
    for (k, &c) in costs.iter().enumerate() {
        if c.is_nan() || c == f64::NEG_INFINITY {
            return Err(AssignmentError::InvalidCost {
                row: k / cols.max(1),
                col: k % cols.max(1),
            });
        }
        if c.is_finite() {
            finite_abs_sum += c.abs();
        }
    }
    if rows == 0 || cols == 0 {
        return Ok(vec![None; rows]);
    }
    // A forbidden pair costs more than any difference of allowed totals, so the
    // optimum uses as few of them as possible (= as many allowed pairs as possible).
    let big = 1.0 + 2.0 * finite_abs_sum;
    let at = |r: usize, c: usize| {
        let v = costs[r * cols + c];
        if v.is_finite() { v } else { big }
    };
    let mut result = vec![None; rows];
    if rows <= cols {
        for (col, row) in hungarian(rows, cols, at).into_iter().enumerate() {
            if let Some(r) = row
                && costs[r * cols + col].is_finite()
            {
                result[r] = Some(col);
            }
        }
    } else {
        // Transpose so the smaller side is the one being assigned.
        for (row, col) in hungarian(cols, rows, |c, r| at(r, c))
            .into_iter()
            .enumerate()
        {
            if let Some(c) = col
                && costs[row * cols + c].is_finite()
            {
                result[row] = Some(c);
            }
        }
    }
    Ok(result)
}

/// Kuhn–Munkres with row/column potentials for `n ≤ m` and finite costs
/// `a(i, j)`. Returns, for each column, the row assigned to it.
fn hungarian(n: usize, m: usize, a: impl Fn(usize, usize) -> f64) -> Vec<Option<usize>> {
    // 1-based indices, column 0 is the virtual start column.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut p = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if !used[j] {
                    let cur = a(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            // Costs are finite and n ≤ m, so some unused column always exists
            // and j1 ≥ 1 here; guard anyway rather than loop forever.
            if j1 == 0 {
                break;
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    (1..=m).map(|j| p[j].checked_sub(1)).collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Exhaustive reference: (most pairs, then least cost) over all partial
    /// injective maps rows → allowed columns.
    fn brute_force(rows: usize, cols: usize, costs: &[f64]) -> (usize, f64) {
        fn rec(
            r: usize,
            rows: usize,
            cols: usize,
            costs: &[f64],
            used: &mut Vec<bool>,
            acc: (usize, f64),
            best: &mut (usize, f64),
        ) {
            if r == rows {
                if acc.0 > best.0 || (acc.0 == best.0 && acc.1 < best.1) {
                    *best = acc;
                }
                return;
            }
            rec(r + 1, rows, cols, costs, used, acc, best);
            for c in 0..cols {
                let v = costs[r * cols + c];
                if !used[c] && v.is_finite() {
                    used[c] = true;
                    rec(r + 1, rows, cols, costs, used, (acc.0 + 1, acc.1 + v), best);
                    used[c] = false;
                }
            }
        }
        let mut best = (0, 0.0);
        rec(
            0,
            rows,
            cols,
            costs,
            &mut vec![false; cols],
            (0, 0.0),
            &mut best,
        );
        best
    }

    fn summarise(cols: usize, costs: &[f64], sol: &[Option<usize>]) -> (usize, f64) {
        let mut seen = vec![false; cols];
        let mut total = (0, 0.0);
        for (r, c) in sol.iter().enumerate() {
            if let Some(c) = *c {
                assert!(!seen[c], "column {c} used twice");
                seen[c] = true;
                total.0 += 1;
                total.1 += costs[r * cols + c];
            }
        }
        total
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// Hungarian result equals brute force on random matrices up to 6 × 6,
        /// with ~30 % forbidden pairs and negative costs. Tolerance 1e-9 on totals.
        #[test]
        fn matches_brute_force(
            rows in 0usize..=6,
            cols in 0usize..=6,
            raw in proptest::collection::vec((-5.0f64..20.0, 0u8..10), 36),
        ) {
            let costs: Vec<f64> = raw.iter().take(rows * cols)
                .map(|&(c, f)| if f < 3 { f64::INFINITY } else { c })
                .collect();
            let sol = solve_assignment(rows, cols, &costs).unwrap();
            prop_assert_eq!(sol.len(), rows);
            let got = summarise(cols, &costs, &sol);
            let want = brute_force(rows, cols, &costs);
            prop_assert_eq!(got.0, want.0);
            prop_assert!((got.1 - want.1).abs() < 1e-9, "{} vs {}", got.1, want.1);
        }
    }

    #[test]
    fn classic_three_by_three() {
        // Known optimum 5: (0,1)=1, (1,0)=2, (2,2)=2.
        let costs = [4.0, 1.0, 3.0, 2.0, 0.0, 5.0, 3.0, 2.0, 2.0];
        let sol = solve_assignment(3, 3, &costs).unwrap();
        assert_eq!(sol, vec![Some(1), Some(0), Some(2)]);
    }

    #[test]
    fn prefers_more_pairs_over_lower_cost() {
        // Row 0 alone on column 0 costs 1; two pairs cost 10 + 10 but match both rows.
        let inf = f64::INFINITY;
        let costs = [1.0, 10.0, 10.0, inf];
        let sol = solve_assignment(2, 2, &costs).unwrap();
        assert_eq!(sol, vec![Some(1), Some(0)]);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(matches!(
            solve_assignment(2, 2, &[1.0, 2.0, 3.0]),
            Err(AssignmentError::DimensionMismatch { .. })
        ));
        assert_eq!(
            solve_assignment(1, 2, &[1.0, f64::NAN]),
            Err(AssignmentError::InvalidCost { row: 0, col: 1 })
        );
        assert_eq!(solve_assignment(2, 0, &[]).unwrap(), vec![None, None]);
    }
}
