//! One module per term of the SPH equations. Each module's header gives the equation, its source
//! and when the plan switches it on. The stage driver in `sph::passes` calls them in order.

pub mod artificial_stress;
pub mod artificial_viscosity;
pub mod continuity;
pub mod heat_conduction;
pub mod hoop;
pub mod momentum;
pub mod smoothed_pressure;
pub mod stress_rate;
pub mod velocity_gradient;
