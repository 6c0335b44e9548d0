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

use super::executor::{Executor, Local, Output, Task, Work, batch};
use super::impact::Criteria;
use crate::sph::{Plan, Simulation, diagnostics};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Bound on |E_total − E_total(0)| / E_kinetic(0) for a finished cell: the solver's default
/// `time.max_energy_drift`, so a cell beyond it stops with that diagnosis instead of finishing.
pub const ENERGY_BOUND: f64 = 0.05;

/// How a cell ended.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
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
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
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
#[derive(Clone, Debug, Serialize, Deserialize)]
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
    let mut run = CellRun::new(plan, speed, ppd);
    while !run.advance() {}
    run.finish()
}

/// A cell in progress, one step at a time, so that it can be checkpointed and continued.
pub struct CellRun {
    sim: Simulation,
    kept: CellState,
    start: Instant,
}

/// What a cell has gathered so far (besides the simulation).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct CellState {
    speed_m_per_s: f64,
    particles_per_diameter: u32,
    e0: diagnostics::Energy,
    lo: f64,
    hi: f64,
    min_pair: f64,
    diagnosis: Option<String>,
    earlier_wall_s: f64,
}

/// A [`CellRun`] at a step boundary.
#[derive(Serialize, Deserialize)]
pub struct CellCheckpoint {
    sim: crate::sph::checkpoint::Checkpoint,
    kept: CellState,
}

impl CellRun {
    pub fn new(plan: Plan, speed: f64, ppd: u32) -> Self {
        let sim = Simulation::new(plan);
        let e0 = diagnostics::energy(&sim);
        let kept = CellState {
            speed_m_per_s: speed,
            particles_per_diameter: ppd,
            e0,
            lo: 1.0,
            hi: 1.0,
            min_pair: f64::INFINITY,
            diagnosis: None,
            earlier_wall_s: 0.0,
        };
        CellRun { sim, kept, start: Instant::now() }
    }

    /// The simulation as it stands.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// One step (`true`: the cell has ended, at its end time or with a diagnosis).
    pub fn advance(&mut self) -> bool {
        if self.sim.finished() || self.kept.diagnosis.is_some() {
            return true;
        }
        if let Err(e) = self.sim.step() {
            self.kept.diagnosis = Some(e.to_string());
            return true;
        }
        if self.sim.step % 10 == 0 {
            let (a, b) = density_extremes(&self.sim);
            self.kept.lo = self.kept.lo.min(a);
            self.kept.hi = self.kept.hi.max(b);
            self.kept.min_pair = self.kept.min_pair.min(diagnostics::min_pair_distance_over_spacing(&self.sim));
        }
        false
    }

    pub fn checkpoint(&self) -> CellCheckpoint {
        let mut kept = self.kept.clone();
        kept.earlier_wall_s += self.start.elapsed().as_secs_f64();
        CellCheckpoint { sim: crate::sph::checkpoint::Checkpoint::of(&self.sim), kept }
    }

    pub fn restore(
        plan: Plan,
        ck: CellCheckpoint,
        path: &std::path::Path,
    ) -> Result<Self, crate::sph::checkpoint::CheckpointError> {
        Ok(CellRun { sim: ck.sim.restore(plan, path)?, kept: ck.kept, start: Instant::now() })
    }

    pub fn finish(self) -> Cell {
        let CellRun { sim, kept, start } = self;
        let e1 = diagnostics::energy(&sim);
        let err = (e1.total_j_per_m - kept.e0.total_j_per_m).abs() / kept.e0.kinetic_j_per_m;
        let diagnosis = kept.diagnosis;
        Cell {
            speed_m_per_s: kept.speed_m_per_s,
            courant: sim.plan.time.courant,
            particles_per_diameter: kept.particles_per_diameter,
            end_time_s: sim.plan.time.end_time_s,
            status: if diagnosis.is_none() { Status::Finished } else { Status::Stopped },
            energy_closes: diagnosis.is_none() && err <= ENERGY_BOUND,
            diagnosis,
            steps: sim.step,
            reached_time_s: sim.time_s,
            energy_error_over_initial_kinetic: err,
            min_pair_distance_over_spacing: kept.min_pair,
            max_density_ratio: kept.hi,
            min_density_ratio: kept.lo,
            max_tensile_fraction: sim.counters.max_tensile_fraction,
            all_finite: finite(&sim),
            wall_time_s: kept.earlier_wall_s + start.elapsed().as_secs_f64(),
        }
    }
}

/// The cells of the grid, `(speed, courant, cells across, end time)`, in the order of the
/// results.
pub fn cells(grid: &Grid) -> Vec<(f64, f64, u32, f64)> {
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
}

/// Run the whole grid on this machine, cells in parallel (one thread each);
/// `plan_for(speed, courant, ppd, end)`, each given the grid's step budget.
pub fn run(grid: &Grid, plan_for: &(dyn Fn(f64, f64, u32, f64) -> Plan + Sync)) -> Vec<Cell> {
    let tasks: Vec<Task> = cells(grid)
        .into_iter()
        .map(|(v, c, n, t)| {
            let mut plan = plan_for(v, c, n, t);
            plan.time.max_steps = grid.max_steps;
            Task::from_plan(plan, Work::StressCell { particles_per_diameter: n }, Criteria::default())
        })
        .collect();
    run_on(&Local::default(), &tasks).expect("a stress cell records its failure instead of returning it")
}

/// Run the cells (`Work::StressCell` tasks) as one batch on `executor`.
pub fn run_on(executor: &dyn Executor, tasks: &[Task]) -> Result<Vec<Cell>, super::StudyError> {
    batch(executor, tasks, Output::into_cell)
}
