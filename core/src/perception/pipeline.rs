//! The perception stage (docs/design.md §4.5): range image → hole repair → ground removal
//! in the level frame → β segmentation → oriented boxes → human-size filter.
//! Pure and clock-free; all buffers are kept between calls.

use super::boxes::{OrientedBox, convex_hull, min_area_rectangle};
use super::columns::{ColumnOutputs, level_alpha_smooth};
use super::ground::{AzimuthTrig, label_ground};
use super::params::PerceptionParams;
use super::range_image::{RangeImage, RangeImageError, repair_small_holes};
use super::segment::Segmenter;
use crate::geom::Vec2;
use rayon::prelude::*;

/// One object above the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Mean footprint position, level robot frame (x forward, y left).
    pub centroid: Vec2,
    pub obb: OrientedBox,
    /// max z − min z of the cluster's points.
    pub height_m: f64,
    pub point_count: usize,
    pub is_human: bool,
}

/// What the stage hands to tracking and the costmap.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PerceptionOutput {
    /// Per pixel (row-major like the image): labelled ground.
    pub ground_mask: Vec<bool>,
    /// Non-ground returns (row-major order), level robot frame: x forward,
    /// y left, z up from the floor.
    pub obstacle_points: Vec<[f32; 3]>,
    /// Clusters in row-major order of their first pixel.
    pub clusters: Vec<Cluster>,
    /// Set when the image was unusable; everything else is then empty (degraded).
    pub input_error: Option<RangeImageError>,
}

/// The stages in order, exposed so timing wrappers can call them one by one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stage {
    Repair,
    Ground,
    Segment,
    Boxes,
}

/// Share of the vertical extent in view a close cluster must fill to pass
/// the human height filter.
const CLOSE_HEIGHT_SHARE: f64 = 0.8;

/// The perception stage with its reused buffers.
#[derive(Debug, Clone, Default)]
pub struct Perception {
    params: PerceptionParams,
    ranges_m: Vec<f32>,
    points: Vec<[f32; 3]>,
    azimuth_trig: AzimuthTrig,
    alpha: Vec<f32>,
    alpha_smooth: Vec<f32>,
    queue: Vec<(usize, usize)>,
    segmenter: Segmenter,
    labels: Vec<u32>,
    segment_count: u32,
    /// Counting-sort buckets: pixel indices grouped by label.
    label_start: Vec<usize>,
    by_label: Vec<usize>,
    /// The segment label of each of the last output's clusters, in order.
    cluster_segments: Vec<u32>,
}

impl Perception {
    pub fn new(params: PerceptionParams) -> Self {
        Self {
            params,
            ..Self::default()
        }
    }

    pub fn params(&self) -> &PerceptionParams {
        &self.params
    }

    /// Runs the whole pipeline on one scan.
    pub fn process(&mut self, image: &RangeImage) -> PerceptionOutput {
        let mut out = PerceptionOutput::default();
        self.process_into(image, &mut out);
        out
    }

    /// As [`Perception::process`], reusing `out`'s allocations (the hot path).
    pub fn process_into(&mut self, image: &RangeImage, out: &mut PerceptionOutput) {
        if !self.begin(image, out) {
            return;
        }
        for stage in [Stage::Repair, Stage::Ground, Stage::Segment, Stage::Boxes] {
            self.run_stage(stage, image, out);
        }
    }

    /// One label per pixel of the last scan processed into `out` (row-major):
    /// 0 no return or a return in no cluster, 1 ground, `k + 2` a pixel of
    /// `out.clusters[k]`.
    pub fn pixel_labels(&self, out: &PerceptionOutput) -> Vec<u32> {
        let mut of_segment = vec![0u32; self.segment_count as usize + 1];
        for (k, &segment) in self.cluster_segments.iter().enumerate() {
            of_segment[segment as usize] = k as u32 + 2;
        }
        out.ground_mask
            .iter()
            .zip(&self.ranges_m)
            .enumerate()
            .map(|(i, (&ground, &range))| {
                if range > 0.0 && ground {
                    1
                } else {
                    self.labels.get(i).map_or(0, |&l| of_segment[l as usize])
                }
            })
            .collect()
    }

    /// Validates and clears; `false` leaves `out` degraded with the error.
    pub(crate) fn begin(&mut self, image: &RangeImage, out: &mut PerceptionOutput) -> bool {
        self.cluster_segments.clear();
        self.segment_count = 0;
        self.labels.clear();
        out.ground_mask.clear();
        out.obstacle_points.clear();
        out.clusters.clear();
        out.input_error = image.validate().err();
        out.input_error.is_none()
    }

