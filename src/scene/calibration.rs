//! The `[calibration]` section of a study, checked once with the rest of the scene: the solver
//! and its settings, each fitted parameter against the parameter table (`params::settable`: a
//! scene value the study uses, or a material override of a body's material, with its box inside
//! the allowed range), and each target as written, its profile path anchored at the study file.
//! What a target's observable means and where a `reference` value comes from are `calibrate`'s
//! to resolve (it knows the observables and reads the reference data).

use super::{SceneError, params, raw};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A fitted parameter: a scene path and its box.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Parameter {
    pub path: String,
    pub min: f64,
    pub max: f64,
    /// Searched in log space.
    pub log: bool,
    pub start: f64,
}

impl Parameter {
    /// Value of normalised coordinate `u` ∈ [0, 1], within [min, max] (the clamp after the
    /// map matters in log space, where exp(ln min) can fall an ulp below min).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let v = if self.log {
            (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + u * (self.max - self.min)
        };
        v.clamp(self.min, self.max)
    }

    /// Normalised coordinate of `v`.
    pub fn coordinate(&self, v: f64) -> f64 {
        if self.log {
            (v.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (v - self.min) / (self.max - self.min)
        }
    }
}

/// The solver, as the study chose it.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// Nelder–Mead from the stated start, then from `multi_start` Halton points.
    NelderMead { multi_start: u32 },
    /// Particle swarm over the whole box.
    ParticleSwarm { particles: u32, seed: u64 },
}

/// One target as the study wrote it (see `raw::CalibrationTarget`), its profile file anchored.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetSpec {
    /// The observable's name.
    pub observable: String,
    /// Impact speed (m/s).
    pub speed_m_per_s: Option<f64>,
    /// Time after first contact (s).
    pub after_contact_s: Option<f64>,
    pub value: Option<f64>,
    /// A `source` of `reference-data/published_windows.csv`.
    pub reference: Option<String>,
    pub weight: f64,
    /// The profile file of a profile target, relative to the working folder.
    pub profile: Option<PathBuf>,
    pub source: String,
}

/// The section, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub solver: Solver,
    /// Iteration limit of the solver (of each start, for a multi-start Nelder–Mead).
    pub max_iterations: u64,
    pub parameters: Vec<Parameter>,
    pub targets: Vec<TargetSpec>,
}

/// Check the section of `scene` (the file at `path`).
pub fn resolve(cal: &raw::Calibration, scene: &raw::Scene, path: &Path) -> Result<Section, SceneError> {
    let invalid = |field: String, message: String| SceneError::Invalid { path: path.to_path_buf(), field, message };
    let solver = match cal.solver {
        raw::SolverKind::NelderMead if cal.multi_start <= 64 => Solver::NelderMead { multi_start: cal.multi_start },
        raw::SolverKind::NelderMead => {
            return Err(invalid("calibration.multi_start".into(), format!("{} is outside 0–64", cal.multi_start)));
        }
        raw::SolverKind::ParticleSwarm if (2..=256).contains(&cal.swarm_size) => {
            Solver::ParticleSwarm { particles: cal.swarm_size, seed: cal.seed }
        }
        raw::SolverKind::ParticleSwarm => {
            return Err(invalid("calibration.swarm_size".into(), format!("{} is outside 2–256", cal.swarm_size)));
        }
    };
    let mut parameters = Vec::new();
    for (k, p) in cal.parameters.iter().enumerate() {
        let field = format!("calibration.parameters[{k}]");
        let (lo, hi) = params::settable(scene, &p.path).map_err(|why| invalid(format!("{field}.path"), why))?;
        if !(p.min >= lo && p.max <= hi && p.min < p.max && p.start >= p.min && p.start <= p.max)
            || (p.log && p.min <= 0.0)
        {
            return Err(invalid(
                field,
                format!("need {lo:e} ≤ min < max ≤ {hi:e}, min ≤ start ≤ max (and min > 0 in log space)"),
            ));
        }
        parameters.push(Parameter { path: p.path.clone(), min: p.min, max: p.max, log: p.log, start: p.start });
    }
    if parameters.is_empty() || cal.targets.is_empty() {
        return Err(invalid("calibration".into(), "a calibration needs parameters and targets".into()));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let targets = cal
        .targets
        .iter()
        .map(|t| TargetSpec {
            observable: t.observable.clone(),
            speed_m_per_s: t.speed_m_per_s,
            after_contact_s: t.after_contact_s,
            value: t.value,
            reference: t.reference.clone(),
            weight: t.weight,
            profile: t.profile.as_ref().map(|f| dir.join(f)),
            source: t.source.clone(),
        })
        .collect();
    Ok(Section { solver, max_iterations: cal.max_iterations, parameters, targets })
}
