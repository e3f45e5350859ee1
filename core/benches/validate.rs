//! Validating the whole bundled demo site (target ≤ 100 ms, release, one core).
//! Both 3000 × 2000 maps are decoded in full (missions carry them); the 8-bit gray
//! fast path of `map::load_map` took this from 133 ms to 15 ms.

use budde_core::config::validate::validate_paths;
use criterion::{Criterion, criterion_group, criterion_main};
use std::path::PathBuf;

fn bench(c: &mut Criterion) {
    let missions = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../missions");
    let report = validate_paths(std::slice::from_ref(&missions));
    assert_eq!(report.error_count(), 0, "{:?}", report.diagnostics);
    c.bench_function("validate_demo_site", |b| {
        b.iter(|| validate_paths(std::hint::black_box(std::slice::from_ref(&missions))));
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
