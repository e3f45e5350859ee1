//! Shared fixtures: the scripted L-shaped drive and a small hospital graph.
#![allow(dead_code)] // Each test binary uses a different subset.

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::routes::RouteGraph;
use budde_recorder::route::{TeleopScript, drive_unicycle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

pub const MAP_SHA: &str = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
pub const RECORDED_AT: &str = "2026-12-13T10:00:00Z";

/// Straight 20 m at 1 m/s, a 90° left arc of radius 1 m, straight 10 m.
/// From (0, 0) heading +x it ends at (21, 11) heading +y.
pub const L_SCRIPT: &str = r#"
start = "bar"
end = { new_poi = "pharmacy" }
two_way = true
environment = "indoor"
[[commands]]
duration_s = 20.0
v_mps = 1.0
omega_rps = 0.0
[[commands]]
duration_s = 3.141592653589793
v_mps = 0.5
omega_rps = 0.5
[[commands]]
duration_s = 10.0
v_mps = 1.0
omega_rps = 0.0
"#;

pub fn l_script() -> TeleopScript {
    TeleopScript::parse(L_SCRIPT, "l.toml").expect("valid script")
}

/// The true poses of the L drive at 10 Hz.
pub fn l_drive_truth() -> Vec<(f64, Pose2)> {
    drive_unicycle(Pose2::default(), &l_script(), 0.1)
}

/// The L drive as localization reports it: 1 cm (σ) position noise, 0.3° heading noise.
pub fn l_drive_noisy(seed: u64) -> Vec<(f64, Pose2)> {
    add_noise(&l_drive_truth(), seed, 0.01, 0.3f64.to_radians())
}

pub fn add_noise(
    poses: &[(f64, Pose2)],
    seed: u64,
    sigma_m: f64,
    sigma_rad: f64,
) -> Vec<(f64, Pose2)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pos = Normal::new(0.0, sigma_m).expect("sigma");
    let yaw = Normal::new(0.0, sigma_rad).expect("sigma");
    poses
        .iter()
        .map(|(t, p)| {
            (
                *t,
                Pose2::new(
                    p.x_m + pos.sample(&mut rng),
                    p.y_m + pos.sample(&mut rng),
                    p.yaw_rad + yaw.sample(&mut rng),
                ),
            )
        })
        .collect()
}

/// `bar` (id 0) near the drive's start, a far junction (id 1), optionally `pharmacy` (id 2).
pub fn hospital(pharmacy_at: Option<Vec2>) -> RouteGraph {
    let mut g = RouteGraph::new("hospital");
    g.add_node(0, Vec2::new(0.2, -0.1), Some("bar"))
        .expect("bar");
    g.add_node(1, Vec2::new(50.0, 50.0), None)
        .expect("junction");
    if let Some(p) = pharmacy_at {
        g.add_node(2, p, Some("pharmacy")).expect("pharmacy");
    }
    g
}

/// Quality that varies along the drive, so min and mean are non-trivial.
pub fn quality_at(i: usize) -> f64 {
    0.7 + 0.25 * ((i as f64) * 0.1).sin().abs()
}
