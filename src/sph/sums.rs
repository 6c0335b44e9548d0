//! Sums over particles, computed in parallel and the same at any thread count.
//!
//! ```text
//! S = Σ_b (Σ_{i ∈ block b} f(i))      blocks of BLOCK particles in index order, each summed in
//!                                     index order, the block sums added in block order
//! ```
//! The blocks are fixed by the particle count alone, so the result does not depend on how the
//! threads share them. Why not a plain serial sum: at two threads every serial pass between two
//! parallel loops lets the idle thread fall asleep, and waking it costs more than the pass (on
//! this machine a parallel loop of ~70 µs of work per thread took 21–31 µs longer after a serial
//! gap of 35–180 µs, against 1–6 µs back to back: `cargo bench --bench parallel_gap`; the energy
//! ledger's and the budget's sums were such gaps, 50–100 µs each, every step). The block sums round differently from a serial sum, by a few units in the last
//! place of the result.

use rayon::prelude::*;

/// Particles per block: large enough that a block's sum is mostly arithmetic, small enough that
/// Case A at 20 cells (14 716 particles) gives each of two threads several blocks.
pub const BLOCK: usize = 1024;

/// The K sums Σ_i f(i)[k] over i in 0..n, in blocks (see the module header).
pub fn blocked<const K: usize>(n: usize, f: impl Fn(usize) -> [f64; K] + Sync) -> [f64; K] {
    let blocks: Vec<[f64; K]> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| {
            let mut acc = [0.0; K];
            for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                let v = f(i);
                for k in 0..K {
                    acc[k] += v[k];
                }
            }
            acc
        })
        .collect();
    let mut total = [0.0; K];
    for b in blocks {
        for k in 0..K {
            total[k] += b[k];
        }
    }
    total
}
