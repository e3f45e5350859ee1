//! Perception speed (docs/design.md §4.5 targets): the pipeline on a crowded 16 × 1800 scan
//! (24 people, target ≤ 3 ms median on one core) and decoding one rotation of
//! RS16 packets (75 MSOP packets, target ≤ 0.3 ms).

use std::hint::black_box;

use budde_core::perception::columns::{ColumnOutputs, level_alpha_smooth};
use budde_core::perception::ground::{
    AzimuthTrig, angle_image, label_ground, level_points_with, smooth_columns,
};
use budde_core::perception::range_image::repair_small_holes;
use budde_core::perception::rs16::{Rs16Decoder, encode_scan};
use budde_core::perception::segment::Segmenter;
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
        let pool = pool(threads);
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

fn pool(threads: usize) -> rayon::ThreadPool {
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => panic!("thread pool: {e}"),
    }
}

/// The per-pixel stages of ground removal: the serial functions one after
/// another against the column-block pass in 1- and 2-thread pools (the same
/// bits), then the serial BFS stages that follow, for their share.
fn stages(c: &mut Criterion) {
    let scan = Scene::crowd(24, 9).render(9);
    let image = &scan.image;
    let params = PerceptionParams::default();
    let (rows, cols) = (image.rows, image.cols);
    // Every stage's input is computed before any is timed, so a filter that
    // skips a bench does not leave the next one without input.
    let mut ranges = Vec::new();
    let hole_m = params.hole_max_neighbour_diff_m;
    repair_small_holes(&image.ranges_m, rows, cols, hole_m, &mut ranges);
    let mut trig = AzimuthTrig::default();
    let (mut points, mut alpha, mut smooth) = (Vec::new(), Vec::new(), Vec::new());
    level_points_with(image, &ranges, &mut points, &mut trig);
    angle_image(&points, &ranges, rows, cols, &mut alpha);
    smooth_columns(&alpha, rows, cols, &mut smooth);
    let (mut ground, mut queue) = (Vec::new(), Vec::new());
    let label = |smooth: &[f32], ground: &mut Vec<bool>, queue: &mut Vec<(usize, usize)>| {
        label_ground(
            smooth,
            &ranges,
            rows,
            cols,
            params.ground_start_max_alpha_rad,
            params.ground_max_delta_alpha_rad,
            ground,
            queue,
        );
    };
    label(&smooth, &mut ground, &mut queue);
    let mut repaired = Vec::new();
    c.bench_function("perception_stage_repair", |b| {
        b.iter(|| {
            repair_small_holes(
                black_box(&image.ranges_m),
                rows,
                cols,
                hole_m,
                &mut repaired,
            )
        });
    });
    c.bench_function("perception_stage_points_alpha_smooth_serial", |b| {
        b.iter(|| {
            level_points_with(black_box(image), &ranges, &mut points, &mut trig);
            angle_image(&points, &ranges, rows, cols, &mut alpha);
            smooth_columns(&alpha, rows, cols, &mut smooth);
            black_box(smooth.len())
        });
    });
    for threads in [1, 2] {
        let pool = pool(threads);
        let name = format!("perception_stage_points_alpha_smooth_columns_{threads}thread");
        c.bench_function(&name, |b| {
            pool.install(|| {
                b.iter(|| {
                    level_alpha_smooth(
                        black_box(image),
                        &ranges,
                        trig.of(&image.col_azimuth_rad),
                        ColumnOutputs {
                            points: &mut points,
                            alpha: &mut alpha,
                            alpha_smooth: &mut smooth,
                        },
                    );
                    black_box(smooth.len())
                });
            });
        });
    }
    let mut ground_again = Vec::new();
    c.bench_function("perception_stage_label_ground", |b| {
        b.iter(|| label(black_box(&smooth), &mut ground_again, &mut queue));
    });
    let (mut segmenter, mut labels) = (Segmenter::default(), Vec::new());
    c.bench_function("perception_stage_segment", |b| {
        b.iter(|| {
            segmenter.label(
                black_box(image),
                &ranges,
                &ground,
                params.segment_theta_rad,
                &mut labels,
            )
        });
    });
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

criterion_group!(benches, pipeline, pipeline_pools, stages, decode);
criterion_main!(benches);
