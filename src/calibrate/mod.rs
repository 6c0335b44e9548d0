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

use crate::scene::{self, Study};
use crate::sph::SimulationError;
use crate::study::impact::{self, Criteria, ImpactResult};
use crate::study::observables;
use crate::study::profile;
use crate::study::reference;
use crate::study::window::{self, SmoothEnds};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Error, Executor, IterState, KV, PopulationState, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use nalgebra::DMatrix;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A fitted parameter, resolved.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Parameter {
    pub path: String,
    pub min: f64,
    pub max: f64,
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

/// What a target measures: an observable of the state a stated time after contact (any entry of
/// `study::observables::REGISTRY`, by name), the rebound distance of a judged impact, a window
/// end, or the distance to a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Observable {
    State(&'static observables::Observable),
    ReboundDistanceM,
    VCrMPerS,
    VMaxMPerS,
    ProfileMeanDistanceOverD,
}

impl Serialize for Observable {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl Observable {
    /// The targets that are not state observables.
    const OTHERS: [(&'static str, Observable); 4] = [
        ("rebound_distance_m", Observable::ReboundDistanceM),
        ("v_cr_m_per_s", Observable::VCrMPerS),
        ("v_max_m_per_s", Observable::VMaxMPerS),
        ("profile_mean_distance_over_d", Observable::ProfileMeanDistanceOverD),
    ];
    /// The observable a study names, if any.
    fn named(name: &str) -> Option<Observable> {
        observables::named(name)
            .map(Observable::State)
            .or_else(|| Observable::OTHERS.iter().find(|(n, _)| *n == name).map(|(_, o)| *o))
    }
    /// Its name in a study file.
    pub fn name(self) -> &'static str {
        match self {
            Observable::State(o) => o.name,
            other => Observable::OTHERS.iter().find(|(_, o)| *o == other).expect("listed").0,
        }
    }
    fn is_shape(self) -> bool {
        matches!(self, Observable::State(_))
    }
    fn is_window_end(self) -> bool {
        matches!(self, Observable::VCrMPerS | Observable::VMaxMPerS)
    }
}

/// A target, resolved: its value read from the reference data where the study names a source.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Target {
    pub observable: Observable,
    /// Impact speed (m/s) of shape and rebound targets.
    pub speed_m_per_s: Option<f64>,
    /// Time after contact of shape targets (s).
    pub after_contact_s: Option<f64>,
    /// Target value in the observable's unit (0 for a profile: coincidence).
    pub value: f64,
    pub weight: f64,
    pub source: String,
    /// The profile of a profile target, loaded and validated.
    pub profile: Option<profile::Profile>,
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
}

/// Check the parameters of the `[calibration]` section against the parameter table
/// (`params::settable`: a scene value the study uses, or a material override of a body's
/// material, with the box inside its allowed range).
pub fn parameters(study: &Study) -> Result<Vec<Parameter>, CalibrationError> {
    let cal = section(study)?;
    let path = &study.path;
    let mut out = Vec::new();
    for (k, p) in cal.parameters.iter().enumerate() {
        let field = format!("calibration.parameters[{k}]");
        let (lo, hi) = study
            .settable(&p.path)
            .map_err(|why| CalibrationError::Invalid(format!("{}: field `{field}.path`: {why}", path.display())))?;
        if !(p.min >= lo && p.max <= hi && p.min < p.max && p.start >= p.min && p.start <= p.max)
            || (p.log && p.min <= 0.0)
        {
            return Err(CalibrationError::Invalid(format!(
                "{}: field `{field}`: need {lo:e} ≤ min < max ≤ {hi:e}, min ≤ start ≤ max (and min > 0 in log space)",
                path.display()
            )));
        }
        out.push(Parameter { path: p.path.clone(), min: p.min, max: p.max, log: p.log, start: p.start });
    }
    if out.is_empty() || cal.targets.is_empty() {
        return Err(CalibrationError::Invalid(format!(
            "{}: a calibration needs parameters and targets",
            path.display()
        )));
    }
    Ok(out)
}

fn section(study: &Study) -> Result<&scene::raw::Calibration, CalibrationError> {
    study
        .calibration()
        .ok_or_else(|| CalibrationError::Invalid(format!("{}: no [calibration] section", study.path.display())))
}

/// The solver chosen in the `[calibration]` section.
pub fn solver(study: &Study) -> Result<Solver, CalibrationError> {
    let cal = section(study)?;
    let path = &study.path;
    use scene::raw::SolverKind;
    match cal.solver {
        SolverKind::NelderMead if cal.multi_start <= 64 => Ok(Solver::NelderMead { multi_start: cal.multi_start }),
        SolverKind::NelderMead => Err(CalibrationError::Invalid(format!(
            "{}: field `calibration.multi_start`: {} is outside 0–64",
            path.display(),
            cal.multi_start
        ))),
        SolverKind::ParticleSwarm if (2..=256).contains(&cal.swarm_size) => {
            Ok(Solver::ParticleSwarm { particles: cal.swarm_size, seed: cal.seed })
        }
        SolverKind::ParticleSwarm => Err(CalibrationError::Invalid(format!(
            "{}: field `calibration.swarm_size`: {} is outside 2–256",
            path.display(),
            cal.swarm_size
        ))),
    }
}

/// Resolve the targets of the `[calibration]` section (values named by `reference` are read
/// from `data_dir/published_windows.csv`).
pub fn targets(study: &Study) -> Result<Vec<Target>, CalibrationError> {
    let cal = section(study)?;
    let (path, data_dir) = (&study.path, &study.data_dir);
    let names = format!(
        "{}, or a state observable: {}",
        Observable::OTHERS.map(|(n, _)| n).join(", "),
        observables::names()
    );
    let mut out = Vec::new();
    for (k, t) in cal.targets.iter().enumerate() {
        let field = format!("calibration.targets[{k}]");
        let bad = |what: String| CalibrationError::Invalid(format!("{}: field `{field}{what}", path.display()));
        let Some(observable) = Observable::named(&t.observable) else {
            return Err(bad(format!(".observable`: '{}'; allowed {names}", t.observable)));
        };
        let profile = match (&t.profile, observable) {
            (Some(file), Observable::ProfileMeanDistanceOverD) => {
                let dir = path.parent().unwrap_or(Path::new("."));
                Some(profile::load(&dir.join(file))?)
            }
            (None, Observable::ProfileMeanDistanceOverD) => {
                return Err(bad(".profile`: a profile target needs its profile file".into()));
            }
            (Some(_), _) => return Err(bad(".profile`: only profile targets take a profile file".into())),
            (None, _) => None,
        };
        let value = match (&t.value, &t.reference) {
            (None, None) if profile.is_some() => 0.0,
            (Some(v), None) if profile.is_none() => *v,
            (None, Some(source)) if observable.is_window_end() => {
                let windows = reference::published_windows(data_dir)?;
                let allowed: Vec<&str> = windows.iter().map(|w| w.source.as_str()).collect();
                let w = windows
                    .iter()
                    .find(|w| &w.source == source)
                    .ok_or_else(|| bad(format!(".reference`: '{source}'; allowed {}", allowed.join(", "))))?;
                if observable == Observable::VCrMPerS { w.v_cr_m_per_s } else { w.v_max_m_per_s }
            }
            (None, Some(_)) => return Err(bad("`: `reference` is offered for window ends only".into())),
            _ if profile.is_some() => return Err(bad("`: a profile target takes no `value` or `reference`".into())),
            _ => return Err(bad("`: give exactly one of `value` and `reference`".into())),
        };
        let speed = t.speed_m_per_s;
        let after = t.after_contact_s;
        let shape_ok = !observable.is_shape() || after.is_some_and(|a| a > 0.0);
        let speed_ok = if observable.is_window_end() { speed.is_none() } else { speed.is_some_and(|v| v > 0.0) };
        let after_ok = observable.is_shape() || after.is_none();
        if !(shape_ok && speed_ok && after_ok) {
            return Err(bad(
                "`: state targets need speed_m_per_s > 0 and after_contact_s > 0; rebound targets need speed_m_per_s > 0 only; window ends take neither".into(),
            ));
        }
        if !((value > 0.0 || profile.is_some()) && t.weight >= 0.0) {
            return Err(bad("`: the value must be > 0 and the weight ≥ 0".into()));
        }
        out.push(Target {
            observable,
            speed_m_per_s: speed,
            after_contact_s: after,
            value,
            weight: t.weight,
            source: t.source.clone(),
            profile,
        });
    }
    Ok(out)
}

/// The text a cached result is keyed by: the resolved plan as JSON plus a hash of every body's
/// lattice (positions and fixed flags), which the plan's JSON leaves out (`#[serde(skip)]`, to
/// keep summaries small). Without it a value that moves the lattice but not the particle counts
/// (`particle.gap_spacings`, calibratable) hit the cache entry of another lattice.
pub fn plan_key(plan: &crate::sph::Plan) -> String {
    let mut key = serde_json::to_string(plan).expect("plan serialises");
    for b in &plan.bodies {
        let mut text = String::with_capacity(34 * b.lattice.positions.len());
        for (x, f) in b.lattice.positions.iter().zip(&b.lattice.fixed) {
            text.push_str(&format!("{:016x}{:016x}{}", x.x.to_bits(), x.y.to_bits(), u8::from(*f)));
        }
        key.push_str(&format!("|lattice {:016x}", fnv1a(&text)));
    }
    key
}

/// 64-bit FNV-1a hash (stable across builds and platforms).
pub fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf29ce484222325u64, |h, b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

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

/// A cache entry: a simulation's result and what it cost.
#[derive(Serialize, Deserialize)]
struct Entry<T> {
    wall_time_s: f64,
    value: T,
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
            params: parameters(&study)?,
            targets: targets(&study)?,
            solver: solver(&study)?,
            max_iterations: cal.max_iterations,
            cache_dir: cache_dir.to_path_buf(),
            stats: Default::default(),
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
        let hash = fnv1a(key);
        let file = self.cache_dir.join(format!("{hash:016x}.json"));
        if let Ok(text) = std::fs::read_to_string(&file)
            && let Ok(e) = serde_json::from_str::<Entry<T>>(&text)
        {
            let mut stats = self.stats.lock().expect("stats lock");
            stats.cache_hits += 1;
            stats.used(hash, e.wall_time_s);
            return Ok(e.value);
        }
        let start = std::time::Instant::now();
        let value = compute()?;
        let entry = Entry { wall_time_s: start.elapsed().as_secs_f64(), value };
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
        let plan = study.plan_at_speed(speed)?;
        let key = format!("state|{}|{after:e}", plan_key(&plan));
        self.cached(&key, || {
            let (sim, _) = impact::run_past_contact(plan.clone(), after, true)?;
            let state = observables::State::of(&sim);
            Ok(observables::REGISTRY
                .iter()
                .map(|o| (o.name.to_string(), (o.measure)(&state)))
                .filter(|(_, v)| v.is_finite())
                .collect())
        })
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
            let body = &plan.bodies[observables::PARTICLE];
            let d = body.width_m();
            let (sim, _) = impact::run_past_contact(plan.clone(), p.time_s, true)?;
            let c = profile::compare(&sim, p, d);
            Ok((c.mean_distance_over_d, c.boundary_offset_over_d))
        })
    }

    fn judged(&self, study: &Study, speed: f64) -> Result<ImpactResult, CalibrationError> {
        self.judged_plan(study.plan_at_speed(speed)?, &study.criteria)
    }

    fn judged_plan(&self, plan: crate::sph::Plan, criteria: &Criteria) -> Result<ImpactResult, CalibrationError> {
        let key =
            format!("impact|{}|{}", plan_key(&plan), serde_json::to_string(criteria).expect("criteria serialise"));
        self.cached(&key, || Ok(impact::run(plan.clone(), criteria)?))
    }

    /// The window ends through the one window driver, each run judged through the cache.
    fn window_ends(&self, study: &Study) -> Result<SmoothEnds, CalibrationError> {
        let w = window::run_with(study, &|plan| self.judged_plan(plan, &study.criteria), &|_| {})?;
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

    fn values(&self, u: &[f64]) -> Vec<f64> {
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
}

/// One row of the iteration log.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Iterate {
    /// Which start (0: the stated one; multi-start Nelder–Mead only, else 0).
    pub start: u32,
    pub iteration: u64,
    /// Best cost so far in this start.
    pub cost: f64,
    /// Best values so far in this start.
    pub values: Vec<f64>,
}

