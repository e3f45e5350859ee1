//! Perception speed (SPEC §4.5 targets): the pipeline on a crowded 16 × 1800 scan
//! (24 people, target ≤ 3 ms median on one core) and decoding one rotation of
//! RS16 packets (75 MSOP packets, target ≤ 0.3 ms).

use std::hint::black_box;

use budde_core::perception::rs16::{Rs16Decoder, encode_scan};
use budde_core::perception::testscene::Scene;
use budde_core::perception::{Perception, PerceptionOutput, PerceptionParams};
use criterion::{Criterion, criterion_group, criterion_main};

fn pipeline(c: &mut Criterion) {
    let scan = Scene::crowd(24, 9).render(9);
    let mut perception = Perception::new(PerceptionParams::default());
    let mut out = PerceptionOutput::default();
    c.bench_function("perception_pipeline_crowd_24", |b| {
        b.iter(|| {
            perception.process_into(black_box(&scan.image), &mut out);
            black_box(out.clusters.len())
        });
    });
}

/// The pipeline inside 1- and 2-thread rayon pools: the one-core cost and
/// what the parallel stages gain on this machine's two cores.
fn pipeline_pools(c: &mut Criterion) {
    let scan = Scene::crowd(24, 9).render(9);
    for threads in [1, 2] {
        let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(p) => p,
            Err(e) => panic!("thread pool: {e}"),
        };
        let mut perception = Perception::new(PerceptionParams::default());
        let mut out = PerceptionOutput::default();
        c.bench_function(
            &format!("perception_pipeline_crowd_24_{threads}thread"),
            |b| {
                pool.install(|| {
                    b.iter(|| {
                        perception.process_into(black_box(&scan.image), &mut out);
                        black_box(out.clusters.len())
                    });
                });
            },
        );
    }
}

fn decode(c: &mut Criterion) {
    let scan = Scene::crowd(24, 9).render(9);
    let packets = match encode_scan(&scan.image, 40) {
        Ok(p) => p,
        Err(e) => panic!("test scene is RS16-shaped: {e}"),
    };
    let mut decoder = Rs16Decoder::new();
    c.bench_function("rs16_decode_rotation_75_packets", |b| {
        b.iter(|| {
            for p in &packets {
                let _ = decoder.decode_msop(black_box(p));
            }
            black_box(decoder.finish_scan(1.0))
        });
    });
}

criterion_group!(benches, pipeline, pipeline_pools, decode);
criterion_main!(benches);
