//! Checks of a robot file (SPEC §4.1–§4.4, §4.14).

use super::limits::{finite, positive};
use crate::config::diagnostic::Diagnostic;
use crate::config::{Robot, Source};

pub fn check_robot(src: &Source, r: &Robot, out: &mut Vec<Diagnostic>) {
    positive(src, "mass_kg", r.mass_kg, out);
    positive(src, "footprint.length_m", r.footprint.length_m, out);
    positive(src, "footprint.width_m", r.footprint.width_m, out);
    positive(src, "lidar.z_m", r.lidar.z_m, out);
    positive(src, "lidar.max_range_m", r.lidar.max_range_m, out);
    finite(src, "lidar.x_m", r.lidar.x_m, out);
    finite(src, "lidar.pitch_deg", r.lidar.pitch_deg, out);
    if r.lidar.range_noise_m.is_nan()
        || r.lidar.range_noise_m < 0.0
        || r.lidar.range_noise_m.is_infinite()
    {
        out.push(src.error_at(
            "lidar.range_noise_m",
            "value::negative",
            "`range_noise_m` must be zero or more",
        ));
    }
    if r.lidar.lasers < 2 || r.lidar.columns < 2 {
        out.push(src.error_at(
            "lidar.lasers",
            "robot::lidar-shape",
            "a LiDAR needs at least 2 lasers and 2 columns",
        ));
    }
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
    positive(src, "model.ts_s", r.model.ts_s, out);
    for (mode, tf) in [("acc", &r.model.acc), ("dec", &r.model.dec)] {
        finite(src, &format!("model.{mode}.zero_s"), tf.zero_s, out);
        // A second-order denominator is stable iff both coefficients are positive.
        positive(src, &format!("model.{mode}.alpha_s"), tf.alpha_s, out);
        positive(src, &format!("model.{mode}.beta_s2"), tf.beta_s2, out);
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
    let c = &r.controller;
    if !matches!(c.kind, 1 | 2) {
        out.push(
            src.error_at(
                "controller.kind",
                "robot::controller-kind",
                format!("controller {} does not exist", c.kind),
            )
            .with_help("use 1 (no integrator) or 2 (with the anti-windup integrator)"),
        );
    }
    for (i, q) in c.q_diag.iter().enumerate() {
        if !q.is_finite() || *q < 0.0 {
            out.push(src.error_at(
                &format!("controller.q_diag.{i}"),
                "robot::weights",
                format!("Q must be positive semidefinite: q_diag[{i}] = {q}"),
            ));
        }
    }
    positive(src, "controller.r", c.r, out);
    for (i, k) in c.k.iter().enumerate() {
        finite(src, &format!("controller.k.{i}"), *k, out);
    }
    if c.k5.is_nan() || c.k5 >= 0.0 {
        out.push(
            src.error_at("controller.k5", "robot::k5-sign", format!("k5 must be negative, found {}", c.k5))
                .with_help("k5 has the sign of k2 (SPEC §4.3): a positive k5 makes the integrator destabilising"),
        );
    }
    check_gains(src, r, out);
    positive(
        src,
        "tether.stiffness_n_per_m",
        r.tether.stiffness_n_per_m,
        out,
    );
    positive(src, "tether.rest_length_m", r.tether.rest_length_m, out);
    positive(src, "tether.travel_m", r.tether.travel_m, out);
    positive(src, "tether.load_cell_max_n", r.tether.load_cell_max_n, out);
    positive(src, "tether.inner_period_s", r.tether.inner_period_s, out);
    if r.tether.inner_period_s >= r.model.ts_s {
        out.push(src.error_at(
            "tether.inner_period_s",
            "robot::tether-period",
            "the tether's inner loop must run faster than the 0.1 s tick",
        ));
    }
    positive(src, "limits.speed_max_mps", r.limits.speed_max_mps, out);
    positive(
        src,
        "limits.yaw_rate_max_rps",
        r.limits.yaw_rate_max_rps,
        out,
    );
    positive(src, "limits.accel_max_mps2", r.limits.accel_max_mps2, out);
    positive(src, "limits.decel_max_mps2", r.limits.decel_max_mps2, out);
    positive(
        src,
        "limits.yaw_accel_max_rps2",
        r.limits.yaw_accel_max_rps2,
        out,
    );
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
