//! One full `Stack::tick` on a crowded scan of the demo site (docs/design.md §2;
//! target ≤ 5 ms median): the dry run entrance → cardiology with the dense
//! crowd is driven through the real stack until eight pedestrians are within
//! 10 m of the robot; the next ten sensor frames are recorded with a copy of
//! the stack as it stood before each. Every iteration ticks a fresh copy on its
//! own frame (the copy is made outside the timing), so the tick sees the same
//! history as in the run: no replayed frame makes the robot seem to jump back.
//! The localization front end alone is timed the same way. The tick is timed
//! on one core (a 1-thread rayon pool, the target) and on all cores.

#![allow(clippy::unwrap_used)] // benchmark setup fails loudly

#[path = "common/demo_site.rs"]
mod demo_site;

use std::hint::black_box;

use budde_core::sim::CrowdLevel;
use budde_core::stack::Inputs;
use budde_core::stack::Stack;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};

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

fn crowded_inputs() -> Option<(budde_core::run::DryRun, Vec<(Stack, Inputs)>)> {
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
        let before = run.stack.clone();
        let outputs = run.stack.tick(&inputs, 0.1);
        run.world.actuate(&outputs);
        run.world.step(0.1);
        frames.push((before, inputs));
    }
    Some((run, frames))
}

fn bench(c: &mut Criterion) {
    let Some((run, frames)) = crowded_inputs() else {
        eprintln!("demo site not found: skipping stack_tick");
        return;
    };
    let returns = frames[0]
        .1
        .scan
        .as_ref()
        .map_or(0, |s| s.ranges_m.iter().filter(|&&r| r > 0.0).count());
    eprintln!(
        "crowded frame at t = {:.1} s: {returns} returns, {} pedestrians within 10 m",
        frames[0].1.t_s,
        near(&run)
    );
    // The target is on one core: the tick inside a 1-thread pool
    // (its parallel stages then run serially); and on the default pool.
    let one_core = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut k = 0;
    c.bench_function("stack_tick_niguarda_dense_crowd", |b| {
        b.iter_batched(
            || {
                k = (k + 1) % frames.len();
                (frames[k].0.clone(), k)
            },
            |(mut stack, k)| one_core.install(|| black_box(stack.tick(&frames[k].1, 0.1))),
            BatchSize::LargeInput,
        )
    });
    let mut k = 0;
    c.bench_function("stack_tick_niguarda_dense_crowd_all_cores", |b| {
        b.iter_batched(
            || {
                k = (k + 1) % frames.len();
                (frames[k].0.clone(), k)
            },
            |(mut stack, k)| black_box(stack.tick(&frames[k].1, 0.1)),
            BatchSize::LargeInput,
        )
    });
    // The front end alone (perception, split into obstacle points and the
    // matcher's slice, GNSS, localizer) on the same frames.
    let mut k = 0;
    c.bench_function("front_step_niguarda_dense_crowd", |b| {
        b.iter_batched(
            || {
                k = (k + 1) % frames.len();
                (frames[k].0.front().clone(), k)
            },
            |(mut front, k)| black_box(front.step(&frames[k].1, 0.1)),
            BatchSize::LargeInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
