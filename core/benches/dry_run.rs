//! The whole dry run entrance → cardiology, seed 5 (which arrives), nominal
//! crowd, LiDAR simulated: docs/design.md §5 "faster than real time", target
//! ≥ 50× real time (stretch 100×). Criterion times whole runs; the speed-up
//! (simulated seconds per wall second) is printed per run. The run loop and
//! its parallel stages run on rayon's threads, both cores, the idle one
//! polling for work (`run_eager`), as `budde run` runs it.

#![allow(clippy::unwrap_used)] // benchmark setup fails loudly

#[path = "common/demo_site.rs"]
mod demo_site;

use std::time::{Duration, Instant};

use budde_core::run::{Outcome, run_eager};
use budde_core::sim::CrowdLevel;
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    if demo_site::dry_run(5, CrowdLevel::Nominal).is_none() {
        eprintln!("demo site not found: skipping dry_run");
        return;
    }
    let mut group = c.benchmark_group("dry_run");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(60));
    group.bench_function("entrance_to_cardiology_seed5_lidar_wall", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let mut run = demo_site::dry_run(5, CrowdLevel::Nominal).unwrap();
                let wall = Instant::now();
                let summary = run_eager(|| run.run(&mut []));
                let spent = wall.elapsed();
                assert_eq!(summary.outcome, Outcome::Arrived, "seed 5 arrives");
                eprintln!(
                    "dry run: {:.1} s simulated in {:.2} s wall: {:.1}× real time",
                    summary.sim_time_s,
                    spent.as_secs_f64(),
                    summary.sim_time_s / spent.as_secs_f64()
                );
                total += spent;
            }
            total
        })
    });
    group.finish();
    // The run's simulated time, beside criterion's estimates, for the real-time
    // factor of docs/benchmarks.md (`tests/bench-report.py`).
    if let Some(summary) = demo_site::dry_run(5, CrowdLevel::Nominal).map(|mut r| r.run(&mut [])) {
        let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(
            || std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target"),
            std::path::PathBuf::from,
        );
        let dir = target.join("criterion/dry_run/entrance_to_cardiology_seed5_lidar_wall");
        let _ = std::fs::create_dir_all(&dir).and_then(|()| {
            std::fs::write(
                dir.join("simulated_s.txt"),
                format!("{}\n", summary.sim_time_s),
            )
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
