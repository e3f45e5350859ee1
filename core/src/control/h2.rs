//! Robust H2 state-feedback design (docs/design.md §4.2): one Lyapunov matrix P for both
//! modes of the longitudinal model, so the gain K = L P⁻¹ stabilizes the plant
//! under arbitrary switching. The LMI solve (clarabel) lives in `lmi.rs` behind
//! the `lmi` feature; this file holds the types, the numerical certificate check
//! and the feature-disabled fallback.

use nalgebra::{Matrix4, RowVector4};
use serde::{Deserialize, Serialize};

use crate::model::{DiscreteModel, DiscreteModels};

/// Performance weights: z = [√Q x; √R u].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// Diagonal of Q for x = [v_ref, p, v, a].
    pub q_diag: [f64; 4],
    /// Input weight R on u = a_ref.
    pub r: f64,
}

impl Default for Weights {
    /// docs/design.md §4.2 default (the paper gives none): Q = diag(1, 10, 1, 0.1), R = 1.
    fn default() -> Self {
        Self {
            q_diag: [1.0, 10.0, 1.0, 0.1],
            r: 1.0,
        }
    }
}

/// Why a design could not be produced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    #[error(
        "the H2 design needs the `lmi` feature: rebuild with `cargo build --features lmi` \
         (needs the system OpenBLAS, Debian package libopenblas-dev)"
    )]
    FeatureDisabled,
    #[error("weights must be finite with Q ≥ 0 and R > 0 (got q_diag {q_diag:?}, r {r})")]
    BadWeights { q_diag: [f64; 4], r: f64 },
    #[error("non-finite entry in the discrete models")]
    NonFiniteModel,
    #[error("the SDP solver failed: {0}")]
    Solver(String),
    #[error("the LMIs are infeasible or the solver stopped with status {0}")]
    Infeasible(String),
}

/// Result of a robust H2 design. Serializes exactly as
/// `{"k":[..],"trace":..,"spectral_radius":{"acc":..,"dec":..},"q_diag":[..],"r":..,"certified":..}`.
#[derive(Debug, Clone, PartialEq)]
pub struct H2Design {
    /// Gains in the convention u = +K(x − x°).
    pub k: [f64; 4],
    /// Optimal trace(S): the guaranteed H2 cost bound.
    pub trace: f64,
    pub spectral_radius_acc: f64,
    pub spectral_radius_dec: f64,
    /// P certifies both modes (eigenvalue check after solving).
    pub certified: bool,
    pub q_diag: [f64; 4],
    pub r: f64,
}

#[derive(Serialize)]
struct SpectralRadiusJson {
    acc: f64,
    dec: f64,
}

#[derive(Serialize)]
struct H2DesignJson<'a> {
    k: &'a [f64; 4],
    trace: f64,
    spectral_radius: SpectralRadiusJson,
    q_diag: &'a [f64; 4],
    r: f64,
    certified: bool,
}

impl Serialize for H2Design {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        H2DesignJson {
            k: &self.k,
            trace: self.trace,
            spectral_radius: SpectralRadiusJson {
                acc: self.spectral_radius_acc,
                dec: self.spectral_radius_dec,
            },
            q_diag: &self.q_diag,
            r: self.r,
            certified: self.certified,
        }
        .serialize(serializer)
    }
}

impl Weights {
    pub fn validate(&self) -> Result<(), DesignError> {
        let ok = self.q_diag.iter().all(|q| q.is_finite() && *q >= 0.0)
            && self.r.is_finite()
            && self.r > 0.0;
        if ok {
            Ok(())
        } else {
            Err(DesignError::BadWeights {
                q_diag: self.q_diag,
                r: self.r,
            })
        }
    }
}

/// Spectral radius of A + B K (u = +K x); infinite when the loop has a
/// non-finite entry or the Schur iteration does not converge (nalgebra's
/// unbounded `complex_eigenvalues` never returns on a NaN: docs/limits.md "Physical ranges").
pub fn closed_loop_spectral_radius(model: &DiscreteModel, k: &[f64; 4]) -> f64 {
    let acl = model.a + model.b * RowVector4::from(*k);
    if !acl.iter().all(|x| x.is_finite()) {
        return f64::INFINITY;
    }
    match nalgebra::linalg::Schur::try_new(acl, f64::EPSILON, 10_000) {
        Some(schur) => schur
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max),
        None => f64::INFINITY,
    }
}

