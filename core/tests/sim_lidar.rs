//! RS16 simulation (docs/design.md §4.5, §5) against closed forms: the floor ring of each
//! laser, its shift with the robot's pitch, a wall, a person, a step-down
//! region; noise and quantization statistics; bit-identical scans per seed.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use budde_core::geom::Vec2;
use budde_core::sim::{HitKind, PersonShape, Rs16Params, Rs16Sim, SensorPose, World, WorldConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn world(toml: &str) -> World {
    World::from_config(&WorldConfig::from_toml_str(toml).unwrap()).unwrap()
}

/// Exact sensor: no noise, no quantization (ranges then differ from the closed
/// form only by f32 rounding: tolerance 1e-4 m at ≤ 60 m).
fn exact_params() -> Rs16Params {
    Rs16Params {
        range_noise_sigma_m: 0.0,
        quantization_m: 0.0,
        max_range_m: 100.0,
        ..Rs16Params::default()
    }
}

const F32_TOL_M: f64 = 1e-4;

fn still(pitch_rad: f64) -> impl Fn(usize) -> SensorPose {
    move |_| SensorPose {
        pitch_rad,
        ..SensorPose::default()
    }
}

#[test]
fn layout_is_sixteen_rows_top_first_and_1800_columns() {
    let sim = Rs16Sim::new(Rs16Params::default());
    let scan = sim.scan(
        &world("name = \"e\"\n"),
        &[],
        still(0.0),
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    assert_eq!((scan.rows, scan.cols), (16, 1800));
    assert_eq!(scan.ranges_m.len(), 16 * 1800);
    assert!((scan.row_elevation_rad[0] - 15f64.to_radians()).abs() < 1e-12);
    assert!((scan.row_elevation_rad[15] + 15f64.to_radians()).abs() < 1e-12);
    assert_eq!(scan.col_azimuth_rad[0], 0.0);
    assert!(
        (scan.col_azimuth_rad[1] + 0.2f64.to_radians()).abs() < 1e-12,
        "clockwise"
    );
    assert!((scan.col_azimuth_rad[450] + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!((sim.column_time_s(900) - 0.05).abs() < 1e-12);
}

#[test]
fn flat_floor_ring_per_laser() {
    let sim = Rs16Sim::new(exact_params());
    let scan = sim.scan(
        &world("name = \"e\"\n"),
        &[],
        still(0.0),
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    for row in 0..16 {
        let e = scan.row_elevation_rad[row];
        for col in [0, 333, 900, 1799] {
            let r = f64::from(scan.range_m(row, col));
            if e < 0.0 {
                let expected = 1.0 / (-e).sin();
                assert!(
                    (r - expected).abs() < F32_TOL_M,
                    "row {row}: {r} vs {expected}"
                );
                assert_eq!(scan.truth[row * 1800 + col], Some(HitKind::Ground));
            } else {
                assert_eq!(r, 0.0, "upward laser sees nothing");
                assert_eq!(scan.truth[row * 1800 + col], None);
            }
        }
    }
}

#[test]
fn pitch_moves_the_ground_ring_as_predicted() {
    // Nose down by p: the sensor (1 m up the body) sits at height cos p; a
    // forward ray's depression grows to p − e, a backward ray's shrinks to −e − p.
    let p = 3f64.to_radians();
    let sim = Rs16Sim::new(exact_params());
    let scan = sim.scan(
        &world("name = \"e\"\n"),
        &[],
        still(p),
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    let h = p.cos();
    for row in 8..16 {
        let e = scan.row_elevation_rad[row];
        let fwd = f64::from(scan.range_m(row, 0));
        let back = f64::from(scan.range_m(row, 900));
        let expected_fwd = h / (p - e).sin();
        assert!(
            (fwd - expected_fwd).abs() < F32_TOL_M,
            "row {row} fwd {fwd} vs {expected_fwd}"
        );
        if -e - p > 0.0 {
            let expected_back = h / (-e - p).sin();
            assert!(
                (back - expected_back).abs() < F32_TOL_M,
                "row {row} back {back}"
            );
        } else {
            assert_eq!(back, 0.0);
        }
    }
    // The +1° laser now reaches the floor ahead (p > 1°).
    let row_up1 = 7;
    assert!((scan.row_elevation_rad[row_up1] - 1f64.to_radians()).abs() < 1e-12);
    let expected = h / (p - 1f64.to_radians()).sin();
    assert!((f64::from(scan.range_m(row_up1, 0)) - expected).abs() < F32_TOL_M);
    assert_eq!(scan.col_pitch_rad[17], p);
}

#[test]
fn per_column_pose_is_honoured() {
    // Pitch that changes with the column: each column matches its own closed form.
    let sim = Rs16Sim::new(exact_params());
    let pitch = |c: usize| 0.05 * (c as f64 / 1800.0);
    let scan = sim.scan(
        &world("name = \"e\"\n"),
        &[],
        |c| SensorPose {
            pitch_rad: pitch(c),
            ..SensorPose::default()
        },
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    for c in [0usize, 10] {
        let p = pitch(c);
        let e = scan.row_elevation_rad[15];
        let a = scan.col_azimuth_rad[c];
        // Forward-ish column: depression of the ray = asin of −z component.
        let dz = -(p.sin() * e.cos() * a.cos()) + p.cos() * e.sin();
        let expected = p.cos() / -dz;
        let r = f64::from(scan.range_m(15, c));
        assert!(
            (r - expected).abs() < F32_TOL_M,
            "col {c}: {r} vs {expected}"
        );
    }
}

#[test]
fn wall_and_person_ranges() {
    let w = world(
        r#"
name = "t"
[[walls]]
polyline = [[5.0, -10.0], [5.0, 10.0]]
height_m = 2.5
thickness_m = 0.2
"#,
    );
    let people = [PersonShape {
        position: Vec2::new(-2.0, 0.0),
        radius_m: 0.25,
        height_m: 1.7,
    }];
    let sim = Rs16Sim::new(exact_params());
    let scan = sim.scan(&w, &people, still(0.0), &mut ChaCha8Rng::seed_from_u64(1));
    // +1° laser (row 7), column 0: wall face 4.9 m ahead.
    let e = scan.row_elevation_rad[7];
    assert!((f64::from(scan.range_m(7, 0)) - 4.9 / e.cos()).abs() < F32_TOL_M);
    assert_eq!(scan.truth[7 * 1800], Some(HitKind::Wall));
    // Column 900 looks backwards: person's surface 1.75 m away.
    assert!((f64::from(scan.range_m(7, 900)) - 1.75 / e.cos()).abs() < F32_TOL_M);
    assert_eq!(scan.truth[7 * 1800 + 900], Some(HitKind::Person(0)));
}

#[test]
fn step_down_beyond_its_edge_gives_longer_ground_ranges() {
    let w = world(
        r#"
name = "t"
[[ground.regions]]
kind = "step_down"
polygon = [[3.0, -20.0], [200.0, -20.0], [200.0, 20.0], [3.0, 20.0]]
height_m = -0.34
"#,
    );
    let sim = Rs16Sim::new(exact_params());
    let scan = sim.scan(&w, &[], still(0.0), &mut ChaCha8Rng::seed_from_u64(1));
    for row in 8..16 {
        let e = -scan.row_elevation_rad[row];
        // All downward lasers land beyond x = 3 m ahead (1 / tan 15° = 3.73 m).
        let ahead = f64::from(scan.range_m(row, 0));
        let behind = f64::from(scan.range_m(row, 900));
        assert!((ahead - 1.34 / e.sin()).abs() < F32_TOL_M, "row {row}");
        assert!((behind - 1.0 / e.sin()).abs() < F32_TOL_M, "row {row}");
        assert!(ahead > behind);
        assert_eq!(scan.truth[row * 1800], Some(HitKind::StepDown));
    }
}

#[test]
fn noise_and_quantization_statistics() {
    // Residuals of the noisy scan against the exact one: mean ≈ 0, std ≈
    // √(σ² + q²/12) = 0.02005 m; with N ≈ 14 000 samples the standard error of
    // the std is ≈ 0.02 / √(2N) ≈ 1.2e-4, so a 5 % band is > 8 standard errors.
    let w = world("name = \"e\"\n");
    let exact =
        Rs16Sim::new(exact_params()).scan(&w, &[], still(0.0), &mut ChaCha8Rng::seed_from_u64(1));
    let noisy_params = Rs16Params {
        max_range_m: 100.0,
        ..Rs16Params::default()
    };
    let noisy =
        Rs16Sim::new(noisy_params).scan(&w, &[], still(0.0), &mut ChaCha8Rng::seed_from_u64(2));
    let res: Vec<f64> = exact
        .ranges_m
        .iter()
        .zip(&noisy.ranges_m)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| f64::from(*b) - f64::from(*a))
        .collect();
    assert!(res.len() > 14_000);
    let n = res.len() as f64;
    let mean = res.iter().sum::<f64>() / n;
    let std = (res.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let expected = (0.02f64.powi(2) + 0.005f64.powi(2) / 12.0).sqrt();
    assert!(mean.abs() < 5e-4, "mean {mean}");
    assert!(
        (std / expected - 1.0).abs() < 0.05,
        "std {std} vs {expected}"
    );
    // Quantized to 5 mm: every range is a multiple of 0.005 (f32 rounding aside).
    for &r in noisy.ranges_m.iter().filter(|r| **r > 0.0) {
        let k = f64::from(r) / 0.005;
        assert!((k - k.round()).abs() < 1e-3, "{r}");
    }
}

#[test]
fn range_gates_drop_near_and_far_returns() {
    let w = world("name = \"e\"\n");
    let params = Rs16Params {
        max_range_m: 5.0,
        min_range_m: 4.0,
        ..exact_params()
    };
    let scan = Rs16Sim::new(params).scan(&w, &[], still(0.0), &mut ChaCha8Rng::seed_from_u64(1));
    // −15° lands at 3.86 m (< min), −13° at 4.45 m (kept), −11° at 5.24 m (> max).
    assert_eq!(scan.range_m(15, 0), 0.0);
    assert!(scan.range_m(14, 0) > 0.0);
    assert_eq!(scan.range_m(13, 0), 0.0);
}

#[test]
fn same_seed_gives_bit_identical_scans() {
    let w = world(
        r#"
name = "t"
[[walls]]
polyline = [[5.0, -10.0], [5.0, 10.0], [-5.0, 10.0]]
height_m = 2.5
thickness_m = 0.2
"#,
    );
    let sim = Rs16Sim::new(Rs16Params::default());
    let pose = |c: usize| SensorPose {
        x_m: 0.001 * c as f64,
        pitch_rad: 0.02,
        ..SensorPose::default()
    };
    let a = sim.scan(&w, &[], pose, &mut ChaCha8Rng::seed_from_u64(42));
    let b = sim.scan(&w, &[], pose, &mut ChaCha8Rng::seed_from_u64(42));
    let c = sim.scan(&w, &[], pose, &mut ChaCha8Rng::seed_from_u64(43));
    let bits =
        |s: &budde_core::sim::SimScan| s.ranges_m.iter().map(|r| r.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.truth, b.truth);
    assert_ne!(bits(&a), bits(&c), "another seed gives other noise");
}

#[test]
fn non_finite_pose_gives_an_empty_column() {
    let w = world("name = \"e\"\n");
    let sim = Rs16Sim::new(exact_params());
    let scan = sim.scan(
        &w,
        &[],
        |c| SensorPose {
            pitch_rad: if c == 5 { f64::NAN } else { 0.0 },
            ..SensorPose::default()
        },
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    assert!((0..16).all(|r| scan.range_m(r, 5) == 0.0));
    assert!(scan.range_m(15, 6) > 0.0);
}

#[test]
fn scan_matches_independent_per_ray_casts() {
    // Second method: rebuild every ray with nalgebra's Euler rotations
    // (R = Rz(yaw)·Ry(pitch)·Rx(roll), the same convention: +pitch nose down)
    // and cast it alone with World::raycast (no per-column culling).
    use nalgebra::{Rotation3, Vector3};
    let w = world(
        r#"
name = "t"
[[ground.regions]]
kind = "step_down"
polygon = [[4.0, -3.0], [9.0, -3.0], [9.0, 3.0], [4.0, 3.0]]
height_m = -0.17
[[ground.regions]]
kind = "grass"
polygon = [[-9.0, -9.0], [-2.0, -9.0], [-2.0, -4.0], [-9.0, -4.0]]
[[walls]]
polyline = [[-12.0, -12.0], [12.0, -12.0], [12.0, 12.0], [-12.0, 12.0], [-12.0, -12.0]]
height_m = 2.5
thickness_m = 0.2
[[objects]]
shape = "circle"
center = [2.0, 3.0]
radius_m = 0.3
height_m = 0.9
[[objects]]
shape = "polygon"
polygon = [[-4.0, 1.0], [-2.0, 1.0], [-2.0, 2.0], [-3.0, 1.5], [-4.0, 2.0]]
height_m = 1.1
"#,
    );
    let people: Vec<PersonShape> = (0..8)
        .map(|k| {
            let a = k as f64 * 0.8;
            PersonShape {
                position: Vec2::new(3.0 * a.cos(), 3.0 * a.sin()),
                radius_m: 0.25,
                height_m: 1.6 + 0.03 * k as f64,
            }
        })
        .collect();
    let mut params = exact_params();
    params.mount.x_m = 0.1;
    params.mount.pitch_rad = 0.02;
    params.mount.yaw_rad = 0.1;
    let sim = Rs16Sim::new(params.clone());
    let pose = |c: usize| SensorPose {
        x_m: 0.5 + 1e-4 * c as f64,
        y_m: -0.3,
        yaw_rad: 0.7,
        pitch_rad: 0.05 * (c as f64 * 0.01).sin(),
        roll_rad: 0.03,
        ground_z_m: 0.0,
    };
    let scan = sim.scan(&w, &people, pose, &mut ChaCha8Rng::seed_from_u64(1));
    let mount_rot = Rotation3::from_euler_angles(0.0, params.mount.pitch_rad, params.mount.yaw_rad);
    let mut checked = 0;
    for c in (0..1800).step_by(7) {
        let p = pose(c);
        let body = Rotation3::from_euler_angles(p.roll_rad, p.pitch_rad, p.yaw_rad);
        let o = Vector3::new(p.x_m, p.y_m, p.ground_z_m)
            + body * Vector3::new(params.mount.x_m, params.mount.y_m, params.mount.z_m);
        for r in 0..16 {
            let (e, a) = (scan.row_elevation_rad[r], scan.col_azimuth_rad[c]);
            let d = body * mount_rot * Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
            let reference = w.raycast(
                [o.x, o.y, o.z],
                [d.x, d.y, d.z],
                params.max_range_m,
                &people,
            );
            let got = scan.range_m(r, c);
            match reference {
                Some(h) if h.range_m >= params.min_range_m => {
                    assert!((f64::from(got) - h.range_m).abs() < F32_TOL_M, "({r}, {c})");
                    assert_eq!(scan.truth[r * 1800 + c], Some(h.kind), "({r}, {c})");
                }
                Some(_) => assert_eq!(got, 0.0),
                None => assert_eq!(scan.truth[r * 1800 + c], None, "({r}, {c})"),
            }
            checked += 1;
        }
    }
    assert!(checked > 4000);
    let seen_people = scan
        .truth
        .iter()
        .filter(|t| matches!(t, Some(HitKind::Person(_))))
        .count();
    assert!(seen_people > 100, "people are in view: {seen_people}");
}