    pub(crate) fn run_stage(
        &mut self,
        stage: Stage,
        image: &RangeImage,
        out: &mut PerceptionOutput,
    ) {
        let (rows, cols) = (image.rows, image.cols);
        let p = &self.params;
        match stage {
            Stage::Repair => {
                repair_small_holes(
                    &image.ranges_m,
                    rows,
                    cols,
                    p.hole_max_neighbour_diff_m,
                    &mut self.ranges_m,
                );
            }
            Stage::Ground => {
                // Points, α and smoothing in one parallel pass over column blocks.
                level_alpha_smooth(
                    image,
                    &self.ranges_m,
                    self.azimuth_trig.of(&image.col_azimuth_rad),
                    ColumnOutputs {
                        points: &mut self.points,
                        alpha: &mut self.alpha,
                        alpha_smooth: &mut self.alpha_smooth,
                    },
                );
                label_ground(
                    &self.alpha_smooth,
                    &self.ranges_m,
                    rows,
                    cols,
                    p.ground_start_max_alpha_rad,
                    p.ground_max_delta_alpha_rad,
                    &mut out.ground_mask,
                    &mut self.queue,
                );
                out.obstacle_points.extend(
                    self.ranges_m
                        .iter()
                        .zip(&out.ground_mask)
                        .zip(&self.points)
                        .filter(|((d, g), _)| **d > 0.0 && !**g)
                        .map(|(_, pt)| *pt),
                );
            }
            Stage::Segment => {
                self.segment_count = self.segmenter.label(
                    image,
                    &self.ranges_m,
                    &out.ground_mask,
                    p.segment_theta_rad,
                    &mut self.labels,
                );
            }
            Stage::Boxes => {
                // tan(highest) − tan(lowest) elevation: the vertical extent the
                // lasers span per metre of range.
                let (lo, hi) = image
                    .row_elevation_rad
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(lo, hi), &e| (lo.min(e), hi.max(e)));
                let span = if lo < hi { hi.tan() - lo.tan() } else { 0.0 };
                self.build_clusters(out, span)
            }
        }
    }

    /// `fov_span_per_m`: vertical extent the lasers cover per metre of range.
    fn build_clusters(&mut self, out: &mut PerceptionOutput, fov_span_per_m: f64) {
        let n = self.segment_count as usize;
        // Counting sort of pixels by label keeps row-major order inside a label.
        self.label_start.clear();
        self.label_start.resize(n + 2, 0);
        for &l in &self.labels {
            self.label_start[l as usize + 1] += 1;
        }
        for k in 1..self.label_start.len() {
            self.label_start[k] += self.label_start[k - 1];
        }
        self.by_label.clear();
        self.by_label.resize(self.labels.len(), 0);
        let mut cursor = self.label_start.clone();
        for (i, &l) in self.labels.iter().enumerate() {
            self.by_label[cursor[l as usize]] = i;
            cursor[l as usize] += 1;
        }
        // Clusters are independent: built on rayon's threads and kept in label
        // order, so the output does not depend on the thread count.
        let (by_label, label_start) = (&self.by_label, &self.label_start);
        let (points, params) = (&self.points, &self.params);
        let labels: Vec<usize> = (1..=n)
            .filter(|&l| label_start[l + 1] - label_start[l] >= params.min_cluster_points)
            .collect();
        let clusters: Vec<Option<Cluster>> = labels
            .par_iter()
            .map_init(
                || (Vec::new(), Vec::new()),
                |(footprint, hull), &label| {
                    let pixels = &by_label[label_start[label]..label_start[label + 1]];
                    cluster_of(pixels, points, params, fov_span_per_m, footprint, hull)
                },
            )
            .collect();
        for (label, cluster) in labels.into_iter().zip(clusters) {
            if let Some(c) = cluster {
                self.cluster_segments.push(label as u32);
                out.clusters.push(c);
            }
        }
    }
}

/// One cluster from its pixels (row-major), with scratch buffers for its
/// footprint and hull; `None` when it has no box.
fn cluster_of(
    pixels: &[usize],
    points: &[[f32; 3]],
    params: &PerceptionParams,
    fov_span_per_m: f64,
    footprint: &mut Vec<Vec2>,
    hull: &mut Vec<Vec2>,
) -> Option<Cluster> {
    footprint.clear();
    let (mut z_min, mut z_max, mut sum) = (f64::MAX, f64::MIN, Vec2::zeros());
    let mut nearest_m = f64::MAX;
    for &i in pixels {
        let [x, y, z] = points[i];
        let xy = Vec2::new(f64::from(x), f64::from(y));
        nearest_m = nearest_m.min(xy.norm());
        sum += xy;
        footprint.push(xy);
        z_min = z_min.min(f64::from(z));
        z_max = z_max.max(f64::from(z));
    }
    convex_hull(footprint, hull);
    // A cluster has ≥ 1 pixel here, so its hull is non-empty.
    let obb = min_area_rectangle(hull)?;
    let height_m = z_max - z_min;
    // Close up, the lasers' ±15° cannot see a whole person: at the
    // user's 0.8 m they span 0.43 m of body. Ask only for most of
    // what the lasers can see there.
    let visible_m = CLOSE_HEIGHT_SHARE * fov_span_per_m * nearest_m;
    let is_human = params.is_human_sized_seen(
        2.0 * obb.half_extents_m.x,
        2.0 * obb.half_extents_m.y,
        height_m,
        visible_m,
    );
    Some(Cluster {
        centroid: sum / pixels.len() as f64,
        obb,
        height_m,
        point_count: pixels.len(),
        is_human,
    })
}
