//! People scenarios (docs/design.md §4.5): a person behind the robot, two people side by
//! side, a crowd, and bit-identical output for the same seed.

use budde_core::geom::Vec2;
use budde_core::perception::testscene::{Cylinder, PitchMotion, Scene};
use budde_core::perception::{Perception, PerceptionOutput, PerceptionParams};

fn humans(out: &PerceptionOutput) -> Vec<Vec2> {
    out.clusters
        .iter()
        .filter(|c| c.is_human)
        .map(|c| c.obb.center)
        .collect()
}

#[test]
fn person_two_metres_behind_is_one_human_cluster() {
    let scene = Scene {
        cylinders: vec![Cylinder::person(-2.0, 0.0)],
        ..Scene::default()
    };
    let out = Perception::new(PerceptionParams::default()).process(&scene.render(5).image);
    let h: Vec<_> = out.clusters.iter().filter(|c| c.is_human).collect();
    assert_eq!(h.len(), 1, "clusters: {:#?}", out.clusters);
    let c = h[0];
    println!(
        "person: centre {:?}, size {:.3} x {:.3} m, height {:.3} m, {} points",
        c.obb.center,
        2.0 * c.obb.half_extents_m.x,
        2.0 * c.obb.half_extents_m.y,
        c.height_m,
        c.point_count
    );
    // The visible half of the cylinder: its box centre lies between the front
    // surface (1.75 m) and the axis (2 m); width ≈ the 0.5 m diameter (± 5 cm).
    assert!((c.obb.center - Vec2::new(-1.85, 0.0)).norm() < 0.1);
    assert!((2.0 * c.obb.half_extents_m.x - 0.5).abs() < 0.05);
    // Lasers from −15° to +15° at 1.75–2 m cover z ≈ 0.5 … 1.5 m of the person.
    assert!((0.9..1.2).contains(&c.height_m), "{}", c.height_m);
}

#[test]
fn two_people_side_by_side_are_two_clusters() {
    // Centres 0.8 m apart (0.3 m gap), 2.5 m ahead, robot pitching a little.
    let scene = Scene {
        cylinders: vec![Cylinder::person(2.5, 0.4), Cylinder::person(2.5, -0.4)],
        pitch: PitchMotion {
            amplitude_rad: 3f64.to_radians(),
            frequency_hz: 1.0,
            ..PitchMotion::default()
        },
        ..Scene::default()
    };
    let out = Perception::new(PerceptionParams::default()).process(&scene.render(6).image);
    let mut h = humans(&out);
    h.sort_by(|a, b| a.y.total_cmp(&b.y));
    assert_eq!(h.len(), 2, "clusters: {:#?}", out.clusters);
    assert!((h[0] - Vec2::new(2.35, -0.4)).norm() < 0.15, "{:?}", h[0]);
    assert!((h[1] - Vec2::new(2.35, 0.4)).norm() < 0.15, "{:?}", h[1]);
}

#[test]
fn non_human_shapes_are_rejected() {
    // A 3 m-wide pillar (footprint > 1 m), a 4 cm pole (sides < 0.2 m) and a
    // 0.4 m-high bollard (height < 0.5 m), next to one person as the control.
    let pillar = Cylinder {
        center: Vec2::new(5.0, 0.0),
        radius_m: 1.5,
        height_m: 3.0,
    };
    let pole = Cylinder {
        center: Vec2::new(0.0, 2.5),
        radius_m: 0.04,
        height_m: 2.0,
    };
    let bollard = Cylinder {
        center: Vec2::new(0.0, -2.0),
        radius_m: 0.2,
        height_m: 0.4,
    };
    let scene = Scene {
        cylinders: vec![pillar, pole, bollard, Cylinder::person(-3.0, 0.0)],
        ..Scene::default()
    };
    let out = Perception::new(PerceptionParams::default()).process(&scene.render(8).image);
    let near = |p: Vec2| {
        out.clusters
            .iter()
            .filter(|c| (c.centroid - p).norm() < 1.6)
            .collect::<Vec<_>>()
    };
    let pillar_clusters = near(pillar.center);
    assert!(!pillar_clusters.is_empty(), "the pillar is seen");
    assert!(
        pillar_clusters.iter().all(|c| !c.is_human),
        "{pillar_clusters:#?}"
    );
    for shape in [pole, bollard] {
        assert!(
            out.clusters
                .iter()
                .filter(|c| (c.centroid - shape.center).norm() < 0.5)
                .all(|c| !c.is_human),
            "{shape:?}: {:#?}",
            out.clusters
        );
    }
    let h = humans(&out);
    assert_eq!(h.len(), 1, "{:#?}", out.clusters);
    assert!((h[0] - Vec2::new(-2.85, 0.0)).norm() < 0.1);
}

#[test]
fn crowd_of_people_is_detected() {
    let scene = Scene::crowd(24, 9);
    let out = Perception::new(PerceptionParams::default()).process(&scene.render(9).image);
    let h = humans(&out);
    // Every person who is not hidden behind another should be found, with no
    // extra human clusters: match each detection to its nearest person (< 0.35 m).
    let matched = h
        .iter()
        .filter(|d| {
            scene
                .cylinders
                .iter()
                .any(|c| (c.center - **d).norm() < 0.35)
        })
        .count();
    println!(
        "crowd: {} people, {} human clusters, {} matched",
        scene.cylinders.len(),
        h.len(),
        matched
    );
    assert_eq!(matched, h.len(), "false human detections");
    assert!(h.len() >= 18, "only {} of 24 people found", h.len());
}

#[test]
fn same_seed_gives_bit_identical_output() {
    let run = |seed: u64| {
        let scene = Scene::crowd(20, 3);
        let mut p = Perception::new(PerceptionParams::default());
        let first = p.process(&scene.render(seed).image);
        // A second scan through the same (buffer-reusing) instance.
        let second = p.process(&scene.render(seed + 1).image);
        (first, second)
    };
    let bits = |o: &PerceptionOutput| {
        let mut v: Vec<u64> = o
            .obstacle_points
            .iter()
            .flat_map(|p| p.map(|x| u64::from(x.to_bits())))
            .collect();
        v.extend(o.ground_mask.iter().map(|&g| u64::from(g)));
        for c in &o.clusters {
            v.extend(
                [
                    c.centroid.x,
                    c.centroid.y,
                    c.obb.center.x,
                    c.obb.yaw_rad,
                    c.height_m,
                ]
                .map(f64::to_bits),
            );
            v.push(c.point_count as u64);
        }
        v
    };
    let (a1, a2) = run(77);
    let (b1, b2) = run(77);
    assert_eq!(bits(&a1), bits(&b1));
    assert_eq!(bits(&a2), bits(&b2));
    let (c1, _) = run(78);
    assert_ne!(
        bits(&a1),
        bits(&c1),
        "a different seed must change the noise"
    );
}

/// The clusters are built on rayon's threads: the output must not depend on
/// how many there are (one thread against three, same crowded scan).
#[test]
fn clusters_do_not_depend_on_the_thread_count() {
    let image = Scene::crowd(24, 3).render(3).image;
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
            .install(|| Perception::new(PerceptionParams::default()).process(&image))
    };
    let (one, three) = (on(1), on(3));
    assert!(one.clusters.len() > 10, "{} clusters", one.clusters.len());
    assert_eq!(one, three);
}
