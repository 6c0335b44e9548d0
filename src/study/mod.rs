//! Studies on top of the solver: observables of an impact, the deposition window, references,
//! comparisons, convergence, stability, benchmarks.

pub mod bench;
pub mod bisect;
pub mod case_a;
pub mod converge;
pub mod executor;
pub mod impact;
pub mod observables;
pub mod profile;
pub mod reference;
pub mod separation;
pub mod shortcuts;
pub mod slurm;
pub mod stress;
pub mod table;
pub mod trends;
pub mod window;

use crate::scene::SceneError;
use crate::sph::SimulationError;

/// Why a study stopped: its scene (or a variant of it) is invalid, or one of its runs stopped.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("at {speed_m_per_s} m/s: {error}")]
    Simulation { speed_m_per_s: f64, error: SimulationError },
    /// An executor could not run a batch, or one of its tasks failed for good (the message says
    /// which, with its log and how to rerun it).
    #[error("{0}")]
    Executor(String),
}
