//! The planner's fast collision check against the straightforward one: the
//! tile bounds of [`Footprint::free_margin_m`] against the sample test
//! [`Footprint::is_free`] on random poses and costmaps (the same boolean, and
//! every pose within the margin free), and whole plans with the bounds and
//! skips against plans that sample every sub-step (the same output, exactly).

#![allow(clippy::unwrap_used)] // tests fail loudly by design

use super::*;
use crate::geom::Vec2;
use crate::map::OccupancyGrid;
use crate::planning::costmap::CostmapParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A 3 m corridor along x with a side opening, and random clutter.
fn scene(rng: &mut ChaCha8Rng) -> (OccupancyGrid, Vec<Vec2>) {
    let mut map = OccupancyGrid::filled(400, 200, 0.05, Pose2::new(-10.0, -5.0, 0.0), 100);
    for y in 0..200 {
        for x in 0..400 {
            let p = map.cell_center(x, y);
            if p.y.abs() < 1.5 || (p.x > 2.0 && p.x < 3.5 && p.y > 0.0) {
                map.set(x, y, 0);
            }
        }
    }
    let blobs: Vec<Vec2> = (0..2)
        .map(|_| Vec2::new(rng.random_range(-3.0..5.0), rng.random_range(-1.5..1.5)))
        .collect();
    let scan = (0..300)
        .map(|i| {
            let b = blobs[i % blobs.len()];
            b + Vec2::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2))
        })
        .collect();
    (map, scan)
}

#[test]
fn tile_bounds_agree_with_the_sample_test_and_their_margin_is_sound() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let params = DwaParams::default();
    let (mut free, mut blocked, mut proven) = (0, 0, 0);
    for _ in 0..20 {
        let (map, scan) = scene(&mut rng);
        let robot = Pose2::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-0.5..0.5),
            0.0,
        );
        let mut cm = Costmap::new(CostmapParams::default()).unwrap();
        cm.update(robot, &map, &scan, robot.position());
        let fp = Footprint::new(params.footprint_length_m, params.footprint_width_m, &cm);
        for _ in 0..2000 {
            // Mostly inside the corridor, some off the window and some NaN.
            let x = robot.x_m + rng.random_range(-5.5..5.5);
            let y = rng.random_range(-1.6..1.6);
            let x = if rng.random_bool(0.002) { f64::NAN } else { x };
            let (s, c) = rng.random_range(-4.0..4.0_f64).sin_cos();
            let want = fp.is_free(&cm, x, y, c, s);
            let got = fp.free_margin_m(&cm, x, y, c, s);
            assert_eq!(got.is_some(), want, "pose ({x}, {y}, {c}, {s})");
            if want {
                free += 1;
            } else {
                blocked += 1;
            }
            // Any motion that moves no sample farther than the margin (a
            // translation plus a rotation about the centre, each sample at
            // most the circumscribed radius from it) keeps the footprint free.
            if let Some(m) = got.filter(|&m| m > 0.0) {
                proven += 1;
                for _ in 0..5 {
                    let share = rng.random_range(0.0..1.0);
                    let step_m = 0.999 * share * m;
                    let turn_rad = 0.999 * (1.0 - share) * m / fp.circumscribed_radius_m;
                    let dir = rng.random_range(-3.2..3.2_f64);
                    let (x2, y2) = (x + step_m * dir.cos(), y + step_m * dir.sin());
                    let yaw = s.atan2(c)
                        + if rng.random_bool(0.5) {
                            turn_rad
                        } else {
                            -turn_rad
                        };
                    let (s2, c2) = yaw.sin_cos();
                    assert!(
                        fp.is_free(&cm, x2, y2, c2, s2),
                        "margin {m} from ({x}, {y})"
                    );
                }
            }
        }
    }
    // The poses cover both answers and the bound proves many of them.
    assert!(
        free > 5000 && blocked > 5000,
        "free {free}, blocked {blocked}"
    );
    assert!(proven > 2000, "proven {proven}");
}

#[test]
fn plans_with_bounds_equal_plans_checking_every_sub_step() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let plan = MissionPlan {
        legs: vec![],
        polyline: vec![Vec2::new(-5.0, 0.0), Vec2::new(30.0, 0.0)],
        stations_m: vec![0.0, 35.0],
        pois: vec![],
        cues: vec![],
    };
    let (mut cmds, mut stops) = (0, 0);
    for case in 0..120 {
        let (map, scan) = scene(&mut rng);
        let pose = Pose2::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.25..0.25),
        );
        let mut cm = Costmap::new(CostmapParams::default()).unwrap();
        cm.update(pose, &map, &scan, pose.position());
        let v = rng.random_range(0.0..1.5);
        let w = rng.random_range(-0.8..0.8);
        let v_measured = v + rng.random_range(-0.3..0.3);
        let moving = [MovingObstacle {
            position: Vec2::new(pose.x_m + 3.0, rng.random_range(-0.8..0.8)),
            velocity: Vec2::new(-0.8, 0.0),
            radius_m: 0.3,
        }];
        let moving: &[MovingObstacle] = if case % 3 == 0 { &moving } else { &[] };
        let station = pose.x_m + 5.0;
        let mut fast = Dwa::new(DwaParams::default()).unwrap();
        let got = fast.plan_among(pose, v, w, v_measured, &cm, &plan, station, moving);
        let mut slow = Dwa::new(DwaParams::default()).unwrap();
        slow.ensure_footprint(&cm);
        if let Some((_, f)) = slow.footprint.as_mut() {
            f.exhaustive = true;
        }
        let want = slow.plan_among(pose, v, w, v_measured, &cm, &plan, station, moving);
        assert_eq!(got, want, "case {case}");
        match want {
            DwaOutput::Cmd { .. } => cmds += 1,
            _ => stops += 1,
        }
    }
    assert!(cmds > 30 && stops > 5, "commands {cmds}, stops {stops}");
}

