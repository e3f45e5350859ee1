//! The front of [`super::Stack::tick`] on its own (docs/design.md §2, §4.5, §4.7):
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
use crate::perception::pipeline::Stage;
use crate::perception::{Perception, PerceptionOutput, RangeImage};
use rayon::prelude::*;
use std::sync::Arc;

pub use super::slice::SweepMotion;
use super::slice::{HumanBox, slice_bin};

/// Points below which the split stays on the calling thread (a rayon region
/// costs a few µs; a point's deskew about 0.1 µs).
const PARALLEL_SPLIT_MIN_POINTS: usize = 2048;

/// Perception, slice and localization, with their buffers (reused every tick).
#[derive(Debug, Clone)]
pub struct LocalizationFront {
    perception: Perception,
    pub(super) perceived: PerceptionOutput,
    pub(super) obstacle_local: Vec<Vec2>,
    slice: Vec<Vec2>,
    slice_bin_best: Vec<Option<(f64, Vec2)>>,
    /// Per obstacle point: its slice bin, range and deskewed position, `None`
    /// outside the slice's heights; computed while segmentation runs.
    slice_geometry: Vec<Option<(usize, f64, Vec2)>>,
    /// `slice_geometry` is this tick's.
    geometry_ready: bool,
    humans: Vec<HumanBox>,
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
            slice_geometry: Vec::new(),
            geometry_ready: false,
            humans: Vec::new(),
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
        let motion = SweepMotion::from_inputs(inputs, dt_s);
        let have_scan = match &inputs.scan {
            Some(scan) => self.perceive(scan, motion),
            None => false,
        };
        if !have_scan {
            self.perceived.obstacle_points.clear();
            self.perceived.clusters.clear();
            self.geometry_ready = false;
        }
        self.split_points(motion);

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

    /// Perception of `scan` (the stages of [`Perception::process_into`]), with
    /// the slice's geometry computed beside segmentation and the boxes: a
    /// point's deskew and bin do not depend on the clusters, only whether it
    /// is kept does. `false` when perception refused the image.
    fn perceive(&mut self, scan: &RangeImage, motion: SweepMotion) -> bool {
        self.geometry_ready = false;
        let (perception, perceived) = (&mut self.perception, &mut self.perceived);
        if !perception.begin(scan, perceived) {
            return false;
        }
        perception.run_stage(Stage::Repair, scan, perceived);
        perception.run_stage(Stage::Ground, scan, perceived);
        // Segmentation and the boxes read neither the obstacle points nor
        // the geometry: lent out for the join.
        let points = std::mem::take(&mut perceived.obstacle_points);
        let geometry = &mut self.slice_geometry;
        let slice_z = self.slice_min_z_m..=self.slice_max_z_m;
        let bins = self.slice_bins.max(1);
        rayon::join(
            || {
                perception.run_stage(Stage::Segment, scan, perceived);
                perception.run_stage(Stage::Boxes, scan, perceived);
            },
            || slice_geometries(&points, &slice_z, bins, motion, geometry),
        );
        perceived.obstacle_points = points;
        self.geometry_ready = true;
        perceived.input_error.is_none()
    }

    /// This tick's perception output.
    pub fn perceived(&self) -> &PerceptionOutput {
        &self.perceived
    }

    /// This tick's scan-matching slice, robot frame.
    /// The likelihood field of the localization map.
    pub fn field(&self) -> &LikelihoodField {
        &self.field
    }

    pub fn slice(&self) -> &[Vec2] {
        &self.slice
    }

