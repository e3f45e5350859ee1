//! One RS16 scan (16 × 1800 rays) in a site-sized world: ~500 wall segments
//! (a 10 × 10 grid of rooms with door gaps), 50 objects, 20 people, grass and
//! step-down regions. Target: ≤ 2 ms a scan. And one scan of the
//! demo world `maps/niguarda/world.toml` with 20 people around the robot, as
//! the dry run casts it (30 m range), on rayon's threads and on one thread
//! (the scan's CPU cost; target ≤ 0.5 ms wall on 2 cores).

use budde_core::geom::Vec2;
use budde_core::sim::{
    GroundConfig, GroundKind, GroundRegionConfig, ObjectConfig, ObjectShape, PersonShape,
    Rs16Params, Rs16Sim, SensorPose, WallConfig, World, WorldConfig,
};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn wall(a: [f64; 2], b: [f64; 2]) -> WallConfig {
    WallConfig {
        polyline: vec![a, b],
        height_m: 2.5,
        thickness_m: 0.15,
    }
}

fn site() -> (WorldConfig, Vec<PersonShape>) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (room_w, room_h) = (8.0, 6.0);
    let mut walls = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            let (x0, y0) = (i as f64 * room_w, j as f64 * room_h);
            let (x1, y1) = (x0 + room_w, y0 + room_h);
            // South wall in two pieces around a 1.2 m door gap, west wall whole,
            // plus a partition: ~5 segments a room.
            walls.push(wall([x0, y0], [x0 + 3.0, y0]));
            walls.push(wall([x0 + 4.2, y0], [x1, y0]));
            walls.push(wall([x0, y0], [x0, y0 + 2.0]));
            walls.push(wall([x0, y0 + 3.2], [x0, y1]));
            walls.push(wall([x0 + 5.0, y1 - 2.0], [x0 + 5.0, y1]));
        }
    }
    let objects = (0..50)
        .map(|k| {
            let c = [rng.random_range(1.0..79.0), rng.random_range(1.0..59.0)];
            if k % 2 == 0 {
                ObjectConfig {
                    shape: ObjectShape::Circle,
                    center: Some(c),
                    radius_m: Some(rng.random_range(0.05..0.4)),
                    polygon: Vec::new(),
                    height_m: rng.random_range(0.5..1.2),
                    label: "bollard".into(),
                }
            } else {
                ObjectConfig {
                    shape: ObjectShape::Polygon,
                    center: None,
                    radius_m: None,
                    polygon: vec![
                        c,
                        [c[0] + 1.2, c[1]],
                        [c[0] + 1.2, c[1] + 0.6],
                        [c[0], c[1] + 0.6],
                    ],
                    height_m: rng.random_range(0.4..1.1),
                    label: "bench".into(),
                }
            }
        })
        .collect();
    let regions = vec![
        GroundRegionConfig {
            kind: GroundKind::Grass,
            polygon: vec![[0.0, -3.0], [80.0, -3.0], [80.0, -1.0], [0.0, -1.0]],
            height_m: 0.0,
        },
        GroundRegionConfig {
            kind: GroundKind::StepDown,
            polygon: vec![[34.0, 31.0], [36.0, 31.0], [36.0, 31.3], [34.0, 31.3]],
            height_m: -0.17,
        },
        GroundRegionConfig {
            kind: GroundKind::StepDown,
            polygon: vec![[34.0, 31.3], [36.0, 31.3], [36.0, 31.6], [34.0, 31.6]],
            height_m: -0.34,
        },
    ];
    let config = WorldConfig {
        name: "bench".into(),
        ground: GroundConfig {
            height_m: 0.0,
            regions,
        },
        walls,
        objects,
        doors: Vec::new(),
        crowd: Default::default(),
    };
    let people = (0..20)
        .map(|_| PersonShape {
            position: Vec2::new(rng.random_range(36.0..48.0), rng.random_range(26.0..34.0)),
            radius_m: 0.25,
            height_m: rng.random_range(1.5..1.9),
        })
        .collect();
    (config, people)
}

