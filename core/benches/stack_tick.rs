//! One full `Stack::tick` on a crowded scan of the demo site (SPEC §2; issue 4
//! target ≤ 5 ms median): the dry run entrance → cardiology with the dense
//! crowd is driven through the real stack until eight pedestrians are within
//! 10 m of the robot, then the stack ticks on the
//! next ten recorded sensor frames in turn (the stack keeps its own state, so
//! it is the tick's cost on crowded input, not a replay of that run).

#![allow(clippy::unwrap_used)] // benchmark setup fails loudly

#[path = "common/demo_site.rs"]
mod demo_site;

use std::hint::black_box;
use std::time::Instant;

use budde_core::sim::CrowdLevel;
use budde_core::stack::Inputs;
use criterion::{Criterion, criterion_group, criterion_main};

/// Pedestrians within 10 m of the robot (ground truth: choosing the frame only).
fn near(run: &budde_core::run::DryRun) -> usize {
    let robot = run.world.robot().pose().position();
    run.world
        .crowd()
        .people
        .iter()
        .filter(|p| (p.position - robot).norm() < 10.0)
        .count()
}

fn crowded_inputs() -> Option<(budde_core::run::DryRun, Vec<Inputs>)> {
    let mut run = demo_site::dry_run(5, CrowdLevel::Dense)?;
    // Drive on until the robot is among people (the Blocco Sud hall).
    while run.step(&mut []) {
        if near(&run) >= 8 || run.last_outputs().is_some_and(|o| o.t_s >= 300.0) {
            break;
        }
    }
    let mut frames = Vec::new();
    for _ in 0..10 {
        let inputs = run.world.sense();
        let outputs = run.stack.tick(&inputs, 0.1);
        run.world.actuate(&outputs);
        run.world.step(0.1);
        frames.push(inputs);
    }
    Some((run, frames))
}

fn bench(c: &mut Criterion) {
    let Some((mut run, frames)) = crowded_inputs() else {
        eprintln!("demo site not found: skipping stack_tick");
        return;
    };
    let returns = frames[0]
        .scan
        .as_ref()
        .map_or(0, |s| s.ranges_m.iter().filter(|&&r| r > 0.0).count());
    eprintln!(
        "crowded frame at t = {:.1} s: {returns} returns, {} pedestrians within 10 m",
        frames[0].t_s,
        near(&run)
    );
    let mut k = 0;
    c.bench_function("stack_tick_niguarda_dense_crowd", |b| {
        b.iter(|| {
            k = (k + 1) % frames.len();
            black_box(run.stack.tick(&frames[k], 0.1))
        })
    });
    c.bench_function("stack_tick_niguarda_dense_crowd_cpu_time", |b| {
        b.iter_custom(|iters| {
            let wall = Instant::now();
            let cpu0 = demo_site::thread_cpu_time();
            for _ in 0..iters {
                k = (k + 1) % frames.len();
                black_box(run.stack.tick(&frames[k], 0.1));
            }
            match (cpu0, demo_site::thread_cpu_time()) {
                (Some(a), Some(b)) => b.saturating_sub(a),
                _ => wall.elapsed(),
            }
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
