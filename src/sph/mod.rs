//! The SPH solver: 2D plane-strain updated-Lagrangian SPH for elastic–plastic solids.
//!
//! It knows nothing of files, studies or reports: it takes a resolved [`Plan`] and advances a
//! [`Simulation`]. See `passes` for the order of terms in one stage and `integrate` for the time
//! integrator; each physical term has its own module under `terms`, `material` and `contact`.

pub mod body;
pub mod checkpoint;
pub mod contact;
pub mod diagnostics;
pub mod integrate;
pub mod kernel;
pub mod lanes;
pub mod material;
pub mod neighbours;
pub mod passes;
pub mod plan;
pub mod sums;
pub mod tensor;
pub mod terms;

pub use integrate::{EnergyLedger, Simulation, SimulationError};
pub use plan::Plan;