struct Log {
    rows: Arc<Mutex<Vec<Iterate>>>,
    params: Vec<Parameter>,
    start: u32,
}

impl Log {
    fn push(&self, iteration: u64, cost: f64, u: &[f64]) {
        let values = self.params.iter().zip(u).map(|(p, u)| p.value(*u)).collect();
        self.rows.lock().expect("log lock").push(Iterate { start: self.start, iteration, cost, values });
    }
}

impl Observe<IterState<Vec<f64>, (), (), (), (), f64>> for Log {
    fn observe_iter(&mut self, state: &IterState<Vec<f64>, (), (), (), (), f64>, _kv: &KV) -> Result<(), Error> {
        if let Some(u) = state.get_best_param() {
            self.push(state.get_iter(), state.get_best_cost(), u);
        }
        Ok(())
    }
}

impl Observe<PopulationState<Particle<Vec<f64>, f64>, f64>> for Log {
    fn observe_iter(&mut self, state: &PopulationState<Particle<Vec<f64>, f64>, f64>, _kv: &KV) -> Result<(), Error> {
        if let Some(p) = state.get_best_param() {
            self.push(state.get_iter(), state.get_best_cost(), &p.position);
        }
        Ok(())
    }
}

/// Point `k` (from 1) of the Halton sequence in `n` dimensions (bases: the first primes).
pub fn halton(k: u32, n: usize) -> Vec<f64> {
    const PRIMES: [u32; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    (0..n)
        .map(|d| {
            let b = PRIMES[d % PRIMES.len()];
            let (mut f, mut r, mut i) = (1.0, 0.0, k);
            while i > 0 {
                f /= b as f64;
                r += f * (i % b) as f64;
                i /= b;
            }
            r
        })
        .collect()
}

/// Result of a calibration.
#[derive(Clone, Debug, Serialize)]
pub struct Calibrated {
    pub parameters: Vec<Parameter>,
    pub solver: Solver,
    pub targets: Vec<Target>,
    pub best: Vec<f64>,
    /// Simulated value of each target at the best point (then the missing-window margin, when
    /// there are window targets).
    pub simulated: Vec<f64>,
    pub cost: f64,
    /// Solver iterations, all starts together.
    pub iterations: u64,
    /// Normalised start point of each start (Nelder–Mead) and the cost it reached.
    pub starts: Vec<(Vec<f64>, f64)>,
    /// Linearised 68 % half-widths (same units as the values); `None` when rank deficient.
    pub intervals: Option<Vec<f64>>,
    pub warnings: Vec<String>,
    /// One-at-a-time sensitivity: change of cost for ±5 % of each parameter's range.
    pub sensitivity: Vec<(String, f64, f64)>,
    pub log: Vec<Iterate>,
    pub stats: Stats,
}

fn argmin_error(e: Error) -> CalibrationError {
    CalibrationError::Invalid(e.to_string())
}

/// Nelder–Mead from normalised point `u0`: (best point, cost, iterations, problem back).
fn nelder_mead(
    problem: Problem,
    u0: &[f64],
    log: Log,
    max_iterations: u64,
) -> Result<(Vec<f64>, f64, u64, Problem), CalibrationError> {
    let n = u0.len();
    let mut simplex = vec![u0.to_vec()];
    for k in 0..n {
        let mut u = u0.to_vec();
        u[k] = if u[k] + 0.15 <= 1.0 { u[k] + 0.15 } else { u[k] - 0.15 };
        simplex.push(u);
    }
    let solver = NelderMead::new(simplex).with_sd_tolerance(1e-8).map_err(argmin_error)?;
    let mut res = Executor::new(problem, solver)
        .configure(|s| s.max_iters(max_iterations))
        .add_observer(log, ObserverMode::Always)
        .run()
        .map_err(argmin_error)?;
    let state = res.state();
    let best = state.get_best_param().cloned().unwrap_or_else(|| u0.to_vec());
    let (cost, iterations) = (state.get_best_cost(), state.get_iter());
    Ok((best, cost, iterations, res.problem.take_problem().expect("the problem is returned")))
}

/// Run the calibration with the solver the study chose.
pub fn run(problem: Problem) -> Result<Calibrated, CalibrationError> {
    std::fs::create_dir_all(&problem.cache_dir)
        .map_err(|e| CalibrationError::Io(format!("{}: {e}", problem.cache_dir.display())))?;
    let n = problem.params.len();
    let rows = Arc::new(Mutex::new(Vec::new()));
    let params = problem.params.clone();
    let stats = problem.stats.clone();
    let (solver, max_iterations) = (problem.solver, problem.max_iterations);
    let log = |start| Log { rows: rows.clone(), params: params.clone(), start };
    let mut starts = Vec::new();
    let (u_best, cost, iterations, problem) = match solver {
        Solver::NelderMead { multi_start } => {
            let stated: Vec<f64> = params.iter().map(|p| p.coordinate(p.start)).collect();
            let mut problem = problem;
            let mut best: Option<(Vec<f64>, f64)> = None;
            let mut iterations = 0;
            for s in 0..=multi_start {
                let u0 = if s == 0 { stated.clone() } else { halton(s, n) };
                let (u, c, it, p) = nelder_mead(problem, &u0, log(s), max_iterations)?;
                problem = p;
                iterations += it;
                starts.push((u0, c));
                if best.as_ref().is_none_or(|(_, b)| c < *b) {
                    best = Some((u, c));
                }
            }
            let (u, c) = best.expect("at least one start");
            (u, c, iterations, problem)
        }
        Solver::ParticleSwarm { particles, seed } => {
            let swarm = ParticleSwarm::new((vec![0.0; n], vec![1.0; n]), particles as usize)
                .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
            let mut res = Executor::new(problem, swarm)
                .configure(|s| s.max_iters(max_iterations))
                .add_observer(log(0), ObserverMode::Always)
                .run()
                .map_err(argmin_error)?;
            let state = res.state();
            let u = state.get_best_param().map(|p| p.position.clone()).expect("a swarm has a best particle");
            let (c, it) = (state.get_best_cost(), state.get_iter());
            (u, c, it, res.problem.take_problem().expect("the problem is returned"))
        }
    };
    let best = problem.values(&u_best);
    // Finite-difference Jacobian of the residuals in normalised coordinates.
    let at_best = problem.evaluate(&best)?;
    let r0 = at_best.residuals.clone();
    let m = r0.len();
    // One pair of points per parameter serves both: ±5 % of the range (central differences
    // over a step that spans the roughness of a coarse simulation, and the sensitivity table).
    let step = 0.05;
    let mut jac = DMatrix::<f64>::zeros(m, n);
    let mut sensitivity = Vec::new();
    let sum_sq = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
    for k in 0..n {
        let shifted = |du: f64| {
            let mut u = u_best.clone();
            u[k] = (u[k] + du).clamp(0.0, 1.0);
            u
        };
        let (up, dn) = (shifted(step), shifted(-step));
        let (ru, rd) = (problem.residuals(&problem.values(&up))?, problem.residuals(&problem.values(&dn))?);
        for i in 0..m {
            jac[(i, k)] = (ru[i] - rd[i]) / (up[k] - dn[k]);
        }
        sensitivity.push((problem.params[k].path.clone(), sum_sq(&rd) - cost, sum_sq(&ru) - cost));
    }
    let mut warnings = Vec::new();
    let jtj = jac.transpose() * &jac;
    let eig = jtj.clone().symmetric_eigen();
    let (emax, emin) = eig.eigenvalues.iter().fold((0.0f64, f64::INFINITY), |(a, b), &e| (a.max(e), b.min(e)));
    let intervals = if m <= n {
        warnings.push(format!("{m} residuals for {n} parameters: no degrees of freedom for an interval"));
        None
    } else if !(emin > 0.0) || emax / emin > 1e10 {
        warnings.push(format!("JᵀJ is rank deficient (eigenvalues {emin:.3e} … {emax:.3e}): some combination of parameters is not identified"));
        None
    } else {
        let sigma2 = sum_sq(&r0) / (m - n) as f64;
        let cov = jtj.try_inverse().expect("positive definite") * sigma2;
        Some(
            (0..n)
                .map(|k| {
                    let du = cov[(k, k)].sqrt();
                    let p = &problem.params[k];
                    0.5 * (p.value((u_best[k] + du).min(1.0)) - p.value((u_best[k] - du).max(0.0))).abs()
                })
                .collect(),
        )
    };
    let log = rows.lock().expect("log lock").clone();
    let stats = stats.lock().expect("stats lock").clone();
    Ok(Calibrated {
        parameters: params,
        solver,
        targets: problem.targets.clone(),
        best,
        simulated: at_best.simulated,
        cost,
        iterations,
        starts,
        intervals,
        warnings,
        sensitivity,
        log,
        stats,
    })
}
