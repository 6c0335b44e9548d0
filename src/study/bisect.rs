//! Bisection of the judged outcome over one scene value at a fixed impact speed: the value at
//! which the impact changes between deposited and not, e.g. the activation threshold that puts
//! v_cr at a published speed (what the calibrations of the window studies did run by run; a
//! window search per trial value costs ~15 runs, this ~6).
//!
//! 1. Judge the impact at both ends of [from, to] (one batch). If both deposit, or neither does,
//!    no change lies between them that the search can find: the result holds no value and the
//!    notes say so.
//! 2. Each round judges `per_round` evenly spaced interior points of the bracket in one batch
//!    (an executor runs them side by side) and keeps the first adjacent pair, from the low end,
//!    whose outcomes differ: the bracket shrinks by a factor per_round + 1 a round.
//! 3. It stops once the bracket is at most 2 × tolerance wide and reports the bracket's
//!    midpoint, which lies within ± tolerance of a change of outcome.
//!
//! Deposited is set against everything else (rebounded, detached, undecided), as the window's
//! bracketing counts them. The outcome need not be monotone in the value (near v_cr it flickers:
//! `studies/README.md`, the calibrated sphere at 36 cells): the search finds one change, the first
//! from below among the points it judged, and the notes say when those points show more than one.

use super::StudyError;
use super::executor::{Executor, Task};
use super::impact::{ImpactResult, Outcome};
use crate::scene::{SceneError, Study};
use serde::Serialize;

/// What to bisect.
#[derive(Clone, Debug, Serialize)]
pub struct Settings {
    /// Dotted scene path of the value (a `--set` path, see `coldspray params`).
    pub parameter: String,
    /// Impact speed of every run (m/s).
    pub speed_m_per_s: f64,
    /// Lower end of the range searched (the parameter's unit).
    pub from: f64,
    /// Upper end of the range searched (the parameter's unit).
    pub to: f64,
    /// Half-width of the final bracket (the parameter's unit).
    pub tolerance: f64,
    /// Interior points judged in each round (1 is bisection).
    pub per_round: usize,
}

/// Most interior points a round may judge.
pub const MAX_PER_ROUND: usize = 64;

/// One judged run: the parameter's value and the impact's result.
#[derive(Clone, Debug, Serialize)]
pub struct Probe {
    pub value: f64,
    pub result: ImpactResult,
}

impl Probe {
    fn deposits(&self) -> bool {
        self.result.outcome == Outcome::Deposited
    }
}

/// Result of a bisection.
#[derive(Clone, Debug, Serialize)]
pub struct Bisection {
    /// Midpoint of the final bracket (the parameter's unit); `None` when the ends of the range
    /// had the same outcome.
    pub value: Option<f64>,
    /// Final bracket (low, high), its ends judged with different outcomes.
    pub bracket: Option<(f64, f64)>,
    /// Outcome at the low end of the final bracket (the high end's is the other kind).
    pub outcome_below: Option<Outcome>,
    /// Every run, sorted by value.
    pub evaluations: Vec<Probe>,
    pub notes: Vec<String>,
}

impl Settings {
    /// Check the settings against `study` before anything runs: a finite range from < to, a
    /// positive tolerance, 1 ≤ per_round ≤ [`MAX_PER_ROUND`], a parameter the study can take and
    /// both ends inside its allowed range. Errors name the scene file and the field.
    pub fn check(&self, study: &Study) -> Result<(), SceneError> {
        let invalid = |field: &str, message: String| SceneError::Invalid {
            path: study.path.clone(),
            field: field.to_string(),
            message,
        };
        if !(self.from.is_finite() && self.to.is_finite() && self.from < self.to) {
            return Err(invalid(
                &self.parameter,
                format!("the range searched must satisfy from < to (finite); got {} to {}", self.from, self.to),
            ));
        }
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(invalid(&self.parameter, format!("the tolerance must be positive; got {}", self.tolerance)));
        }
        if !(1..=MAX_PER_ROUND).contains(&self.per_round) {
            return Err(invalid(
                &self.parameter,
                format!("points per round must lie in [1, {MAX_PER_ROUND}]; got {}", self.per_round),
            ));
        }
        let (min, max) = study.settable(&self.parameter).map_err(|m| invalid(&self.parameter, m))?;
        if self.from < min || self.to > max {
            return Err(invalid(
                &self.parameter,
                format!("the range {} to {} leaves the allowed range [{min:e}, {max:e}]", self.from, self.to),
            ));
        }
        Ok(())
    }
}

