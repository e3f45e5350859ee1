//! One localization tick (docs/design.md §4.7): EKF prediction + correlative scan match
//! of a 360-point scan + update + quality, on the synthetic indoor map of the
//! tests. Target: ≤ 2 ms median. Also the match alone and the field build.

#[path = "../tests/localization_support/mod.rs"]
mod localization_support;

use budde_core::geom::Pose2;
use budde_core::localization::RelocalizeParams;
use budde_core::localization::relocalize::Relocalizer;
use budde_core::localization::{
    LocalizationInput, LocalizationParams, Localizer, MatcherParams, match_scan,
};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use localization_support::indoor_map;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let grid = indoor_map();
    let field = grid.field();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let pose = Pose2::new(16.5, 3.2, 0.2);
    let scan = grid.scan(pose, 360, 12.0, 0.02, &mut rng);
    assert!(scan.len() >= 300, "indoor scan hits walls");
    let mut loc = Localizer::new(LocalizationParams::default(), pose);
    let input = LocalizationInput {
        dt_s: 0.1,
        odom_v_mps: 0.0,
        odom_yaw_rate_rps: 0.0,
        imu_yaw_rate_rps: 0.0,
        scan_points: &scan,
        gnss: None,
    };
    c.bench_function("localization_step_360_points", |b| {
        b.iter(|| black_box(loc.step(black_box(&input), &field)))
    });
    let predicted = Pose2::new(16.6, 3.1, 0.25);
    c.bench_function("match_scan_360_points", |b| {
        b.iter(|| {
            black_box(match_scan(
                &field,
                black_box(&scan),
                predicted,
                &MatcherParams::default(),
            ))
        })
    });
    // One tick of the wide relocalization sweep (8000 hypotheses × 90 points).
    let points = budde_core::localization::matcher::usable_points(&scan, 400);
    let mut fresh = Relocalizer::new(RelocalizeParams::default());
    fresh.start(Pose2::new(13.5, 5.0, 0.0));
    c.bench_function("relocalize_sweep_tick", |b| {
        b.iter_batched(
            || fresh.clone(),
            |mut r| black_box(r.step(&field, &points, Pose2::default(), &MatcherParams::default())),
            BatchSize::SmallInput,
        )
    });
    c.bench_function("likelihood_field_640x440", |b| {
        b.iter(|| black_box(grid.field()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
