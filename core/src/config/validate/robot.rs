//! Checks of a robot file (docs/design.md §4.1–§4.4, §4.14).

use super::limits::check_rules;
use crate::config::diagnostic::Diagnostic;
use crate::config::{ConfigKind, Robot, Source};

/// The rules of `config::rules::ROBOT`, then what ties fields together.
pub fn check_robot(src: &Source, r: &Robot, out: &mut Vec<Diagnostic>) {
    check_rules(src, ConfigKind::Robot, r, out);
    if r.lidar
        .min_elevation_deg
        .partial_cmp(&r.lidar.max_elevation_deg)
        != Some(std::cmp::Ordering::Less)
    {
        out.push(src.error_at(
            "lidar.min_elevation_deg",
            "robot::lidar-elevations",
            "`min_elevation_deg` must be below `max_elevation_deg`",
        ));
    }
    if (r.model.ts_s - 0.1).abs() > 1e-12 && r.model.ts_s.is_finite() {
        out.push(src.warning_at(
            "model.ts_s",
            "robot::period",
            format!(
                "the stack ticks at 0.1 s; a model discretized at {} s will not match it",
                r.model.ts_s
            ),
        ));
    }
    check_gains(src, r, out);
    if r.tether.inner_period_s >= r.model.ts_s {
        out.push(src.error_at(
            "tether.inner_period_s",
            "robot::tether-period",
            "the tether's inner loop must run faster than the 0.1 s tick",
        ));
    }
    if r.limits.speed_max_mps > super::limits::GUIDING_SPEED_CAP_MPS {
        out.push(src.warning_at(
            "limits.speed_max_mps",
            "robot::speed-above-guiding-cap",
            "profiles are capped at 1.5 m/s while guiding whatever the robot can do",
        ));
    }
}

/// The stored gains must come from this file's model and weights (their hash),
/// and must stabilise both modes of the discretized model.
fn check_gains(src: &Source, r: &Robot, out: &mut Vec<Diagnostic>) {
    if !r.controller.k.iter().all(|k| k.is_finite()) {
        return; // reported by the rules
    }
    let Ok(models) =
        crate::model::DiscreteModels::from_model(&r.longitudinal_model(), r.model.ts_s)
    else {
        return; // the coefficients themselves are reported above
    };
    let expected = r.expected_model_sha256();
    if r.controller.model_sha256 != expected {
        out.push(
            src.error_at(
                "controller.model_sha256",
                "robot::gains-stale",
                "the stored gains were designed for other model coefficients or weights",
            )
            .with_help(format!(
                "re-design them: `budde design --robot {} --write` (built with `--features lmi`); expected model_sha256 {}",
                src.path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
                &expected[..12]
            )),
        );
        return;
    }
    for (mode, m) in [("acc", &models.acc), ("dec", &models.dec)] {
        let rho = crate::control::h2::closed_loop_spectral_radius(m, &r.controller.k);
        if rho.is_nan() || rho >= 1.0 {
            out.push(src.error_at(
                "controller.k",
                "robot::gains-unstable",
                format!("the gains do not stabilise the {mode} mode: spectral radius {rho:.4} ≥ 1"),
            ));
        }
    }
}