    /// Splits this tick's non-ground points into the costmap's obstacle points
    /// and the scan-matching slice (one nearest point per azimuth bin). People
    /// are obstacles to the costmap but not part of the map the slice is
    /// matched against, so the points of human-sized clusters go only to the
    /// costmap (the user's are taken out there, by the user track).
    fn split_points(&mut self, motion: SweepMotion) {
        self.obstacle_local.clear();
        self.slice.clear();
        let bins = self.slice_bins.max(1);
        self.slice_bin_best.clear();
        self.slice_bin_best.resize(bins, None);
        let margin = self.human_margin_m;
        self.humans.clear();
        self.humans.extend(
            self.perceived
                .clusters
                .iter()
                .filter(|c| c.is_human)
                .map(|c| HumanBox::new(&c.obb, margin)),
        );
        // Each point's slice bin and deskewed position is its own work (the
        // deskew's trigonometry is most of the split): computed beside
        // segmentation by `perceive`, else here (on rayon's threads when
        // there are enough points), kept in point order, so the reduction
        // below sees the same sequence as a serial loop.
        let points = &self.perceived.obstacle_points;
        if !(self.geometry_ready && self.slice_geometry.len() == points.len()) {
            let slice_z = self.slice_min_z_m..=self.slice_max_z_m;
            slice_geometries(points, &slice_z, bins, motion, &mut self.slice_geometry);
        }
        self.geometry_ready = false;
        let obstacle_z = self.obstacle_min_z_m..=self.obstacle_max_z_m;
        let humans = &self.humans;
        for (p, geometry) in points.iter().zip(&self.slice_geometry) {
            let (x, y, z) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            if x.is_finite() && y.is_finite() && z.is_finite() && obstacle_z.contains(&z) {
                self.obstacle_local.push(Vec2::new(x, y));
            }
            // People's points are not part of the map the slice is matched to.
            if let Some((bin, r, q)) = *geometry
                && !humans.iter().any(|b| b.contains(Vec2::new(x, y)))
                && self.slice_bin_best[bin].is_none_or(|(best, _)| r < best)
            {
                // In point order: the first of equally near points keeps its bin.
                self.slice_bin_best[bin] = Some((r, q));
            }
        }
        self.slice
            .extend(self.slice_bin_best.iter().flatten().map(|(_, q)| *q));
    }
}

/// [`slice_geometry`] of every point, in point order, on rayon's threads
/// when there are enough points.
fn slice_geometries(
    points: &[[f32; 3]],
    slice_z: &std::ops::RangeInclusive<f64>,
    bins: usize,
    motion: SweepMotion,
    out: &mut Vec<Option<(usize, f64, Vec2)>>,
) {
    points
        .par_iter()
        .with_min_len(PARALLEL_SPLIT_MIN_POINTS / 2)
        .map(|p| slice_geometry(p, slice_z, bins, motion))
        .collect_into_vec(out);
}

/// A point's slice bin, range and deskewed position (robot frame at the end
/// of the sweep); `None` for a non-finite point or one outside the slice's
/// heights.
fn slice_geometry(
    p: &[f32; 3],
    slice_z: &std::ops::RangeInclusive<f64>,
    bins: usize,
    motion: SweepMotion,
) -> Option<(usize, f64, Vec2)> {
    let (x, y, z) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
    if !(x.is_finite() && y.is_finite() && z.is_finite() && slice_z.contains(&z)) {
        return None;
    }
    let q = motion.deskew(Vec2::new(x, y));
    Some((slice_bin(q, bins), q.norm(), q))
}

#[cfg(test)]
mod tests {
    use super::super::slice::{inside_box, slice_bin_exact};
    use super::*;
    use crate::localization::{FieldParams, GridView};
    use crate::perception::{Cluster, OrientedBox};

    fn test_params() -> StackParams {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
        let mut v = crate::config::validate::Validator::default();
        let robot = v.robot(&root.join("robots/yape.toml")).expect("robot");
        let (profile, _) = v
            .profile(&root.join("profiles/blind.toml"))
            .expect("profile");
        StackParams::new(&robot, &profile)
    }

    /// The front with the demo robot's parameters on a tiny empty map.
    fn test_front() -> LocalizationFront {
        let params = test_params();
        let occupied = [false; 4];
        let grid = GridView {
            width: 2,
            height: 2,
            resolution_m: 0.5,
            origin: Pose2::default(),
            occupied: &occupied,
        };
        let field = LikelihoodField::new(&grid, &FieldParams::default()).expect("valid grid");
        LocalizationFront::new(&params, Arc::new(field), None, Pose2::default())
    }

