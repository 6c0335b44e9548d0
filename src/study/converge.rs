//! Run time against error: the same impact at a ladder of resolutions (or, in time, of Courant
//! numbers at one resolution), with the observed order of convergence and a Richardson estimate of
//! the converged value of each observable.
//!
//! For three resolutions with refinement ratios r21 = n2/n1, r32 = n3/n2 (n cells across the
//! particle) and values f1, f2, f3, the observed order p solves
//! `(f2 − f1)/(f3 − f2) = r32^p (r21^p − 1)/(r32^p − 1)` (Roache 1998, generalised to unequal
//! ratios; fixed-point iteration), and the Richardson estimate is f∞ = f3 + (f3 − f2)/(r32^p − 1).
//! When the differences change sign but shrink (oscillatory convergence), the order is taken from
//! their magnitudes, as the grid convergence index does (Roache 1998, §5.9), and the record says
//! so; when they change sign and do not shrink, or p is not in (0.2, 8), no estimate is given.
//! Errors of every resolution are then |f − f∞|. A ladder in time refines Δt ∝ C at fixed
//! resolution and takes n = 1/C in the same formulas: its estimate is the value of that
//! resolution's semi-discrete solution, and its errors are the time integrator's.

use super::StudyError;
use super::executor::{Executor, Local, Task, Work, states};
use super::impact::Criteria;
use super::observables;
use crate::sph::Plan;
use serde::Serialize;

/// What a ladder refines.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Refined {
    /// The particle spacing (cells across the particle), at the study's Courant number.
    #[default]
    Resolution,
    /// The time step (the Courant number), at the study's resolution.
    TimeStep,
}

/// One level of the ladder.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Level {
    pub particles_per_diameter: u32,
    /// Courant number of the level's plan.
    pub courant: f64,
    pub particles: usize,
    pub steps: u64,
    pub wall_time_s: f64,
    pub threads: usize,
    /// Simulated time at which the observables were taken (s): `after_contact_s` after the first
    /// contact, or the end of the run when the bodies never met (a bar on a wall).
    pub observed_at_s: f64,
    /// Time of the first contact with the substrate (s); `None` when there was none.
    pub contact_time_s: Option<f64>,
    /// Observable values, in the order of [`Convergence::observables`].
    pub values: Vec<f64>,
}

/// The observables a ladder follows unless told otherwise (names in the
/// [`observables::REGISTRY`]).
pub const OBSERVABLES: &[&str] =
    &["flattening_ratio", "height_ratio", "crater_depth_over_d", "max_plastic_strain", "restitution"];

/// Convergence of one observable.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Estimate {
    pub observable: &'static str,
    pub observed_order: Option<f64>,
    pub richardson: Option<f64>,
    /// |f − f∞| of each level (`None` without an estimate).
    pub errors: Vec<Option<f64>>,
    pub note: String,
}

/// The study.
#[derive(Clone, Debug, Serialize)]
pub struct Convergence {
    /// What the ladder refines.
    pub refined: Refined,
    pub after_contact_s: f64,
    /// The observables followed (registry names), in the order of every level's values.
    pub observables: Vec<&'static str>,
    pub levels: Vec<Level>,
    pub estimates: Vec<Estimate>,
}

/// Observed order and Richardson estimate from the three finest levels.
pub fn richardson(n: [f64; 3], f: [f64; 3]) -> (Option<f64>, Option<f64>, String) {
    let (d21, d32) = (f[1] - f[0], f[2] - f[1]);
    if d21 == 0.0 && d32 == 0.0 {
        return (None, Some(f[2]), "identical values at the three finest levels".into());
    }
    let oscillatory = d21 * d32 <= 0.0;
    if oscillatory && d32.abs() >= d21.abs() {
        return (None, None, "differences change sign and do not shrink: no order".into());
    }
    let (r21, r32) = (n[1] / n[0], n[2] / n[1]);
    let ratio = (d21 / d32).abs();
    let mut p = ratio.ln().abs() / r32.ln();
    for _ in 0..200 {
        let q = (ratio * (r32.powf(p) - 1.0) / (r21.powf(p) - 1.0)).ln() / r32.ln();
        if !q.is_finite() {
            break;
        }
        if (q - p).abs() < 1e-12 {
            p = q;
            break;
        }
        p = q;
    }
    if !(0.2..8.0).contains(&p) {
        return (Some(p), None, format!("observed order {p:.2} outside (0.2, 8): no estimate"));
    }
    let note = if oscillatory {
        "oscillatory convergence: order from the magnitudes of the differences".into()
    } else {
        String::new()
    };
    (Some(p), Some(f[2] + d32 / (r32.powf(p) - 1.0)), note)
}

/// Run the ladder on this machine, one level after another on all threads: `plan_for(n)` builds
/// the plan at n cells across; shapes are taken `after_contact_s` after first contact.
pub fn run(
    resolutions: &[u32],
    after_contact_s: f64,
    observables: &[&'static observables::Observable],
    plan_for: &dyn Fn(u32) -> Plan,
) -> Result<Convergence, StudyError> {
    let work = Work::PastContact { after_contact_s };
    let levels: Vec<(u32, Task)> =
        resolutions.iter().map(|&n| (n, Task::from_plan(plan_for(n), work, Criteria::default()))).collect();
    run_on(&Local { across: false }, &levels, observables, Refined::Resolution)
}

/// Run the ladder's levels (`(cells across, task)`, coarsest first — the largest Courant number
/// first for a ladder in time —, every task a `Work::PastContact`) as one batch on `executor`.
pub fn run_on(
    executor: &dyn Executor,
    ladder: &[(u32, Task)],
    observables: &[&'static observables::Observable],
    refined: Refined,
) -> Result<Convergence, StudyError> {
    let (after_contact_s, states) = states(executor, ladder)?;
    let levels: Vec<Level> = states
        .into_iter()
        .map(|(n, task, s)| Level {
            particles_per_diameter: n,
            courant: task.plan.time.courant,
            particles: s.particles,
            steps: s.steps,
            wall_time_s: s.wall_time_s,
            threads: executor.threads_per_run(),
            observed_at_s: s.time_s,
            contact_time_s: s.contact_time_s,
            values: observables.iter().map(|o| s.get(o.name)).collect(),
        })
        .collect();
    let mut estimates = Vec::new();
    if levels.len() >= 3 {
        let k = levels.len();
        let fineness = |l: &Level| match refined {
            Refined::Resolution => l.particles_per_diameter as f64,
            Refined::TimeStep => 1.0 / l.courant,
        };
        let n = [fineness(&levels[k - 3]), fineness(&levels[k - 2]), fineness(&levels[k - 1])];
        for (o, name) in observables.iter().map(|o| o.name).enumerate() {
            let f = [levels[k - 3].values[o], levels[k - 2].values[o], levels[k - 1].values[o]];
            let (p, est, note) = richardson(n, f);
            estimates.push(Estimate {
                observable: name,
                observed_order: p,
                richardson: est,
                errors: levels.iter().map(|l| est.map(|e| (l.values[o] - e).abs())).collect(),
                note,
            });
        }
    }
    Ok(Convergence {
        refined,
        after_contact_s,
        observables: observables.iter().map(|o| o.name).collect(),
        levels,
        estimates,
    })
}
