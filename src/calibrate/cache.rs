//! The disk cache of a calibration's simulations: each result stored under a 64-bit FNV-1a hash
//! of the resolved plan (lattice included) and what is measured, with the wall time it cost.

use serde::{Deserialize, Serialize};

pub use crate::sph::plan::{fnv1a, plan_key};

/// A cache entry: a simulation's result and what it cost.
#[derive(Serialize, Deserialize)]
pub(super) struct Entry<T> {
    pub wall_time_s: f64,
    pub value: T,
}
