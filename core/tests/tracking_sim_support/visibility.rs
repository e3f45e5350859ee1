//! Which simulated people the RS16 can see (scoring only, never fed to the stack).

use budde_core::geom::Vec2;
use budde_core::sim::{GroundTruth, PersonTruth, World};

/// Rays tried across a person's width for the visibility test.
const VISIBILITY_RAYS: usize = 7;
/// A person is visible when at least this many of those rays reach them.
const VISIBILITY_MIN_RAYS: usize = 3;

/// Ids of the people hidden from the LiDAR: fewer than 3 of 7 rays from the
/// sensor to points across their width reach them past the other people's
/// discs and the world's solids. Simplified: a 2-D test (heights ignored:
/// the RS16 at 1 m sees over nobody taller than ~1.2 m nearby), for scoring only.
pub fn hidden_people(world: &World, truth: &GroundTruth, lidar_x_m: f64) -> Vec<u64> {
    let eye = truth.robot.transform_point(Vec2::new(lidar_x_m, 0.0));
    let people: Vec<&PersonTruth> = std::iter::once(&truth.user)
        .chain(&truth.pedestrians)
        .collect();
    people
        .iter()
        .filter(|target| {
            let to = target.position - eye;
            let n = to.norm();
            if n < 1e-6 {
                return false;
            }
            let across = Vec2::new(-to.y, to.x) / n;
            let half = (VISIBILITY_RAYS / 2) as f64;
            let reaching = (0..VISIBILITY_RAYS)
                .filter(|k| {
                    let offset = (*k as f64 - half) / half * 0.9 * target.radius_m;
                    let aim = target.position + across * offset;
                    !world.segment_hits_solid(eye, aim)
                        && people.iter().all(|o| {
                            o.id == target.id
                                || segment_point_distance(eye, aim, o.position) > o.radius_m
                        })
                })
                .count();
            reaching < VISIBILITY_MIN_RAYS
        })
        .map(|p| p.id)
        .collect()
}

fn segment_point_distance(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared().max(1e-12)).clamp(0.0, 1.0);
    (a + ab * t - p).norm()
}
