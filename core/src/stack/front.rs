//! The front of [`super::Stack::tick`] on its own (SPEC §2, §4.5, §4.7):
//! perception of this tick's scan, the split of its non-ground points into the
//! costmap's obstacle points and the scan matcher's slice, the GNSS fix from
//! the NMEA sentences, and the localizer's step. The stack and the
//! localization dry run (`run::localize`) both call [`LocalizationFront::step`],
//! so what is measured there is what the stack does.

use super::io::Inputs;
use super::params::StackParams;
use crate::geom::{Pose2, Vec2};
use crate::localization::{
    Datum, LikelihoodField, LocalizationInput, LocalizationOutput, Localizer, nmea,
};
use crate::perception::{OrientedBox, Perception, PerceptionOutput};
use std::sync::Arc;

/// Perception, slice and localization, with their buffers (reused every tick).
#[derive(Debug, Clone)]
pub struct LocalizationFront {
    perception: Perception,
    pub(super) perceived: PerceptionOutput,
    pub(super) obstacle_local: Vec<Vec2>,
    slice: Vec<Vec2>,
    slice_bin_best: Vec<Option<(f64, Vec2)>>,
    datum: Option<Datum>,
    localizer: Localizer,
    field: Arc<LikelihoodField>,
    obstacle_min_z_m: f64,
    obstacle_max_z_m: f64,
    slice_min_z_m: f64,
    slice_max_z_m: f64,
    slice_bins: usize,
    human_margin_m: f64,
}

/// What the front found this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontOutput {
    /// A scan arrived and perception accepted it.
    pub have_scan: bool,
    pub localization: LocalizationOutput,
}

impl LocalizationFront {
    /// The front with the stack's parameters, starting at `start_pose`.
    pub fn new(
        params: &StackParams,
        field: Arc<LikelihoodField>,
        datum: Option<Datum>,
        start_pose: Pose2,
    ) -> Self {
        Self {
            perception: Perception::new(params.perception.clone()),
            perceived: PerceptionOutput::default(),
            obstacle_local: Vec::new(),
            slice: Vec::new(),
            slice_bin_best: Vec::new(),
            datum,
            localizer: Localizer::new(params.localization, start_pose),
            field,
            obstacle_min_z_m: params.obstacle_min_z_m,
            obstacle_max_z_m: params.obstacle_max_z_m,
            slice_min_z_m: params.slice_min_z_m,
            slice_max_z_m: params.slice_max_z_m,
            slice_bins: params.slice_bins,
            human_margin_m: params.human_margin_m,
        }
    }

    /// Perception, then localization, of one tick's inputs (`dt_s` as the
    /// tick sanitised it).
    pub fn step(&mut self, inputs: &Inputs, dt_s: f64) -> FrontOutput {
        // Perception first: its non-ground slice feeds the scan matcher.
        let have_scan = match &inputs.scan {
            Some(scan) => {
                self.perception.process_into(scan, &mut self.perceived);
                self.perceived.input_error.is_none()
            }
            None => false,
        };
        if !have_scan {
            self.perceived.obstacle_points.clear();
            self.perceived.clusters.clear();
        }
        self.split_points();

        // Localization.
        let gnss = inputs
            .nmea
            .iter()
            .filter_map(|s| nmea::parse(s).ok())
            .filter_map(|s| self.datum.as_ref().and_then(|d| d.fix_from_sentence(&s)))
            .next_back();
        let localization = self.localizer.step(
            &LocalizationInput {
                dt_s,
                odom_v_mps: inputs.odometry.v_mps,
                odom_yaw_rate_rps: inputs.odometry.yaw_rate_rps,
                imu_yaw_rate_rps: inputs.imu.yaw_rate_rps,
                scan_points: &self.slice,
                gnss,
            },
            &self.field,
        );
        FrontOutput {
            have_scan,
            localization,
        }
    }

    /// This tick's perception output.
    pub fn perceived(&self) -> &PerceptionOutput {
        &self.perceived
    }

    /// This tick's scan-matching slice, robot frame.
    pub fn slice(&self) -> &[Vec2] {
        &self.slice
    }

    /// Splits this tick's non-ground points into the costmap's obstacle points
    /// and the scan-matching slice (one nearest point per azimuth bin), both
    /// without the points of human-sized clusters (people are not in the map).
    fn split_points(&mut self) {
        self.obstacle_local.clear();
        self.slice.clear();
        let bins = self.slice_bins.max(1);
        self.slice_bin_best.clear();
        self.slice_bin_best.resize(bins, None);
        let margin = self.human_margin_m;
        let humans: Vec<_> = self
            .perceived
            .clusters
            .iter()
            .filter(|c| c.is_human)
            .map(|c| c.obb)
            .collect();
        for p in &self.perceived.obstacle_points {
            let (x, y, z) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            if !(x.is_finite() && y.is_finite() && z.is_finite()) {
                continue;
            }
            let q = Vec2::new(x, y);
            if humans.iter().any(|b| inside_box(b, q, margin)) {
                continue;
            }
            if (self.obstacle_min_z_m..=self.obstacle_max_z_m).contains(&z) {
                self.obstacle_local.push(q);
            }
            if (self.slice_min_z_m..=self.slice_max_z_m).contains(&z) {
                let az = y.atan2(x);
                let bin = (((az + std::f64::consts::PI) / std::f64::consts::TAU) * bins as f64)
                    as usize
                    % bins;
                let r = q.norm();
                if self.slice_bin_best[bin].is_none_or(|(best, _)| r < best) {
                    self.slice_bin_best[bin] = Some((r, q));
                }
            }
        }
        self.slice
            .extend(self.slice_bin_best.iter().flatten().map(|(_, q)| *q));
    }
}

fn inside_box(b: &OrientedBox, p: Vec2, margin: f64) -> bool {
    let local = Pose2::new(b.center.x, b.center.y, b.yaw_rad).inverse_transform_point(p);
    local.x.abs() <= b.half_extents_m.x + margin && local.y.abs() <= b.half_extents_m.y + margin
}
