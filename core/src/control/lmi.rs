//! The LMI of docs/design.md §4.2 as a clarabel SDP (feature `lmi`). Decision vector
//! x = [P upper triangle (10), L (4), S upper triangle (15)]; minimize trace(S) s.t.
//!   [[S, C_p P + D_p L], [(C_p P + D_p L)ᵀ, P]] ⪰ 0                         (9×9)
//!   per mode, form `Schur`:   [[P − I, A P + B L], [(A P + B L)ᵀ, P]] ⪰ 0    (8×8)
//!   or form `Expanded`: [[P − APAᵀ − ALᵀBᵀ − BLAᵀ − I, BL], [LᵀBᵀ, P]] ⪰ 0.
//! The strict inequalities of the paper are met by the identity term (P − A_cl P A_clᵀ ⪰ I).
//! Each cone is affine in x, so its clarabel rows are built by evaluating the
//! block matrix at x = 0 and at each unit vector (exact for an affine map).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, Matrix4, RowVector4};

use super::h2::{
    DesignError, H2Design, Weights, certifies, check_models, closed_loop_spectral_radius,
};
use super::psd::{svec, svec_len};
use crate::model::{DiscreteModel, DiscreteModels};

/// Which of the two equivalent per-mode LMIs of docs/design.md §4.2 to impose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LmiForm {
    Schur,
    Expanded,
}

/// Raw LMI optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct LmiSolution {
    pub p: Matrix4<f64>,
    /// u = +K x.
    pub k: [f64; 4],
    /// Optimal trace(S).
    pub trace: f64,
}

const N_P: usize = 10;
const N_L: usize = 4;
const N_S: usize = 15;
const N_X: usize = N_P + N_L + N_S;

fn sym_from(v: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut idx = 0;
    for j in 0..n {
        for i in 0..=j {
            m[(i, j)] = v[idx];
            m[(j, i)] = v[idx];
            idx += 1;
        }
    }
    m
}

fn block2(tl: &DMatrix<f64>, tr: &DMatrix<f64>, br: &DMatrix<f64>) -> DMatrix<f64> {
    let (n1, n2) = (tl.nrows(), br.nrows());
    let mut m = DMatrix::zeros(n1 + n2, n1 + n2);
    m.view_mut((0, 0), (n1, n1)).copy_from(tl);
    m.view_mut((0, n1), (n1, n2)).copy_from(tr);
    m.view_mut((n1, 0), (n2, n1)).copy_from(&tr.transpose());
    m.view_mut((n1, n1), (n2, n2)).copy_from(br);
    m
}

/// The LMI blocks at decision vector x (affine in x).
fn blocks(
    x: &[f64],
    modes: &[&DiscreteModel],
    weights: &Weights,
    form: LmiForm,
) -> Vec<DMatrix<f64>> {
    let p = sym_from(&x[..N_P], 4);
    let l = DMatrix::from_row_slice(1, 4, &x[N_P..N_P + N_L]);
    let s = sym_from(&x[N_P + N_L..], 5);
    let mut cp = DMatrix::zeros(5, 4);
    for i in 0..4 {
        cp[(i, i)] = weights.q_diag[i].sqrt();
    }
    let mut dp = DMatrix::zeros(5, 1);
    dp[(4, 0)] = weights.r.sqrt();
    let mut out = vec![block2(&s, &(&cp * &p + &dp * &l), &p)];
    let id = DMatrix::<f64>::identity(4, 4);
    for m in modes {
        let a = DMatrix::from_column_slice(4, 4, m.a.as_slice());
        let b = DMatrix::from_column_slice(4, 1, m.b.as_slice());
        let bl = &b * &l;
        out.push(match form {
            LmiForm::Schur => block2(&(&p - &id), &(&a * &p + &bl), &p),
            LmiForm::Expanded => {
                let tl =
                    &p - &a * &p * a.transpose() - &a * bl.transpose() - &bl * a.transpose() - &id;
                block2(&tl, &bl, &p)
            }
        });
    }
    out
}

