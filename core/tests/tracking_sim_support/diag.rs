//! Why people are missed (`TRACKING_SIM_DIAG=1`): per visible person without
//! a confirmed track, is there a human-sized cluster near them, a cluster the
//! human filter rejected (with its size), or nothing; and where the false
//! positive tracks stand. Re-runs perception on the same scan, for diagnosis only.

use budde_core::run::track_score::truth_people;
use budde_core::sim::GroundTruth;
use budde_core::stack::{Inputs, TrackView};

#[derive(Debug, Default)]
pub struct Diag {
    visible_in_range: u64,
    no_confirmed_track: u64,
    human_detection_near: u64,
    non_human_cluster_near: u64,
    nothing_near: u64,
    non_human_sizes: Vec<(f64, f64, f64, usize)>,
    fp_near_person: u64,
    fp_clutter: Vec<(f64, f64)>,
}

pub fn diagnose(
    inputs: &Inputs,
    truth: &GroundTruth,
    hidden: &[u64],
    tracks: &[TrackView],
    d: &mut Diag,
) {
    use budde_core::perception::{Perception, PerceptionParams};
    let Some(scan) = &inputs.scan else { return };
    let out = Perception::new(PerceptionParams::default()).process(scan);
    let people = truth_people(truth);
    for t in tracks
        .iter()
        .filter(|t| t.confirmed && (t.position - truth.robot.position()).norm() <= 10.0)
    {
        let nearest = people
            .iter()
            .map(|p| (p.position - t.position).norm())
            .fold(f64::INFINITY, f64::min);
        if nearest > 0.5 && nearest < 1.0 {
            d.fp_near_person += 1;
        } else if nearest >= 1.0 && d.fp_clutter.len() < 60 {
            d.fp_clutter.push((t.position.x, t.position.y));
        }
    }
    for p in truth_people(truth) {
        if hidden.contains(&p.truth_id) || (p.position - truth.robot.position()).norm() > 10.0 {
            continue;
        }
        d.visible_in_range += 1;
        if tracks
            .iter()
            .any(|t| t.confirmed && (t.position - p.position).norm() <= 0.5)
        {
            continue;
        }
        d.no_confirmed_track += 1;
        let near: Vec<_> = out
            .clusters
            .iter()
            .filter(|c| (truth.robot.transform_point(c.obb.center) - p.position).norm() <= 0.6)
            .collect();
        if near.iter().any(|c| c.is_human) {
            d.human_detection_near += 1;
        } else if let Some(c) = near.first() {
            d.non_human_cluster_near += 1;
            if d.non_human_sizes.len() < 40 {
                d.non_human_sizes.push((
                    2.0 * c.obb.half_extents_m.x,
                    2.0 * c.obb.half_extents_m.y,
                    c.height_m,
                    c.point_count,
                ));
            }
        } else {
            d.nothing_near += 1;
        }
    }
}
