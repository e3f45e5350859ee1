//! The dry-run loop on rayon's threads, with the pool's other threads kept
//! looking for its work between the parallel stages of a tick.
//!
//! A tick has several short parallel stages (the LiDAR's columns, the
//! perception's column blocks and clusters, the costmap's rays and rows, the
//! DWA's samples) between serial ones. An idle rayon thread falls asleep
//! after a few tens of microseconds, and waking it costs about 30 µs on this
//! class of machine: several times a tick, that is a tenth of a dry run. So,
//! while the loop runs, each other thread of the pool runs a poller that
//! takes queued jobs at once and otherwise yields its core to the operating
//! system (`sched_yield`), so a busy machine's other work still runs. The
//! results do not depend on it: every stage is deterministic whatever thread
//! runs its parts. The cost: the polling threads show as busy for the run.

use std::sync::atomic::{AtomicBool, Ordering};

/// Sets the flag when dropped, so the pollers stop however the body ends:
/// by returning or by unwinding from a panic.
struct SetOnDrop<'a>(&'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// Runs `body` on one of rayon's threads while the pool's other threads poll
/// for its parallel work, until it returns or panics (the panic is passed on
/// once the pollers have stopped). On a one-thread pool it is `body` in place.
pub fn run_eager<R: Send>(body: impl FnOnce() -> R + Send) -> R {
    let done = AtomicBool::new(false);
    let pollers = rayon::current_num_threads().saturating_sub(1);
    rayon::scope(|s| {
        for _ in 0..pollers {
            s.spawn(|_| {
                while !done.load(Ordering::Acquire) {
                    if rayon::yield_now() != Some(rayon::Yield::Executed) {
                        std::thread::yield_now();
                    }
                }
            });
        }
        let _stop = SetOnDrop(&done);
        body()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn parallel_work_inside_gives_what_it_gives_outside_and_the_pollers_stop() {
        let work = || {
            (0..10_000u64)
                .into_par_iter()
                .map(|x| x * x % 7)
                .sum::<u64>()
        };
        let expected: u64 = (0..10_000u64).map(|x| x * x % 7).sum();
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap_or_else(|e| panic!("{e}"));
            // It returns at all: the pollers saw `done` and the scope ended.
            let got = pool.install(|| run_eager(|| (0..20).map(|_| work()).collect::<Vec<_>>()));
            assert_eq!(got, vec![expected; 20], "{threads} threads");
        }
    }

    #[test]
    fn a_panic_in_the_body_stops_the_pollers_and_is_passed_on() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap_or_else(|e| panic!("{e}"));
        // Without the drop guard the poller would spin for ever and the
        // scope, hence this call, would never return.
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| run_eager(|| -> u32 { panic!("broken pipe") }))
        }));
        let payload = caught.expect_err("the body's panic reaches the caller");
        let text = payload.downcast_ref::<&str>().copied().unwrap_or_default();
        assert_eq!(text, "broken pipe");
    }
}
