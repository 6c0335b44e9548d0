//! Studies on top of the solver: observables of an impact, the deposition window, references,
//! comparisons, convergence, stability, benchmarks.

pub mod bench;
pub mod converge;
pub mod impact;
pub mod observables;
pub mod profile;
pub mod reference;
pub mod shortcuts;
pub mod stress;
pub mod table;
pub mod trends;
pub mod window;
