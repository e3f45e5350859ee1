//! Load time of a real Nav2 map (warehouse: 1006 × 1674 px PGM) and save time of
//! the grid (docs/design.md §3 "Maps"). Run: `cargo bench -p budde-core --bench map_load`.

#![allow(clippy::unwrap_used)] // a benchmark setup failure should stop the run

use std::hint::black_box;
use std::path::PathBuf;

use budde_core::map::{ImageFormat, load_map, save_map};
use criterion::{Criterion, criterion_group, criterion_main};

/// The Nav2 sample files kept in the repository (`tests/interop/nav2/`).
fn nav2_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/interop/nav2")
}

fn bench(c: &mut Criterion) {
    let yaml = nav2_dir().join("warehouse.yaml");
    c.bench_function("load_map warehouse 1006x1674 pgm", |b| {
        b.iter(|| load_map(black_box(&yaml)).unwrap())
    });
    let grid = load_map(&yaml).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("warehouse.yaml");
    c.bench_function("save_map warehouse pgm", |b| {
        b.iter(|| save_map(black_box(&grid), &out, ImageFormat::Pgm).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
