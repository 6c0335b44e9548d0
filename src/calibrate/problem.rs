//! The calibration problem as argmin sees it: a `CostFunction` over normalised coordinates, each
//! point a variant of the study (`Study::with`), every simulation through the disk cache.

use super::cache::{Entry, fnv1a, plan_key};
use super::targets::{Observable, Target};
use super::{CalibrationError, Parameter, Solver, section, targets};
use crate::scene::{self, Study};
use crate::study::StudyError;
use crate::study::executor::{Executor, Local, Output, Task, Work};
use crate::study::impact::{self, ImpactResult};
use crate::study::observables;
use crate::study::profile;
use crate::study::window::{self, SmoothEnds};
use argmin::core::{CostFunction, Error};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The calibration problem.
pub struct Problem {
    /// The study as resolved; every point is a variant of it ([`Study::with`]).
    pub study: Study,
    pub params: Vec<Parameter>,
    pub targets: Vec<Target>,
    pub solver: Solver,
    pub max_iterations: u64,
    pub cache_dir: PathBuf,
    pub stats: Arc<Mutex<Stats>>,
    /// Where the judged impacts of its window searches and rebound targets run (the cache is
    /// asked first; only misses reach it). Local by default.
    pub executor: Arc<dyn Executor + Send + Sync>,
}

/// Evaluation counters.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Stats {
    pub evaluations: u64,
    /// Simulations run by this invocation.
    pub runs: u64,
    /// Simulations answered by the cache.
    pub cache_hits: u64,
    /// Distinct simulations the calibration used, run now or earlier.
    pub simulations: u64,
    /// What those distinct simulations cost when they were run (s of wall time, as recorded in
    /// the cache): a calibration replayed from a full cache reports its original cost here.
    pub simulation_wall_s: f64,
    #[serde(skip)]
    seen: std::collections::BTreeSet<u64>,
}

impl Stats {
    /// Count the simulation stored under `hash` that took `wall_s` when run, once.
    fn used(&mut self, hash: u64, wall_s: f64) {
        if self.seen.insert(hash) {
            self.simulations += 1;
            self.simulation_wall_s += wall_s;
        }
    }
}

/// The simulated values at one point, one per target (plus the window's missing margin).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Evaluation {
    pub simulated: Vec<f64>,
    pub residuals: Vec<f64>,
}

impl Problem {
    /// The problem of a study file (with `--set` overrides) whose simulations are cached in
    /// `cache_dir`.
    pub fn from_file(
        path: &Path,
        overrides: &[String],
        data_dir: &Path,
        cache_dir: &Path,
    ) -> Result<Problem, CalibrationError> {
        Problem::from_study(Study::load(path, overrides, data_dir)?, cache_dir)
    }

    /// The problem of a study's text (`path` names it in messages and anchors relative paths).
    pub fn from_text(text: &str, path: &Path, data_dir: &Path, cache_dir: &Path) -> Result<Problem, CalibrationError> {
        Problem::from_study(Study::from_scene(scene::parse(path, text, &[])?, path, data_dir)?, cache_dir)
    }

    /// The problem of a resolved study with a `[calibration]` section.
    pub fn from_study(study: Study, cache_dir: &Path) -> Result<Problem, CalibrationError> {
        let cal = section(&study)?;
        Ok(Problem {
            params: cal.parameters.clone(),
            targets: targets(&study)?,
            solver: cal.solver,
            max_iterations: cal.max_iterations,
            cache_dir: cache_dir.to_path_buf(),
            stats: Default::default(),
            executor: Arc::new(Local::default()),
            study,
        })
    }

    /// The study at parameter values `values`, each written through the parameter table.
    pub fn study_at(&self, values: &[f64]) -> Result<Study, CalibrationError> {
        let changes: Vec<(&str, f64)> = self.params.iter().zip(values).map(|(p, &v)| (p.path.as_str(), v)).collect();
        Ok(self.study.with(&changes)?)
    }

    /// `compute()`, or its earlier result stored under `key`.
    fn cached<T: Serialize + DeserializeOwned>(
        &self,
        key: &str,
        compute: impl FnOnce() -> Result<T, CalibrationError>,
    ) -> Result<T, CalibrationError> {
        if let Some(value) = self.lookup(key) {
            return Ok(value);
        }
        let start = std::time::Instant::now();
        let value = compute()?;
        self.store(key, start.elapsed().as_secs_f64(), value)
    }

