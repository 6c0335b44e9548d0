//! The disk cache of a calibration's simulations: each result stored under a 64-bit FNV-1a hash
//! of the resolved plan (lattice included) and what is measured, with the wall time it cost.

use serde::{Deserialize, Serialize};

/// The text a cached result is keyed by: the resolved plan as JSON plus a hash of every body's
/// lattice (positions and fixed flags), which the plan's JSON leaves out (`#[serde(skip)]`, to
/// keep summaries small). Without it a value that moves the lattice but not the particle counts
/// (`particle.gap_spacings`, calibratable) hit the cache entry of another lattice.
pub fn plan_key(plan: &crate::sph::Plan) -> String {
    let mut key = serde_json::to_string(plan).expect("plan serialises");
    for b in &plan.bodies {
        let mut text = String::with_capacity(34 * b.lattice.positions.len());
        for (x, f) in b.lattice.positions.iter().zip(&b.lattice.fixed) {
            text.push_str(&format!("{:016x}{:016x}{}", x.x.to_bits(), x.y.to_bits(), u8::from(*f)));
        }
        key.push_str(&format!("|lattice {:016x}", fnv1a(&text)));
    }
    key
}

/// 64-bit FNV-1a hash (stable across builds and platforms).
pub fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf29ce484222325u64, |h, b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

/// A cache entry: a simulation's result and what it cost.
#[derive(Serialize, Deserialize)]
pub(super) struct Entry<T> {
    pub wall_time_s: f64,
    pub value: T,
}
