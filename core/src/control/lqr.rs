//! Discrete-time LQR (docs/design.md §4.2 sanity check and the default-build gains): the
//! discrete algebraic Riccati equation P = AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q solved
//! by the structured doubling algorithm (quadratic convergence), pure Rust.

use nalgebra::{Matrix1, Matrix4, RowVector4, Vector4};

use crate::model::{DiscreteModel, DiscreteModels};

use super::h2::{Weights, closed_loop_spectral_radius};

/// Why the Riccati solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RiccatiError {
    #[error("non-finite entry in A, B, Q or R")]
    NonFinite,
    #[error("R = {0} must be > 0")]
    NonPositiveR(f64),
    #[error("Q must be symmetric positive semidefinite")]
    BadQ,
    #[error("doubling iteration did not converge in {0} steps (unstabilizable pair?)")]
    NoConvergence(usize),
    #[error("singular matrix in the doubling step")]
    Singular,
    #[error("no single-mode LQR gain stabilizes both modes; use the `lmi` design")]
    NoCommonStabilizingGain,
}

/// Stabilizing solution P of the DARE and the LQR gain K_lqr (u = −K_lqr x).
pub fn dare(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
) -> Result<(Matrix4<f64>, RowVector4<f64>), RiccatiError> {
    if a.iter()
        .chain(b.iter())
        .chain(q.iter())
        .any(|v| !v.is_finite())
        || !r.is_finite()
    {
        return Err(RiccatiError::NonFinite);
    }
    if r <= 0.0 {
        return Err(RiccatiError::NonPositiveR(r));
    }
    if (q - q.transpose()).abs().max() > 1e-12 * (1.0 + q.abs().max())
        || q.symmetric_eigenvalues().min() < -1e-12
    {
        return Err(RiccatiError::BadQ);
    }
    // SDA (Chu, Fan, Lin 2005): A_k → 0, G_k → controllability term, H_k → P.
    let id = Matrix4::identity();
    let mut ak = *a;
    let mut gk = b * b.transpose() / r;
    let mut hk = *q;
    const MAX_ITER: usize = 100;
    for _ in 0..MAX_ITER {
        let w = id + gk * hk;
        let w_inv = w.try_inverse().ok_or(RiccatiError::Singular)?;
        let a_next = ak * w_inv * ak;
        let g_next = gk + ak * w_inv * gk * ak.transpose();
        let h_next = hk + ak.transpose() * hk * w_inv * ak;
        let change = (h_next - hk).abs().max();
        ak = a_next;
        gk = (g_next + g_next.transpose()) * 0.5;
        hk = (h_next + h_next.transpose()) * 0.5;
        if !hk.iter().all(|v| v.is_finite()) {
            return Err(RiccatiError::NoConvergence(MAX_ITER));
        }
        if change <= 1e-14 * (1.0 + hk.abs().max()) {
            let k = lqr_gain(a, b, &hk, r)?;
            return Ok((hk, k));
        }
    }
    Err(RiccatiError::NoConvergence(MAX_ITER))
}

/// K_lqr = (R + BᵀPB)⁻¹ BᵀPA.
fn lqr_gain(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    p: &Matrix4<f64>,
    r: f64,
) -> Result<RowVector4<f64>, RiccatiError> {
    let denom: Matrix1<f64> = b.transpose() * p * b;
    let s = r + denom[(0, 0)];
    if s <= 0.0 {
        return Err(RiccatiError::Singular);
    }
    Ok(b.transpose() * p * a / s)
}

/// Residual ‖AᵀPA − P − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q‖_max, for tests and diagnostics.
pub fn dare_residual(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
    p: &Matrix4<f64>,
) -> f64 {
    let s = r + (b.transpose() * p * b)[(0, 0)];
    let pb = p * b;
    let res = a.transpose() * p * a - p - a.transpose() * pb * pb.transpose() * a / s + q;
    res.abs().max()
}

/// LQR gains in this project's sign convention u = +K(x − x°) (docs/design.md §4.3): K = −K_lqr.
/// Also returns trace(P), the LQR cost for unit initial states summed (see `h2`).
pub fn riccati_gains(
    model: &DiscreteModel,
    weights: &Weights,
) -> Result<([f64; 4], f64), RiccatiError> {
    let q = Matrix4::from_diagonal(&Vector4::from(weights.q_diag));
    let (p, k_lqr) = dare(&model.a, &model.b, &q, weights.r)?;
    Ok(([-k_lqr[0], -k_lqr[1], -k_lqr[2], -k_lqr[3]], p.trace()))
}