    /// The result stored under `key`, if any (counted as a cache hit).
    fn lookup<T: DeserializeOwned>(&self, key: &str) -> Option<T> {
        let hash = fnv1a(key);
        let file = self.cache_dir.join(format!("{hash:016x}.json"));
        let text = std::fs::read_to_string(&file).ok()?;
        let e = serde_json::from_str::<Entry<T>>(&text).ok()?;
        let mut stats = self.stats.lock().expect("stats lock");
        stats.cache_hits += 1;
        stats.used(hash, e.wall_time_s);
        Some(e.value)
    }

    /// Store `value`, which cost `wall_time_s` to compute, under `key` (counted as a run).
    fn store<T: Serialize>(&self, key: &str, wall_time_s: f64, value: T) -> Result<T, CalibrationError> {
        let hash = fnv1a(key);
        let file = self.cache_dir.join(format!("{hash:016x}.json"));
        let entry = Entry { wall_time_s, value };
        std::fs::write(&file, serde_json::to_string(&entry).expect("serialisable"))
            .map_err(|e| CalibrationError::Io(format!("{}: {e}", file.display())))?;
        let mut stats = self.stats.lock().expect("stats lock");
        stats.runs += 1;
        stats.used(hash, entry.wall_time_s);
        Ok(entry.value)
    }

    /// Every registry observable of the state `after` seconds after first contact at `speed`,
    /// by name (finite values only: JSON has no NaN; a missing one reads as NaN).
    fn state(&self, study: &Study, speed: f64, after: f64) -> Result<BTreeMap<String, f64>, CalibrationError> {
        let task = Task::new(study, Some(speed), Work::PastContact { after_contact_s: after })?;
        let key = format!("state|{}|{after:e}", plan_key(&task.plan));
        if let Some(values) = self.lookup(&key) {
            return Ok(values);
        }
        let s = self.executor.run(std::slice::from_ref(&task), &|_| {})?.remove(0).into_state();
        let values = observables::REGISTRY
            .iter()
            .zip(&s.values)
            .map(|(o, v)| (o.name.to_string(), *v))
            .filter(|(_, v)| v.is_finite())
            .collect();
        self.store(&key, s.wall_time_s, values)
    }

    /// Mean distance (in D) from the profile's points to the simulated boundary, in units of the
    /// boundary offset (half a lattice spacing), and that offset.
    fn profile_distance(
        &self,
        study: &Study,
        speed: f64,
        p: &profile::Profile,
    ) -> Result<(f64, f64), CalibrationError> {
        let plan = study.plan_at_speed(speed)?;
        let key = format!("profile|{}|{}", plan_key(&plan), serde_json::to_string(p).expect("profile serialises"));
        self.cached(&key, || {
            let d = plan.diameter_m(observables::PARTICLE);
            let (sim, _) = impact::run_past_contact(plan.clone(), p.time_s, true)?;
            let c = profile::compare(&sim, p, d);
            Ok((c.mean_distance_over_d, c.boundary_offset_over_d))
        })
    }

    fn judged(&self, study: &Study, speed: f64) -> Result<ImpactResult, CalibrationError> {
        let task = Task::at_speed(study, speed)?;
        Ok(Cached { problem: self }.impacts(std::slice::from_ref(&task), &|_| {})?.remove(0))
    }

    /// The window ends through the one window driver, each run judged through the cache.
    fn window_ends(&self, study: &Study) -> Result<SmoothEnds, CalibrationError> {
        let w = window::run_on(study, &Cached { problem: self }, &|_| {})?;
        Ok(w.smooth_ends())
    }