    #[test]
    fn the_slice_keeps_the_nearest_point_per_bin_and_skips_people() {
        // Moved from the recorder's former copy of this front end.
        let mut front = test_front();
        let params = test_params();
        // Two points straight ahead (same bin): the nearer one wins; one too
        // low for the slice; one inside a human box to the left (an obstacle
        // to the costmap, not part of the slice).
        let obb = OrientedBox {
            center: Vec2::new(0.0, 2.0),
            half_extents_m: Vec2::new(0.2, 0.2),
            yaw_rad: 0.0,
        };
        front.perceived = PerceptionOutput {
            obstacle_points: vec![
                [3.0, 0.0, 1.0],
                [2.0, 0.0, 1.0],
                [0.0, -2.0, params.slice_min_z_m as f32 - 0.05],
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
        // No motion: the deskew is the identity, the points stay exact.
        front.split_points(SweepMotion::default());
        assert_eq!(front.slice(), &[Vec2::new(2.0, 0.0)]);
    }

    /// The split as a single serial loop over the points, as first written.
    fn split_reference(front: &LocalizationFront, motion: SweepMotion) -> (Vec<Vec2>, Vec<Vec2>) {
        let bins = front.slice_bins.max(1);
        let mut best: Vec<Option<(f64, Vec2)>> = vec![None; bins];
        let mut obstacles = Vec::new();
        for p in &front.perceived.obstacle_points {
            let (x, y, z) = (f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            if !(x.is_finite() && y.is_finite() && z.is_finite()) {
                continue;
            }
            let q = Vec2::new(x, y);
            if (front.obstacle_min_z_m..=front.obstacle_max_z_m).contains(&z) {
                obstacles.push(q);
            }
            let in_human = front
                .perceived
                .clusters
                .iter()
                .filter(|c| c.is_human)
                .any(|c| inside_box(&c.obb, q, front.human_margin_m));
            if !(front.slice_min_z_m..=front.slice_max_z_m).contains(&z) || in_human {
                continue;
            }
            let q = motion.deskew(q);
            let bin = slice_bin_exact(q, bins);
            let r = q.norm();
            if best[bin].is_none_or(|(b, _)| r < b) {
                best[bin] = Some((r, q));
            }
        }
        (
            obstacles,
            best.into_iter().flatten().map(|(_, q)| q).collect(),
        )
    }

    #[test]
    fn the_parallel_split_equals_the_serial_loop_bit_for_bit() {
        // A crowded test scan (24 people, thousands of points, human boxes),
        // split while turning and driving, in 1- and 3-thread pools; exact
        // equality (bits) with the single loop above. A few NaN points too.
        use crate::perception::testscene::Scene;
        use crate::perception::{Perception, PerceptionParams};
        let mut front = test_front();
        let scan = Scene::crowd(24, 9).render(9);
        front.perceived = Perception::new(PerceptionParams::default()).process(&scan.image);
        front.perceived.obstacle_points.push([f32::NAN, 1.0, 1.0]);
        front
            .perceived
            .obstacle_points
            .insert(100, [1.0, f32::INFINITY, 1.0]);
        assert!(front.perceived.obstacle_points.len() > 2 * PARALLEL_SPLIT_MIN_POINTS);
        // The scene holds only people: half of them count as not human here,
        // so that their points reach the slice.
        for c in front.perceived.clusters.iter_mut().skip(1).step_by(2) {
            c.is_human = false;
        }
        assert!(
            front
                .perceived
                .clusters
                .iter()
                .filter(|c| c.is_human)
                .count()
                > 5
        );
        let bits = |v: &[Vec2]| -> Vec<(u64, u64)> {
            v.iter().map(|q| (q.x.to_bits(), q.y.to_bits())).collect()
        };
        for motion in [
            SweepMotion::default(),
            SweepMotion {
                speed_mps: 1.1,
                yaw_rate_rps: -0.7,
                sweep_s: 0.1,
            },
        ] {
            let (obstacles, slice) = split_reference(&front, motion);
            assert!(slice.len() > 30, "{}", slice.len());
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .expect("pool");
                pool.install(|| front.split_points(motion));
                assert_eq!(bits(&front.obstacle_local), bits(&obstacles), "{threads}");
                assert_eq!(bits(front.slice()), bits(&slice), "{threads}");
            }
        }
    }

    #[test]
    fn the_slice_geometry_made_beside_segmentation_gives_the_serial_split() {
        // `perceive` computes every point's deskew and bin while segmentation
        // and the boxes run; the split then only keeps and reduces. Exact
        // equality with the single loop, in 1- and 3-thread pools, with half
        // the people counted as not human (their points reach the slice).
        use crate::perception::testscene::Scene;
        let scan = Scene::crowd(24, 9).render(9);
        let motion = SweepMotion {
            speed_mps: 0.9,
            yaw_rate_rps: 0.4,
            sweep_s: 0.1,
        };
        let bits = |v: &[Vec2]| -> Vec<(u64, u64)> {
            v.iter().map(|q| (q.x.to_bits(), q.y.to_bits())).collect()
        };
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let mut front = test_front();
            assert!(pool.install(|| front.perceive(&scan.image, motion)));
            assert!(front.geometry_ready);
            for c in front.perceived.clusters.iter_mut().skip(1).step_by(2) {
                c.is_human = false;
            }
            let (obstacles, slice) = split_reference(&front, motion);
            assert!(slice.len() > 30, "{}", slice.len());
            pool.install(|| front.split_points(motion));
            assert!(!front.geometry_ready, "used once");
            assert_eq!(bits(&front.obstacle_local), bits(&obstacles), "{threads}");
            assert_eq!(bits(front.slice()), bits(&slice), "{threads}");
        }
    }
}
