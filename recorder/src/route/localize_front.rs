//! The stack's localization path on its own (SPEC §2, §4.7), for recording
//! routes through the simulator: scan → perception → horizontal slice without
//! people → [`Localizer::step`] with odometry, IMU and GNSS, exactly the
//! inputs `core/src/stack/tick.rs` builds.
//!
//! Simplified: `Stack::tick` does not expose its localization step alone, so
//! the slice of `Stack::split_points` (one nearest non-ground point per
//! azimuth bin between the slice heights, none inside a human box) is
//! mirrored here with the same `StackParams`. Once the stack exposes that
//! step, this file should call it instead.

use std::sync::Arc;

use budde_core::geom::{Pose2, Vec2};
use budde_core::localization::{
    Datum, LikelihoodField, LocalizationInput, LocalizationOutput, Localizer, nmea,
};
use budde_core::perception::{OrientedBox, Perception, PerceptionOutput};
use budde_core::stack::{Inputs, StackParams};

/// The localizer fed from the sensor boundary ([`Inputs`]) only.
#[derive(Debug, Clone)]
pub struct ScanLocalizer {
    params: StackParams,
    perception: Perception,
    perceived: PerceptionOutput,
    slice: Vec<Vec2>,
    localizer: Localizer,
    field: Arc<LikelihoodField>,
    datum: Option<Datum>,
}

impl ScanLocalizer {
    /// A localizer that starts at `start` (the recording's start POI).
    pub fn new(
        params: StackParams,
        field: Arc<LikelihoodField>,
        datum: Option<Datum>,
        start: Pose2,
    ) -> Self {
        Self {
            perception: Perception::new(params.perception.clone()),
            perceived: PerceptionOutput::default(),
            slice: Vec::new(),
            localizer: Localizer::new(params.localization, start),
            field,
            datum,
            params,
        }
    }

    /// One tick of localization from this tick's sensor readings.
    pub fn step(&mut self, inputs: &Inputs, dt_s: f64) -> LocalizationOutput {
        let have_scan = match &inputs.scan {
            Some(scan) => {
                self.perception.process_into(scan, &mut self.perceived);
                self.perceived.input_error.is_none()
            }
            None => false,
        };
        self.slice.clear();
        if have_scan {
            slice_points(&self.params, &self.perceived, &mut self.slice);
        }
        let gnss = inputs
            .nmea
            .iter()
            .filter_map(|s| nmea::parse(s).ok())
            .filter_map(|s| self.datum.as_ref().and_then(|d| d.fix_from_sentence(&s)))
            .next_back();
        self.localizer.step(
            &LocalizationInput {
                dt_s,
                odom_v_mps: inputs.odometry.v_mps,
                odom_yaw_rate_rps: inputs.odometry.yaw_rate_rps,
                imu_yaw_rate_rps: inputs.imu.yaw_rate_rps,
                scan_points: &self.slice,
                gnss,
            },
            &self.field,
        )
    }
}

/// The scan-matching slice of `Stack::split_points`: per azimuth bin the
/// nearest non-ground point between the slice heights, outside human boxes.
fn slice_points(params: &StackParams, perceived: &PerceptionOutput, out: &mut Vec<Vec2>) {
    let bins = params.slice_bins.max(1);
    let mut best: Vec<Option<(f64, Vec2)>> = vec![None; bins];
    let humans: Vec<OrientedBox> = perceived
        .clusters
        .iter()
        .filter(|c| c.is_human)
        .map(|c| c.obb)
        .collect();
    for p in &perceived.obstacle_points {
        let (x, y, z) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            continue;
        }
        if !(params.slice_min_z_m..=params.slice_max_z_m).contains(&z) {
            continue;
        }
        let q = Vec2::new(x, y);
        if humans
            .iter()
            .any(|b| inside_box(b, q, params.human_margin_m))
        {
            continue;
        }
        let az = y.atan2(x);
        // az ∈ [−π, π]: the fraction is in [0, 1], the modulo folds π onto bin 0.
        let bin =
            (((az + std::f64::consts::PI) / std::f64::consts::TAU) * bins as f64) as usize % bins;
        let r = q.norm();
        if best[bin].is_none_or(|(b, _)| r < b) {
            best[bin] = Some((r, q));
        }
    }
    out.extend(best.iter().flatten().map(|(_, q)| *q));
}

fn inside_box(b: &OrientedBox, p: Vec2, margin_m: f64) -> bool {
    let local = Pose2::new(b.center.x, b.center.y, b.yaw_rad).inverse_transform_point(p);
    local.x.abs() <= b.half_extents_m.x + margin_m && local.y.abs() <= b.half_extents_m.y + margin_m
}

#[cfg(test)]
mod tests {
    use super::*;
    use budde_core::perception::pipeline::Cluster;

    #[test]
    fn the_slice_keeps_the_nearest_point_per_bin_and_skips_people() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
        let mut v = budde_core::config::validate::Validator::default();
        let robot = v.robot(&root.join("robots/yape.toml")).expect("robot");
        let (profile, _) = v
            .profile(&root.join("profiles/blind.toml"))
            .expect("profile");
        let params = StackParams::new(&robot, &profile);
        // Two points straight ahead (same bin): the nearer one wins; one too
        // low; one inside a human box to the left.
        let obb = OrientedBox {
            center: Vec2::new(0.0, 2.0),
            half_extents_m: Vec2::new(0.2, 0.2),
            yaw_rad: 0.0,
        };
        let perceived = PerceptionOutput {
            obstacle_points: vec![
                [3.0, 0.0, 1.0],
                [2.0, 0.0, 1.0],
                [0.0, -2.0, 0.1],
                [0.0, 2.0, 1.0],
            ],
            clusters: vec![Cluster {
                centroid: obb.center,
                obb,
                height_m: 1.7,
                point_count: 30,
                is_human: true,
            }],
            ..PerceptionOutput::default()
        };
        let mut out = Vec::new();
        slice_points(&params, &perceived, &mut out);
        assert_eq!(out, vec![Vec2::new(2.0, 0.0)]);
    }
}