    /// Simulated values and weighted residuals at parameter values `values`.
    pub fn evaluate(&self, values: &[f64]) -> Result<Evaluation, CalibrationError> {
        let study = self.study_at(values)?;
        self.stats.lock().expect("stats lock").evaluations += 1;
        let ends = match self.targets.iter().any(|t| t.observable.is_window_end()) {
            true => Some(self.window_ends(&study)?),
            false => None,
        };
        let (mut simulated, mut residuals) = (Vec::new(), Vec::new());
        for t in &self.targets {
            let speed = t.speed_m_per_s.unwrap_or(0.0);
            let (sim, scale) = match t.observable {
                Observable::State(o) => {
                    let values = self.state(&study, speed, t.after_contact_s.expect("checked when read"))?;
                    let v = values.get(o.name).copied().ok_or_else(|| {
                        CalibrationError::Invalid(format!(
                            "{}: target `{}` is not defined in this scene (no finite value)",
                            study.path.display(),
                            o.name
                        ))
                    })?;
                    (v, t.value)
                }
                Observable::ReboundDistanceM => {
                    let r = self.judged(&study, speed)?;
                    (r.rebound_distance_m, t.value.max(r.rebound_threshold_m))
                }
                Observable::ProfileMeanDistanceOverD => {
                    let p = t.profile.as_ref().expect("checked when the targets were read");
                    self.profile_distance(&study, speed, p)?
                }
                Observable::VCrMPerS => (ends.expect("searched").v_cr_m_per_s, t.value),
                Observable::VMaxMPerS => (ends.expect("searched").v_max_m_per_s, t.value),
            };
            simulated.push(sim);
            residuals.push(t.weight.sqrt() * (sim - t.value) / scale);
        }
        if let Some(e) = ends {
            simulated.push(e.missing_margin);
            residuals.push(e.missing_margin);
        }
        Ok(Evaluation { simulated, residuals })
    }

    /// Weighted residuals at parameter values `values`.
    pub fn residuals(&self, values: &[f64]) -> Result<Vec<f64>, CalibrationError> {
        Ok(self.evaluate(values)?.residuals)
    }

    /// Parameter values at normalised coordinates `u`.
    pub(super) fn values(&self, u: &[f64]) -> Vec<f64> {
        self.params.iter().zip(u).map(|(p, u)| p.value(*u)).collect()
    }
}

impl CostFunction for Problem {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        let outside: f64 = u.iter().map(|u| (u - u.clamp(0.0, 1.0)).powi(2)).sum();
        let r = self.residuals(&self.values(u)).map_err(|e| Error::msg(e.to_string()))?;
        Ok(r.iter().map(|r| r * r).sum::<f64>() + 1e3 * outside)
    }

    /// A batch of points (a swarm's generation, a simplex) evaluated at once, so that their
    /// simulations reach the executor together; each cost is a function of its point alone, so
    /// the values are those of one-at-a-time evaluation.
    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
        f64: argmin::core::SendAlias,
        Self: argmin::core::SyncAlias,
    {
        use rayon::prelude::*;
        let points: Vec<&Vec<f64>> = params.iter().map(|p| p.borrow()).collect();
        points.par_iter().map(|p| self.cost(p)).collect()
    }
}

/// The problem's executor behind its cache: a batch's tasks found in the cache are answered from
/// it, the rest are judged by the executor in one batch and stored.
struct Cached<'a> {
    problem: &'a Problem,
}

impl Cached<'_> {
    fn key(task: &Task) -> String {
        let criteria = serde_json::to_string(&task.criteria).expect("criteria serialise");
        format!("impact|{}|{criteria}", plan_key(&task.plan))
    }
}

impl Executor for Cached<'_> {
    /// Judged impacts are looked up in the cache (the same keys as before the executor seam, so
    /// caches written earlier are replayed); other work is passed through.
    fn run(&self, tasks: &[Task], progress: &(dyn Fn(&Output) + Sync)) -> Result<Vec<Output>, StudyError> {
        let keys: Vec<Option<String>> = tasks.iter().map(|t| (t.work == Work::Judge).then(|| Cached::key(t))).collect();
        let mut results: Vec<Option<Output>> = keys
            .iter()
            .map(|k| k.as_ref().and_then(|k| self.problem.lookup::<ImpactResult>(k)).map(Output::Impact))
            .collect();
        let missing: Vec<usize> = (0..tasks.len()).filter(|&i| results[i].is_none()).collect();
        let batch: Vec<Task> = missing.iter().map(|&i| tasks[i].clone()).collect();
        for (&i, out) in missing.iter().zip(self.problem.executor.run(&batch, progress)?) {
            results[i] = Some(match (&keys[i], out) {
                (Some(key), Output::Impact(r)) => Output::Impact(
                    self.problem.store(key, r.wall_time_s, r).map_err(|e| StudyError::Executor(e.to_string()))?,
                ),
                (_, other) => other,
            });
        }
        Ok(results.into_iter().map(|r| r.expect("every task answered")).collect())
    }

    fn name(&self) -> &'static str {
        self.problem.executor.name()
    }

    fn threads_per_run(&self) -> usize {
        self.problem.executor.threads_per_run()
    }
}