/// Bisect with `eval(values)` judging one impact per value, in order (steps 1–3 of the module
/// header); [`run_on`] wires it to a study and an executor.
pub fn search<E>(s: &Settings, eval: &dyn Fn(&[f64]) -> Result<Vec<ImpactResult>, E>) -> Result<Bisection, E> {
    let judge = |values: &[f64]| -> Result<Vec<Probe>, E> {
        Ok(values.iter().zip(eval(values)?).map(|(&value, result)| Probe { value, result }).collect())
    };
    let mut evaluations = judge(&[s.from, s.to])?;
    let mut notes = Vec::new();
    let (mut lo, mut hi) = (evaluations[0].clone(), evaluations[1].clone());
    if lo.deposits() == hi.deposits() {
        let what = if lo.deposits() { "deposit" } else { "do not deposit" };
        notes.push(format!(
            "both ends of the range ({} and {}) {what} at {} m/s: no change of outcome to bisect (widen the range)",
            s.from, s.to, s.speed_m_per_s
        ));
        return Ok(Bisection { value: None, bracket: None, outcome_below: None, evaluations, notes });
    }
    while hi.value - lo.value > 2.0 * s.tolerance {
        let k = s.per_round;
        let step = (hi.value - lo.value) / (k + 1) as f64;
        let inner: Vec<f64> = (1..=k).map(|i| lo.value + step * i as f64).collect();
        let probes = judge(&inner)?;
        evaluations.extend(probes.iter().cloned());
        let row: Vec<Probe> = std::iter::once(lo.clone()).chain(probes).chain(std::iter::once(hi.clone())).collect();
        let change = row.windows(2).position(|p| p[0].deposits() != p[1].deposits()).expect("the ends differ");
        (lo, hi) = (row[change].clone(), row[change + 1].clone());
    }
    evaluations.sort_by(|a, b| a.value.total_cmp(&b.value));
    let changes = evaluations.windows(2).filter(|p| p[0].deposits() != p[1].deposits()).count();
    if changes > 1 {
        notes.push(format!(
            "the outcome changes {changes} times over the values judged: not monotone here; the first change from below among the points judged in each round is reported"
        ));
    }
    notes.extend(super::window::other_outcome_notes(
        evaluations.iter().map(|p| (p.result.outcome, format!("{}", p.value))),
        "",
    ));
    Ok(Bisection {
        value: Some(0.5 * (lo.value + hi.value)),
        bracket: Some((lo.value, hi.value)),
        outcome_below: Some(lo.result.outcome),
        evaluations,
        notes,
    })
}

/// [`search`] on `study`: each value's variant of the study ([`Study::with`]) judged at the
/// settings' speed with the study's criteria, each round one batch for `executor`; `progress`
/// hears of every run of a round once the round is back. The settings are checked first
/// ([`Settings::check`]), so bad input stops before any run.
pub fn run_on(
    study: &Study,
    settings: &Settings,
    executor: &dyn Executor,
    progress: &(dyn Fn(f64, &ImpactResult) + Sync),
) -> Result<Bisection, StudyError> {
    settings.check(study)?;
    let batch = |values: &[f64]| -> Result<Vec<ImpactResult>, StudyError> {
        let tasks = values
            .iter()
            .map(|&v| Task::at_speed(&study.with(&[(settings.parameter.as_str(), v)])?, settings.speed_m_per_s))
            .collect::<Result<Vec<_>, SceneError>>()?;
        let results = executor.impacts(&tasks, &|_| {})?;
        for (&v, r) in values.iter().zip(&results) {
            progress(v, r);
        }
        Ok(results)
    };
    search(settings, &batch)
}

/// Contents of a bisect.json: the settings, the result, the study's resolution and criteria.
#[derive(Serialize)]
pub struct BisectFile {
    pub study: String,
    pub settings: Settings,
    /// Unit of the parameter (as `coldspray params` lists it).
    pub unit: &'static str,
    pub value: Option<f64>,
    pub bracket: Option<(f64, f64)>,
    pub outcome_below: Option<Outcome>,
    pub particles_per_diameter: u32,
    pub criteria: crate::scene::study::Criteria,
    pub runs: usize,
    pub wall_time_s: f64,
    pub version: String,
    pub notes: Vec<String>,
    pub evaluations: Vec<Probe>,
}

/// The bisect.json of a bisection `b` of `study` that took `wall_s` seconds.
pub fn file(study: &Study, settings: &Settings, b: &Bisection, wall_s: f64) -> BisectFile {
    BisectFile {
        study: study.name.clone(),
        settings: settings.clone(),
        unit: crate::scene::params::unit(&settings.parameter).unwrap_or(""),
        value: b.value,
        bracket: b.bracket,
        outcome_below: b.outcome_below,
        particles_per_diameter: study.particles_per_diameter(),
        criteria: study.criteria,
        runs: b.evaluations.len(),
        wall_time_s: wall_s,
        version: crate::output::version(),
        notes: b.notes.clone(),
        evaluations: b.evaluations.clone(),
    }
}