fn bench_scan(c: &mut Criterion) {
    let (config, people) = site();
    let world = match World::from_config(&config) {
        Ok(w) => w,
        Err(e) => panic!("bench world is invalid: {e}"),
    };
    let sim = Rs16Sim::new(Rs16Params {
        max_range_m: 100.0,
        ..Rs16Params::default()
    });
    let pose = |col: usize| SensorPose {
        x_m: 42.5 + 1e-4 * col as f64,
        y_m: 30.5,
        yaw_rad: 0.3,
        pitch_rad: 0.02 * (col as f64 * 0.01).sin(),
        roll_rad: 0.0,
        ground_z_m: 0.0,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    c.bench_function("rs16_scan_site_500_walls_50_objects_20_people", |b| {
        b.iter(|| sim.scan(&world, &people, pose, &mut rng))
    });
    // Same scan without people: the static world's share of the cost.
    c.bench_function("rs16_scan_site_no_people", |b| {
        b.iter(|| sim.scan(&world, &[], pose, &mut rng))
    });
}

/// This thread's time on a CPU, from `/proc/thread-self/schedstat` (Linux):
/// on a shared, loaded machine wall time also counts time spent waiting for
/// a core; this does not. `None` elsewhere.
fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// The calling thread's CPU time only: since the columns are cast on rayon's
/// threads this is the share left on this thread, not the scan's cost; the
/// wall-time benches above are the figure to read.
fn bench_scan_cpu_time(c: &mut Criterion) {
    let (config, people) = site();
    let world = match World::from_config(&config) {
        Ok(w) => w,
        Err(e) => panic!("bench world is invalid: {e}"),
    };
    let sim = Rs16Sim::new(Rs16Params {
        max_range_m: 100.0,
        ..Rs16Params::default()
    });
    let pose = |col: usize| SensorPose {
        x_m: 42.5 + 1e-4 * col as f64,
        y_m: 30.5,
        yaw_rad: 0.3,
        pitch_rad: 0.02 * (col as f64 * 0.01).sin(),
        roll_rad: 0.0,
        ground_z_m: 0.0,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    c.bench_function("rs16_scan_site_cpu_time", |b| {
        b.iter_custom(|iters| {
            let wall = Instant::now();
            let cpu0 = thread_cpu_time();
            for _ in 0..iters {
                std::hint::black_box(sim.scan(&world, &people, pose, &mut rng));
            }
            match (cpu0, thread_cpu_time()) {
                (Some(a), Some(b)) => b.saturating_sub(a),
                _ => wall.elapsed(),
            }
        })
    });
}

/// The demo world and 20 people within 8 m of a pose on the entrance path.
fn niguarda() -> Option<(World, Vec<PersonShape>)> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../maps/niguarda/world.toml");
    let world = World::from_config(&WorldConfig::load(&path).ok()?).ok()?;
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let people = (0..20)
        .map(|_| PersonShape {
            position: Vec2::new(
                45.0 + rng.random_range(-8.0..8.0),
                37.75 + rng.random_range(-3.0..3.0),
            ),
            radius_m: 0.25,
            height_m: rng.random_range(1.5..1.9),
        })
        .collect();
    Some((world, people))
}

fn bench_scan_niguarda(c: &mut Criterion) {
    let Some((world, people)) = niguarda() else {
        eprintln!("demo world not found: skipping rs16_scan_niguarda");
        return;
    };
    let sim = Rs16Sim::new(Rs16Params {
        max_range_m: 30.0,
        ..Rs16Params::default()
    });
    // The robot driving at 1 m/s along the corridor, pitching a little.
    let pose = |col: usize| SensorPose {
        x_m: 45.0 + 1e-4 * col as f64,
        y_m: 37.75,
        yaw_rad: 0.05,
        pitch_rad: 0.03 * (col as f64 * 0.01).sin(),
        roll_rad: 0.0,
        ground_z_m: 0.0,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    c.bench_function("rs16_scan_niguarda_20_people", |b| {
        b.iter(|| sim.scan(&world, &people, pose, &mut rng))
    });
    let Ok(one) = rayon::ThreadPoolBuilder::new().num_threads(1).build() else {
        eprintln!("no one-thread pool: skipping rs16_scan_niguarda_one_thread");
        return;
    };
    c.bench_function("rs16_scan_niguarda_20_people_one_thread", |b| {
        b.iter(|| one.install(|| sim.scan(&world, &people, pose, &mut rng)))
    });
}

criterion_group!(
    benches,
    bench_scan,
    bench_scan_cpu_time,
    bench_scan_niguarda
);
criterion_main!(benches);