#[test]
fn plans_with_the_people_bounds_equal_plans_testing_every_person_exactly() {
    // Random scenes with up to ten walking people, near and far, some on the
    // edge of the bounds: the cheap rejections (per plan and per step) give
    // the same output, bit for bit, as the exact gap for every person.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let plan = MissionPlan {
        legs: vec![],
        polyline: vec![Vec2::new(-5.0, 0.0), Vec2::new(30.0, 0.0)],
        stations_m: vec![0.0, 35.0],
        pois: vec![],
        cues: vec![],
    };
    let (mut cmds, mut costed, mut dropped) = (0, 0, 0);
    for case in 0..80 {
        let (map, scan) = scene(&mut rng);
        let pose = Pose2::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.25..0.25),
        );
        let mut cm = Costmap::new(CostmapParams::default()).unwrap();
        cm.update(pose, &map, &scan, pose.position());
        let v = rng.random_range(0.0..1.5);
        let w = rng.random_range(-0.8..0.8);
        let people: Vec<MovingObstacle> = (0..rng.random_range(0..=10))
            .map(|_| MovingObstacle {
                position: Vec2::new(
                    pose.x_m + rng.random_range(-2.0..12.0),
                    rng.random_range(-1.4..1.4),
                ),
                velocity: Vec2::new(rng.random_range(-1.5..1.5), rng.random_range(-0.5..0.5)),
                radius_m: rng.random_range(0.2..0.5),
            })
            .collect();
        let station = pose.x_m + 5.0;
        let mut fast = Dwa::new(DwaParams::default()).unwrap();
        let got = fast.plan_among(pose, v, w, v, &cm, &plan, station, &people);
        dropped += people.len() - fast.near.len();
        let mut exact = Dwa::new(DwaParams::default()).unwrap();
        exact.filter_people = false;
        let want = exact.plan_among(pose, v, w, v, &cm, &plan, station, &people);
        assert_eq!(got, want, "case {case}");
        // The people term took part: the same plan without anyone differs.
        let alone = Dwa::new(DwaParams::default()).unwrap().plan_among(
            pose,
            v,
            w,
            v,
            &cm,
            &plan,
            station,
            &[],
        );
        if let DwaOutput::Cmd { .. } = want {
            cmds += 1;
            if alone != want {
                costed += 1;
            }
        }
    }
    assert!(
        cmds > 20 && costed > 5 && dropped > 20,
        "commands {cmds}, changed by people {costed}, dropped {dropped}"
    );
}

#[test]
fn plans_do_not_depend_on_the_thread_count() {
    // The samples are scored in parallel: one thread and three give the same
    // output, bit for bit, on random scenes with walking people.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let plan = MissionPlan {
        legs: vec![],
        polyline: vec![Vec2::new(-5.0, 0.0), Vec2::new(30.0, 0.0)],
        stations_m: vec![0.0, 35.0],
        pois: vec![],
        cues: vec![],
    };
    let mut cmds = 0;
    for case in 0..60 {
        let (map, scan) = scene(&mut rng);
        let pose = Pose2::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-0.2..0.2),
            0.1,
        );
        let mut cm = Costmap::new(CostmapParams::default()).unwrap();
        cm.update(pose, &map, &scan, pose.position());
        let v = rng.random_range(0.0..1.5);
        let w = rng.random_range(-0.8..0.8);
        let people = [MovingObstacle {
            position: Vec2::new(
                pose.x_m + rng.random_range(2.0..8.0),
                rng.random_range(-1.0..1.0),
            ),
            velocity: Vec2::new(-0.8, rng.random_range(-0.3..0.3)),
            radius_m: 0.4,
        }];
        let run = |pool: &rayon::ThreadPool| {
            let mut dwa = Dwa::new(DwaParams::default()).unwrap();
            pool.install(|| dwa.plan_among(pose, v, w, v, &cm, &plan, pose.x_m + 5.0, &people))
        };
        let want = run(&one);
        assert_eq!(run(&three), want, "case {case}");
        cmds += usize::from(matches!(want, DwaOutput::Cmd { .. }));
    }
    assert!(cmds > 20, "commands {cmds}");
}