/// Solves the LMI for the given modes (one P for all of them).
pub fn solve_lmi(
    modes: &[&DiscreteModel],
    weights: &Weights,
    form: LmiForm,
) -> Result<LmiSolution, DesignError> {
    weights.validate()?;
    let zero = vec![0.0; N_X];
    let base = blocks(&zero, modes, weights, form);
    let dims: Vec<usize> = base.iter().map(DMatrix::nrows).collect();
    let b: Vec<f64> = base.iter().flat_map(svec).collect();
    // Columns of A: −svec(M_i) with M_i = M(e_i) − M(0).
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    let mut unit = zero.clone();
    for col in 0..N_X {
        unit[col] = 1.0;
        let m = blocks(&unit, modes, weights, form);
        unit[col] = 0.0;
        let mut row0 = 0;
        for (mi, m0) in m.iter().zip(&base) {
            for (r, (v1, v0)) in svec(mi).iter().zip(svec(m0)).enumerate() {
                let d = v1 - v0;
                if d != 0.0 {
                    rows.push(row0 + r);
                    cols.push(col);
                    vals.push(-d);
                }
            }
            row0 += svec_len(mi.nrows());
        }
    }
    let a_mat = CscMatrix::new_from_triplets(b.len(), N_X, rows, cols, vals);
    let p_mat = CscMatrix::zeros((N_X, N_X));
    // Objective trace(S): ones on the diagonal entries of S's upper triangle.
    let mut q = vec![0.0; N_X];
    for j in 0..5 {
        q[N_P + N_L + j * (j + 1) / 2 + j] = 1.0;
    }
    let cones: Vec<SupportedConeT<f64>> = dims
        .iter()
        .map(|&n| SupportedConeT::PSDTriangleConeT(n))
        .collect();
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        max_iter: 200,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings)
        .map_err(|e| DesignError::Solver(format!("{e:?}")))?;
    solver.solve();
    let status = solver.solution.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(DesignError::Infeasible(format!("{status:?}")));
    }
    let x = &solver.solution.x;
    let p_dyn = sym_from(&x[..N_P], 4);
    let p = Matrix4::from_iterator(p_dyn.iter().copied());
    let l = RowVector4::new(x[N_P], x[N_P + 1], x[N_P + 2], x[N_P + 3]);
    let p_inv = p
        .try_inverse()
        .ok_or_else(|| DesignError::Infeasible("singular P".to_owned()))?;
    let k = l * p_inv;
    Ok(LmiSolution {
        p,
        k: [k[0], k[1], k[2], k[3]],
        trace: solver.solution.obj_val,
    })
}

/// The two-mode robust design with its sanity checks (docs/design.md §4.2).
pub fn design_two_mode(
    models: &DiscreteModels,
    weights: &Weights,
) -> Result<H2Design, DesignError> {
    check_models(models)?;
    let sol = solve_lmi(&[&models.acc, &models.dec], weights, LmiForm::Schur)?;
    let certified = certifies(&sol.p, &sol.k, &[&models.acc, &models.dec]);
    Ok(H2Design {
        k: sol.k,
        trace: sol.trace,
        spectral_radius_acc: closed_loop_spectral_radius(&models.acc, &sol.k),
        spectral_radius_dec: closed_loop_spectral_radius(&models.dec, &sol.k),
        certified,
        q_diag: weights.q_diag,
        r: weights.r,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;
    use crate::control::lqr::riccati_gains;
    use crate::model::LongitudinalModel;

    fn models() -> DiscreteModels {
        DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap()
    }

    #[test]
    fn single_mode_lmi_equals_riccati_cost() {
        // With unit-covariance process noise on every state (equivalently, summing
        // the LQR cost over the unit initial states e_1..e_4), the optimal H2 cost is
        // trace(P_dare); the single-mode LMI optimum trace(S) must equal it (1e-6 rel).
        let dm = models();
        let w = Weights::default();
        for m in [dm.acc, dm.dec] {
            let sol = solve_lmi(&[&m], &w, LmiForm::Schur).unwrap();
            let (k_lqr, trace_p) = riccati_gains(&m, &w).unwrap();
            let rel = (sol.trace - trace_p).abs() / trace_p;
            assert!(
                rel < 1e-6,
                "LMI {} vs Riccati {trace_p}: rel {rel}",
                sol.trace
            );
            for (a, b) in sol.k.iter().zip(k_lqr) {
                assert!(
                    (a - b).abs() < 1e-4 * (1.0 + b.abs()),
                    "K {:?} vs {k_lqr:?}",
                    sol.k
                );
            }
        }
    }

    #[test]
    fn two_mode_design_stabilizes_and_certifies_both() {
        let d = design_two_mode(&models(), &Weights::default()).unwrap();
        assert!(
            d.spectral_radius_acc < 1.0 && d.spectral_radius_dec < 1.0,
            "{d:?}"
        );
        assert!(d.certified);
        // Robustness costs something: the common-P bound is at least each mode's LQR cost.
        let w = Weights::default();
        for m in [models().acc, models().dec] {
            let (_, trace_p) = riccati_gains(&m, &w).unwrap();
            assert!(d.trace >= trace_p * (1.0 - 1e-6));
        }
    }

    #[test]
    fn both_lmi_forms_have_the_same_optimum() {
        let dm = models();
        let w = Weights::default();
        let a = solve_lmi(&[&dm.acc, &dm.dec], &w, LmiForm::Schur).unwrap();
        let b = solve_lmi(&[&dm.acc, &dm.dec], &w, LmiForm::Expanded).unwrap();
        let rel = (a.trace - b.trace).abs() / a.trace;
        assert!(
            rel < 1e-6,
            "Schur {} vs expanded {}: rel {rel}",
            a.trace,
            b.trace
        );
    }

    #[test]
    fn committed_default_gains_match_a_fresh_design() {
        // docs/design.md §4.2: the stored gains are re-designed and compared (1e-6 relative).
        let d = design_two_mode(&models(), &Weights::default()).unwrap();
        let stored = crate::control::DistanceGains::DEFAULT.k;
        for (a, b) in d.k.iter().zip(stored) {
            assert!(
                (a - b).abs() <= 1e-6 * b.abs(),
                "designed {:?} vs stored {stored:?}",
                d.k
            );
        }
    }
}
