//! Calibration: fit named scene values to targets with argmin.
//!
//! Split as argmin does it: the problem is a [`CostFunction`] over normalised coordinates
//! (each parameter mapped to [0, 1], linearly or in log space, from the bounds in the study's
//! `[calibration]` section; a path must be a scene value the metadata table knows and the scene
//! uses); the solver is Nelder–Mead (local; optionally multi-start from a Halton design) or a
//! particle swarm (global, seeded, so reproducible); an observer writes each iterate as a row.
//!
//! Cost: Σ_k w_k r_k², continuous in the parameters by construction:
//! - shape targets (flattening ratio, height ratio, crater depth / D a stated time after
//!   contact): r = (simulated − target)/target;
//! - rebound distance at a speed: r = (simulated − target)/max(target, threshold);
//! - a profile (`study::profile`) at a speed: r = mean distance of its points from the simulated
//!   boundary over the boundary offset (half a lattice spacing), continuous as the shape is;
//! - window ends (v_cr, v_max; a value, or a window of `reference-data/published_windows.csv`):
//!   r = (v − target)/target with the ends interpolated inside their final bisection bracket
//!   ([`crate::study::window::SmoothEnds`]), not the bracket midpoints, which move in steps.
//!   With window targets one more residual, the smallest rebound margin when nothing deposits
//!   (0 once a window exists), pulls a search that starts without any window towards one.
//!
//! Outside the box the point is clamped and a quadratic penalty added.
//!
//! Every simulation is cached on disk (`cache/<hash>.json`), keyed by a 64-bit FNV-1a hash of the
//! resolved plan (all parameters and the resolution, speed included) and what is measured. The
//! solvers are deterministic, so a rerun retraces the same points: interrupted runs resume with
//! nothing lost and repeated points cost nothing.
//!
//! Result: best values, cost, iterations, wall time, linearised 68 % intervals from a central-
//! difference Jacobian of the residuals (±5 % of each range) (σ² = SSR/(m − n), cov = σ² (JᵀJ)⁻¹), with a
//! warning when JᵀJ is rank deficient (condition number above 1e10 or fewer residuals than
//! parameters), and a one-at-a-time sensitivity table from the same points.

mod cache;
mod problem;
mod solvers;
mod targets;

pub use crate::scene::calibration::{Parameter, Solver};
pub use cache::{fnv1a, plan_key};
pub use problem::{Evaluation, Problem, Stats};
pub use solvers::{Calibrated, Iterate, halton, run};
pub use targets::{Observable, Target, targets};

use crate::scene::{self, Study};
use crate::sph::SimulationError;

/// Errors of a calibration.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error("{0}")]
    Io(String),
    #[error(transparent)]
    Study(#[from] crate::study::StudyError),
}

fn section(study: &Study) -> Result<&scene::calibration::Section, CalibrationError> {
    study
        .calibration
        .as_ref()
        .ok_or_else(|| CalibrationError::Invalid(format!("{}: no [calibration] section", study.path.display())))
}
