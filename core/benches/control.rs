//! Control benchmarks (docs/design.md §4.2, §4.3): one distance-controller step (target
//! ≤ 1 µs) and, with `--features lmi`, the two-mode H2 design solve (target ≤ 50 ms).

use std::hint::black_box;

use budde_core::control::{ControllerKind, DistanceController, DistanceGains, DistanceInput};
use criterion::{Criterion, criterion_group, criterion_main};

fn distance_step(c: &mut Criterion) {
    let mut ctl = DistanceController::new(DistanceGains::DEFAULT, ControllerKind::Two, 0.1, 1.5)
        .unwrap_or_else(|e| panic!("default gains rejected: {e}"));
    let mut k = 0_u32;
    c.bench_function("distance_controller_step", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let wobble = f64::from(k % 100) * 1e-3;
            black_box(ctl.step(black_box(&DistanceInput {
                d_m: 1.6 + wobble,
                d0_m: 1.5,
                v_robot_mps: 0.8,
                v_user_mps: Some(0.8 + wobble),
            })))
        });
    });
}

#[cfg(feature = "lmi")]
fn h2_design(c: &mut Criterion) {
    use budde_core::control::{Weights, design};
    use budde_core::model::{DiscreteModels, LongitudinalModel};
    let models = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1)
        .unwrap_or_else(|e| panic!("paper model rejected: {e}"));
    c.bench_function("h2_design_two_mode", |b| {
        b.iter(|| black_box(design(black_box(&models), &Weights::default())))
    });
}

#[cfg(feature = "lmi")]
criterion_group!(benches, distance_step, h2_design);
#[cfg(not(feature = "lmi"))]
criterion_group!(benches, distance_step);
criterion_main!(benches);