/// Numerical certificate: P ≻ 0 and P − A_cl P A_clᵀ ≻ 0 for every mode, so V(x) =
/// xᵀP⁻¹x decreases along both closed loops (stability under arbitrary switching).
pub fn certifies(p: &Matrix4<f64>, k: &[f64; 4], modes: &[&DiscreteModel]) -> bool {
    let ps = (p + p.transpose()) * 0.5;
    let scale = ps.abs().max().max(f64::MIN_POSITIVE);
    if ps.symmetric_eigenvalues().min() <= 1e-12 * scale {
        return false;
    }
    modes.iter().all(|m| {
        let acl = m.a + m.b * RowVector4::from(*k);
        let decrease = ps - acl * ps * acl.transpose();
        let decrease = (decrease + decrease.transpose()) * 0.5;
        decrease.symmetric_eigenvalues().min() > 1e-9 * scale
    })
}

pub(crate) fn check_models(models: &DiscreteModels) -> Result<(), DesignError> {
    let finite = [models.acc, models.dec]
        .iter()
        .all(|m| m.a.iter().chain(m.b.iter()).all(|v| v.is_finite()));
    if finite {
        Ok(())
    } else {
        Err(DesignError::NonFiniteModel)
    }
}

/// Robust H2 design of docs/design.md §4.2 with one P for both modes (clarabel).
#[cfg(feature = "lmi")]
pub fn design(models: &DiscreteModels, weights: &Weights) -> Result<H2Design, DesignError> {
    super::lmi::design_two_mode(models, weights)
}

/// Without the `lmi` feature the design is unavailable; the CLI exits 1 on this, with the flag to build with.
#[cfg(not(feature = "lmi"))]
pub fn design(models: &DiscreteModels, weights: &Weights) -> Result<H2Design, DesignError> {
    check_models(models)?;
    weights.validate()?;
    Err(DesignError::FeatureDisabled)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;
    use crate::model::LongitudinalModel;

    fn sample() -> H2Design {
        H2Design {
            k: [-1.0, -2.0, -3.0, -0.5],
            trace: 12.5,
            spectral_radius_acc: 0.9,
            spectral_radius_dec: 0.8,
            certified: true,
            q_diag: [1.0, 10.0, 1.0, 0.1],
            r: 1.0,
        }
    }

    #[test]
    fn json_shape_is_exact() {
        let json = serde_json::to_string(&sample()).unwrap();
        assert_eq!(
            json,
            r#"{"k":[-1.0,-2.0,-3.0,-0.5],"trace":12.5,"spectral_radius":{"acc":0.9,"dec":0.8},"q_diag":[1.0,10.0,1.0,0.1],"r":1.0,"certified":true}"#
        );
    }

    #[test]
    fn bad_weights_rejected() {
        let dm = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap();
        let w = Weights {
            q_diag: [1.0, f64::NAN, 1.0, 1.0],
            r: 1.0,
        };
        assert!(matches!(
            design(&dm, &w),
            Err(DesignError::BadWeights { .. })
        ));
        let w = Weights {
            r: 0.0,
            ..Weights::default()
        };
        assert!(matches!(
            design(&dm, &w),
            Err(DesignError::BadWeights { .. })
        ));
    }

    #[cfg(not(feature = "lmi"))]
    #[test]
    fn feature_disabled_says_how_to_enable() {
        let dm = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap();
        let err = design(&dm, &Weights::default()).unwrap_err();
        assert_eq!(err, DesignError::FeatureDisabled);
        let msg = err.to_string();
        assert!(msg.contains("--features lmi") && msg.contains("libopenblas-dev"));
    }

    #[test]
    fn certificate_rejects_unstable_gain() {
        let dm = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap();
        // K = 0 leaves the integrators: not certifiable by any P.
        assert!(!certifies(
            &Matrix4::identity(),
            &[0.0; 4],
            &[&dm.acc, &dm.dec]
        ));
    }
}
