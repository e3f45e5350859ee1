//! Ground-removal scenarios (docs/design.md §4.5): a pitching robot on flat ground and a
//! descending staircase ahead, scored against the scene generator's truth.

use budde_core::perception::testscene::{PitchMotion, Scene, StepDown, SurfaceHit};
use budde_core::perception::{Perception, PerceptionParams, ground};

fn pitching(scan_start_s: f64) -> Scene {
    Scene {
        pitch: PitchMotion {
            amplitude_rad: 5f64.to_radians(),
            frequency_hz: 1.0,
            ..PitchMotion::default()
        },
        scan_start_s,
        ..Scene::default()
    }
}

#[test]
fn pitch_oscillation_on_flat_ground_keeps_ground() {
    // ±5° at 1 Hz, each column its own pitch; ten scans cover one full period.
    let mut perception = Perception::new(PerceptionParams::default());
    let (mut floor, mut missed) = (0usize, 0usize);
    for k in 0..10 {
        let scan = pitching(0.1 * f64::from(k)).render(100 + k as u64);
        let out = perception.process(&scan.image);
        assert!(out.input_error.is_none());
        for (truth, &ground) in scan.truth.iter().zip(&out.ground_mask) {
            if matches!(truth, SurfaceHit::Floor { .. }) {
                floor += 1;
                missed += usize::from(!ground);
            }
        }
    }
    let share = missed as f64 / floor as f64;
    println!(
        "floor pixels {floor}, labelled obstacle {missed} ({:.4}%)",
        100.0 * share
    );
    assert!(
        floor > 50_000,
        "the scene must put many rays on the floor: {floor}"
    );
    assert!(
        share < 0.01,
        "{missed} of {floor} floor pixels labelled obstacle"
    );
}

#[test]
fn level_frame_puts_pitched_floor_at_zero_height() {
    // The gravity alignment: with each column's pitch applied, floor returns sit
    // at z ≈ 0 (2 cm range noise projects to < 1 cm in z at these elevations;
    // tolerance 5 cm). Control: with the pitch withheld (IMU ignored) many floor
    // points are off by more than 10 cm, so this test detects a missing rotation.
    let (mut floor, mut off_with, mut off_without) = (0usize, 0usize, 0usize);
    let mut points = Vec::new();
    for k in 0..10 {
        let scan = pitching(0.1 * f64::from(k) + 0.05).render(7 + k as u64);
        let mut blind = scan.image.clone();
        blind.col_pitch_rad.iter_mut().for_each(|p| *p = 0.0);
        ground::level_points(&scan.image, &scan.image.ranges_m, &mut points);
        let with_pitch = points.clone();
        ground::level_points(&blind, &blind.ranges_m, &mut points);
        for (i, t) in scan.truth.iter().enumerate() {
            if matches!(t, SurfaceHit::Floor { .. }) {
                floor += 1;
                off_with += usize::from(with_pitch[i][2].abs() > 0.05);
                off_without += usize::from(points[i][2].abs() > 0.1);
            }
        }
    }
    println!("floor {floor}: |z| > 5 cm with pitch {off_with}; |z| > 10 cm without {off_without}");
    assert_eq!(off_with, 0);
    assert!(off_without > floor / 4, "{off_without} of {floor}");
}

#[test]
fn descending_stairs_leave_the_near_floor_clear() {
    // Three 0.17 m steps down beginning 3 m ahead; both level and pitching.
    let stairs = StepDown {
        start_x_m: 3.0,
        tread_m: 0.3,
        rise_m: 0.17,
        steps: 3,
    };
    let mut perception = Perception::new(PerceptionParams::default());
    for (k, start) in [0.0, 0.25, 0.5, 0.75].into_iter().enumerate() {
        let mut scene = pitching(start);
        scene.step_down = Some(stairs);
        if k == 0 {
            scene.pitch = PitchMotion::default();
        }
        let scan = scene.render(40 + k as u64);
        let out = perception.process(&scan.image);
        let cols = scan.image.cols;
        let mut near_floor = 0;
        for (i, t) in scan.truth.iter().enumerate() {
            if *t == (SurfaceHit::Floor { level: 0 }) {
                near_floor += 1;
                assert!(
                    out.ground_mask[i],
                    "scan {k}: floor pixel row {} col {} before the stairs labelled obstacle",
                    i / cols,
                    i % cols
                );
            }
        }
        assert!(near_floor > 5_000, "{near_floor}");
        // The obstacle points, in the level frame, are none on the flat floor
        // before the edge (z within 10 cm of 0 and x < 3 m).
        let on_floor = out
            .obstacle_points
            .iter()
            .filter(|p| p[0] < 3.0 && p[2].abs() < 0.1)
            .count();
        assert_eq!(on_floor, 0, "scan {k}");
        let (treads, tread_obstacles) = scan
            .truth
            .iter()
            .zip(&out.ground_mask)
            .filter(|(t, _)| matches!(t, SurfaceHit::Floor { level } if *level > 0))
            .fold((0, 0), |(n, o), (_, g)| (n + 1, o + usize::from(!g)));
        println!(
            "scan {k}: near floor {near_floor} all ground; lower treads {treads}, of which obstacle {tread_obstacles}"
        );
    }
}