/// Default-build gains (no SDP solver): the LQR gain of each mode is tried and the
/// one that stabilizes both modes with the smaller worst spectral radius is kept.
/// Simplification: this is not certified under arbitrary switching (only `h2::design`
/// gives a common Lyapunov matrix); on the paper's model the decelerating-mode LQR
/// gain stabilizes both modes (ρ 0.982 acc, 0.864 dec), the accelerating one does not.
pub fn fallback_gains(
    models: &DiscreteModels,
    weights: &Weights,
) -> Result<[f64; 4], RiccatiError> {
    let mut best: Option<([f64; 4], f64)> = None;
    for m in [models.acc, models.dec] {
        let (k, _) = riccati_gains(&m, weights)?;
        let rho = closed_loop_spectral_radius(&models.acc, &k)
            .max(closed_loop_spectral_radius(&models.dec, &k));
        if rho < 1.0 && best.is_none_or(|(_, r)| rho < r) {
            best = Some((k, rho));
        }
    }
    best.map(|(k, _)| k)
        .ok_or(RiccatiError::NoCommonStabilizingGain)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;
    use crate::model::{DiscreteModels, LongitudinalModel};

    #[test]
    fn scalar_case_matches_closed_form() {
        // Decoupled diagonal A = diag(a, 0, 0, 0) with B = e1: the first state obeys
        // the scalar DARE p = q + a²p − a²p²/(r + p), whose positive root is
        // p = (q + (a²−1) r + sqrt((q + (a²−1) r)² + 4 q r)) / 2.
        let (a1, q1, r) = (1.2_f64, 2.0_f64, 0.5_f64);
        let a = Matrix4::from_diagonal(&Vector4::new(a1, 0.5, 0.2, -0.3));
        let b = Vector4::new(1.0, 0.0, 0.0, 0.0);
        let q = Matrix4::from_diagonal(&Vector4::new(q1, 1.0, 1.0, 1.0));
        let (p, k) = dare(&a, &b, &q, r).unwrap();
        let c = q1 + (a1 * a1 - 1.0) * r;
        let p_exact = (c + (c * c + 4.0 * q1 * r).sqrt()) / 2.0;
        assert!((p[(0, 0)] - p_exact).abs() < 1e-12 * p_exact);
        // Uncontrolled stable states: p = q/(1 − a²).
        assert!((p[(1, 1)] - 1.0 / (1.0 - 0.25)).abs() < 1e-12);
        assert!((k[0] - p_exact * a1 / (r + p_exact)).abs() < 1e-12);
    }

    #[test]
    fn paper_model_residual_and_stability() {
        let dm = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap();
        let w = Weights::default();
        let q = Matrix4::from_diagonal(&Vector4::from(w.q_diag));
        for m in [dm.acc, dm.dec] {
            let (p, k) = dare(&m.a, &m.b, &q, w.r).unwrap();
            let res = dare_residual(&m.a, &m.b, &q, w.r, &p);
            assert!(res < 1e-8 * p.abs().max(), "residual {res}");
            let acl = m.a - m.b * k;
            let rho = acl
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            assert!(rho < 1.0, "closed loop spectral radius {rho}");
            // Second method: plain Riccati value iteration converges to the same P.
            let mut pv = q;
            for _ in 0..200_000 {
                let s = w.r + (m.b.transpose() * pv * m.b)[(0, 0)];
                let pb = pv * m.b;
                let next = m.a.transpose() * pv * m.a
                    - m.a.transpose() * pb * pb.transpose() * m.a / s
                    + q;
                if (next - pv).abs().max() < 1e-13 * next.abs().max() {
                    pv = next;
                    break;
                }
                pv = next;
            }
            assert!((pv - p).abs().max() < 1e-8 * p.abs().max());
        }
    }

    #[test]
    fn fallback_stabilizes_both_modes() {
        let dm = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap();
        let k = fallback_gains(&dm, &Weights::default()).unwrap();
        let (k_dec, _) = riccati_gains(&dm.dec, &Weights::default()).unwrap();
        assert_eq!(k, k_dec);
        assert!(closed_loop_spectral_radius(&dm.acc, &k) < 1.0);
        assert!(closed_loop_spectral_radius(&dm.dec, &k) < 1.0);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let a = Matrix4::identity();
        let b = Vector4::new(1.0, 0.0, 0.0, 0.0);
        let q = Matrix4::identity();
        assert_eq!(dare(&a, &b, &q, 0.0), Err(RiccatiError::NonPositiveR(0.0)));
        assert_eq!(dare(&a, &b, &q, f64::NAN), Err(RiccatiError::NonFinite));
        assert_eq!(dare(&a, &b, &(-q), 1.0), Err(RiccatiError::BadQ));
        // A = I with B acting on one state only: the other unstable modes are not
        // stabilizable, so no stabilizing solution exists.
        assert!(dare(&(a * 1.1), &b, &q, 1.0).is_err());
    }
}
