//! One tracker update with 20 people (docs/design.md §4.6; target ≤ 0.2 ms): a warmed-up
//! tracker holding 20 confirmed tracks receives the next scan's 20 detections.

#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

use budde_core::geom::Vec2;
use budde_core::tracking::{Detection, Tracker, TrackerParams};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// 20 people on a 5 × 4 grid (1.5 m apart) walking diagonally at 1 m/s, with a
/// deterministic ±3 cm jitter so the filters see non-trivial innovations.
fn scan(k: usize) -> Vec<Detection> {
    (0..20)
        .map(|i| {
            let base = Vec2::new((i % 5) as f64 * 1.5 - 3.0, (i / 5) as f64 * 1.5 - 2.0);
            let t = 0.1 * k as f64;
            let jitter = 0.03 * ((i * 7 + k * 13) % 11) as f64 / 10.0 - 0.015;
            Detection::person_at(base + Vec2::new(0.7, 0.7) * t + Vec2::new(jitter, -jitter))
        })
        .collect()
}

fn bench_update(c: &mut Criterion) {
    let mut warm = Tracker::new(TrackerParams::default());
    for k in 0..20 {
        warm.update(&scan(k), 0.1);
    }
    assert_eq!(warm.tracks().iter().filter(|t| t.confirmed).count(), 20);
    let next = scan(20);
    c.bench_function("tracker_update_20_people", |b| {
        b.iter_batched(
            || warm.clone(),
            |mut tr| {
                black_box(tr.update(black_box(&next), 0.1).len());
                tr
            },
            BatchSize::SmallInput,
        );
    });
}

criterion_group!(benches, bench_update);
criterion_main!(benches);
