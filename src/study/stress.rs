//! Stability under stress: a grid over impact speed, Courant number, resolution and end time. Every
//! cell must end either with a finite result whose energy budget closes within
//! [`ENERGY_BOUND`] of the initial kinetic energy, or with a clean stop that names what went wrong
//! (divergence diagnosis, collapsed step, step limit) — never NaN in an output and never a hang
//! (a step budget bounds every cell).
//!
//! Indicators recorded per cell: smallest same-body pair distance over the spacing (clumping,
//! tensile instability), extreme density ratios ρ/ρ0 over the run, and the largest fraction of
//! particles in principal tension (where the artificial stress acts: the zero-energy/tensile
//! indicator chosen here).

use crate::sph::{Plan, Simulation, diagnostics};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Bound on |E_total − E_total(0)| / E_kinetic(0) for a finished cell: the solver's default
/// `time.max_energy_drift`, so a cell beyond it stops with that diagnosis instead of finishing.
pub const ENERGY_BOUND: f64 = 0.05;

/// How a cell ended.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Reached its end time.
    Finished,
    /// Stopped with a diagnosis (diverged, broke an invariant, ran out of steps).
    Stopped,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Finished => "finished",
            Status::Stopped => "stopped",
        })
    }
}

/// One cell of the grid.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Cell {
    pub speed_m_per_s: f64,
    pub courant: f64,
    pub particles_per_diameter: u32,
    pub end_time_s: f64,
    pub status: Status,
    pub diagnosis: Option<String>,
    pub steps: u64,
    pub reached_time_s: f64,
    pub energy_error_over_initial_kinetic: f64,
    pub energy_closes: bool,
    pub min_pair_distance_over_spacing: f64,
    pub max_density_ratio: f64,
    pub min_density_ratio: f64,
    pub max_tensile_fraction: f64,
    pub all_finite: bool,
    pub wall_time_s: f64,
}

/// Grid axes.
#[derive(Clone, Debug, Serialize)]
pub struct Grid {
    pub speeds_m_per_s: Vec<f64>,
    pub courants: Vec<f64>,
    pub resolutions: Vec<u32>,
    pub end_times_s: Vec<f64>,
    pub max_steps: u64,
}

fn density_extremes(sim: &Simulation) -> (f64, f64) {
    let p = &sim.particles;
    let mut lo = f64::INFINITY;
    let mut hi: f64 = 0.0;
    for b in &p.bodies {
        let rho0 = b.material.reference_density();
        for i in b.range.clone() {
            let r = p.state.rho[i] / rho0;
            lo = lo.min(r);
            hi = hi.max(r);
        }
    }
    (lo, hi)
}

fn finite(sim: &Simulation) -> bool {
    let st = &sim.particles.state;
    st.x.iter().chain(&st.v).all(|v| v.x.is_finite() && v.y.is_finite())
        && st.rho.iter().chain(&st.e).chain(&sim.particles.p).all(|v| v.is_finite())
        && st.s.iter().all(|s| s.is_finite())
}

/// Run one cell.
pub fn cell(plan: Plan, speed: f64, ppd: u32) -> Cell {
    let start = Instant::now();
    let (courant, end_time_s) = (plan.time.courant, plan.time.end_time_s);
    let mut sim = Simulation::new(plan);
    let e0 = diagnostics::energy(&sim);
    let (mut lo, mut hi) = (1.0f64, 1.0f64);
    let mut min_pair = f64::INFINITY;
    let mut diagnosis = None;
    while !sim.finished() {
        if let Err(e) = sim.step() {
            diagnosis = Some(e.to_string());
            break;
        }
        if sim.step % 10 == 0 {
            let (a, b) = density_extremes(&sim);
            lo = lo.min(a);
            hi = hi.max(b);
            min_pair = min_pair.min(diagnostics::min_pair_distance_over_spacing(&sim));
        }
    }
    let e1 = diagnostics::energy(&sim);
    let err = (e1.total_j_per_m - e0.total_j_per_m).abs() / e0.kinetic_j_per_m;
    Cell {
        speed_m_per_s: speed,
        courant,
        particles_per_diameter: ppd,
        end_time_s,
        status: if diagnosis.is_none() { Status::Finished } else { Status::Stopped },
        energy_closes: diagnosis.is_none() && err <= ENERGY_BOUND,
        diagnosis,
        steps: sim.step,
        reached_time_s: sim.time_s,
        energy_error_over_initial_kinetic: err,
        min_pair_distance_over_spacing: min_pair,
        max_density_ratio: hi,
        min_density_ratio: lo,
        max_tensile_fraction: sim.counters.max_tensile_fraction,
        all_finite: finite(&sim),
        wall_time_s: start.elapsed().as_secs_f64(),
    }
}

/// Run the whole grid, cells in parallel (one thread each); `plan_for(speed, courant, ppd, end)`.
pub fn run(grid: &Grid, plan_for: &(dyn Fn(f64, f64, u32, f64) -> Plan + Sync)) -> Vec<Cell> {
    let mut cells = Vec::new();
    for &v in &grid.speeds_m_per_s {
        for &c in &grid.courants {
            for &n in &grid.resolutions {
                for &t in &grid.end_times_s {
                    cells.push((v, c, n, t));
                }
            }
        }
    }
    cells
        .par_iter()
        .map(|&(v, c, n, t)| {
            let mut plan = plan_for(v, c, n, t);
            plan.time.max_steps = grid.max_steps;
            let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool");
            pool.install(|| cell(plan, v, n))
        })
        .collect()
}
