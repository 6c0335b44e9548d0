//! The solvers (argmin's Nelder–Mead, with multi-start from a Halton design, and its particle
//! swarm), the observer that logs every iterate, and the analysis of the best point (linearised
//! intervals from a central-difference Jacobian, one-at-a-time sensitivity).

use super::problem::{Problem, Stats};
use super::targets::Target;
use super::{CalibrationError, Parameter, Solver};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Error, Executor, IterState, KV, PopulationState, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use nalgebra::DMatrix;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::{Arc, Mutex};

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
    // The 2n points at once: their simulations reach the executor together (a Slurm cluster
    // runs them side by side); each result is a function of its point alone.
    let shifted = |k: usize, du: f64| {
        let mut u = u_best.clone();
        u[k] = (u[k] + du).clamp(0.0, 1.0);
        u
    };
    let points: Vec<(usize, Vec<f64>, Vec<f64>)> = (0..n).map(|k| (k, shifted(k, step), shifted(k, -step))).collect();
    let pairs = points
        .par_iter()
        .map(|(_, up, dn)| Ok((problem.residuals(&problem.values(up))?, problem.residuals(&problem.values(dn))?)))
        .collect::<Result<Vec<_>, CalibrationError>>()?;
    for ((k, up, dn), (ru, rd)) in points.iter().zip(pairs) {
        let k = *k;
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
