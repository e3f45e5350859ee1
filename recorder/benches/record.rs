//! Cost of finishing a recording (decimate, Douglas–Peucker, snap, validate)
//! and of a diff, on a 1 km drive at 10 Hz (10 001 poses, 1 cm noise).

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::routes::RouteGraph;
use budde_recorder::route::diff::edge_diff;
use budde_recorder::route::{EndPoint, RecorderParams, RecordingSession, StartPoint};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const MAP_SHA: &str = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

/// A 1 km drive at 1 m/s whose heading swings ±0.8 rad (a gently winding corridor).
fn drive() -> Vec<(f64, Pose2)> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let noise = Normal::new(0.0, 0.01).expect("sigma");
    let mut pose = Pose2::default();
    let mut out = Vec::new();
    for i in 0..=10_000 {
        let t = i as f64 * 0.1;
        out.push((
            t,
            Pose2::new(
                pose.x_m + noise.sample(&mut rng),
                pose.y_m + noise.sample(&mut rng),
                pose.yaw_rad,
            ),
        ));
        pose.yaw_rad = 0.8 * (t * 0.05).sin();
        pose.x_m += 0.1 * pose.yaw_rad.cos();
        pose.y_m += 0.1 * pose.yaw_rad.sin();
    }
    out
}

fn bench(c: &mut Criterion) {
    let poses = drive();
    let mut graph = RouteGraph::new("bench");
    graph
        .add_node(0, Vec2::new(0.0, 0.0), Some("start"))
        .expect("node");
    let record = || {
        let mut s = RecordingSession::start_in_memory(
            graph.clone(),
            RecorderParams::default(),
            StartPoint::ExistingNode(0),
        )
        .expect("start");
        for (t, p) in &poses {
            s.push_pose(*t, *p, 0.9).expect("push");
        }
        s.finish(
            EndPoint::NewPoi("end".into()),
            true,
            "2026-12-13T10:00:00Z".into(),
            MAP_SHA.into(),
        )
        .expect("finish")
    };
    c.bench_function("record_1km_two_way", |b| b.iter(record));
    let route = record();
    let line = &route.edges[0].polyline;
    let shifted: Vec<Vec2> = line.iter().map(|p| p + Vec2::new(0.0, 0.3)).collect();
    println!("1 km drive: {} polyline points", line.len());
    c.bench_function("diff_1km", |b| b.iter(|| edge_diff(1, line, 2, &shifted)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
