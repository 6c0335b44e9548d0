//! What a parallel loop costs at two threads when a serial stretch comes before it: the
//! measurement behind `sph::integrate::update` and `sph::sums` (why the solver avoids serial
//! passes between its parallel loops). Not a benchmark of the solver.
//!
//! Each repetition runs one parallel loop over 14 716 values (Case A's particle count at 20
//! cells), `reps` square roots each, after a serial stretch of `gap` square roots; the time per
//! repetition at one and at two threads, three rounds. The overhead of a loop at two threads is
//! t₂ − gap − (t₁ − gap)/2, with the gap's time read from the one-thread runs.
//!
//! ```text
//! cargo bench --bench parallel_gap                 # the table below, about a minute
//! ```
//! Measured on this project's 2-core machine (session 31, three rounds each): back to back a loop
//! of ~35–140 µs of work costs 1–6 µs more at two threads than half its one-thread time; after a
//! serial gap of ~17 µs, 7–10 µs; after gaps of ~35–180 µs, 21–31 µs (the idle thread has gone
//! to sleep, and waking it takes that long here).

use rayon::prelude::*;
use std::time::Instant;

const N: usize = 14_716;

fn sqrt_pass(v: &mut [f64], times: usize) {
    for _ in 0..times {
        for x in v.iter_mut() {
            *x = (*x * 1.000_000_1 + 1e-9).sqrt();
        }
    }
}

/// Mean time per repetition (µs) on a pool of `threads`.
fn per_repetition(threads: usize, reps: usize, gap: usize, repetitions: usize) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
    let mut a = vec![1.0f64; N];
    pool.install(|| {
        let t = Instant::now();
        for _ in 0..repetitions {
            a.par_iter_mut().with_min_len(1024).for_each(|x| {
                for _ in 0..reps {
                    *x = (*x * 1.000_000_1 + 1e-9).sqrt();
                }
            });
            if gap > 0 {
                let g = gap.min(N);
                sqrt_pass(&mut a[..g], gap.div_ceil(N));
            }
        }
        std::hint::black_box(&a);
        t.elapsed().as_secs_f64() / repetitions as f64 * 1e6
    })
}

fn main() {
    println!(
        "loop work (sqrt/value) | serial gap (sqrt; µs) | 1 thread (µs) | 2 threads (µs) | overhead at 2 threads (µs)"
    );
    for (reps, gap) in [(1, 0), (4, 0), (4, N), (4, 2 * N), (4, 5 * N), (4, 10 * N)] {
        for _ in 0..3 {
            let (gap_only, t1, t2) = (
                per_repetition(1, 0, gap, 2000),
                per_repetition(1, reps, gap, 2000),
                per_repetition(2, reps, gap, 2000),
            );
            let overhead = t2 - gap_only - (t1 - gap_only) / 2.0;
            println!("{reps} | {gap}; {gap_only:.1} | {t1:.1} | {t2:.1} | {overhead:.1}");
        }
    }
}
