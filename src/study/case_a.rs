//! Case A (Manap et al. 2011, after Dykhuizen et al. 1999): a Cu particle on steel at 700 m/s,
//! its shape sampled at a fixed interval from 0 to the end time (250 ns in the study): shape
//! measures for the table and particle frames for the shapes figure. `report` turns the result
//! into its page.

use super::observables::{self, PARTICLE};
use crate::sph::{Plan, Simulation, SimulationError, diagnostics};
use serde::Serialize;
use std::time::Instant;

/// Particles of one snapshot: (x, y) in units of D, plastic strain, body index.
#[derive(Clone, Debug)]
pub struct Frame {
    pub time_ns: f64,
    pub points: Vec<(f64, f64, f64, u32)>,
}

/// One row of the Case A shape table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ShapeRow {
    pub time_ns: f64,
    pub flattening_ratio: f64,
    pub height_ratio: f64,
    pub crater_depth_um: f64,
    pub crater_width_um: f64,
    pub contact_length_um: f64,
    pub max_plastic_strain: f64,
    pub max_temperature_k: f64,
}

/// Results of the Case A study.
pub struct CaseA {
    pub plan: Plan,
    pub rows: Vec<ShapeRow>,
    pub frames: Vec<Frame>,
    pub steps: u64,
    pub energy_error: f64,
    pub wall_time_s: f64,
}

/// Run Case A, sampling shapes every `interval_s` (s).
pub fn run(plan: Plan, interval_s: f64) -> Result<CaseA, SimulationError> {
    let start = Instant::now();
    let d = plan.diameter_m(PARTICLE);
    let mut sim = Simulation::new(plan);
    let e0 = diagnostics::energy(&sim);
    let (mut rows, mut frames) = (Vec::new(), Vec::new());
    let mut next = 0.0;
    let sample = |sim: &Simulation, rows: &mut Vec<ShapeRow>, frames: &mut Vec<Frame>| {
        let o = observables::impact(sim);
        rows.push(ShapeRow {
            time_ns: sim.time_s * 1e9,
            flattening_ratio: o.flattening_ratio,
            height_ratio: o.height_ratio,
            crater_depth_um: o.crater_depth_m * 1e6,
            crater_width_um: o.crater_width_m * 1e6,
            contact_length_um: o.contact_length_m * 1e6,
            max_plastic_strain: diagnostics::max_plastic_strain(sim),
            max_temperature_k: diagnostics::max_temperature(sim).unwrap_or(f64::NAN),
        });
        let p = &sim.particles;
        let eps = p.state.eps_p.as_ref();
        frames.push(Frame {
            time_ns: sim.time_s * 1e9,
            points: (0..p.len())
                .map(|i| (p.state.x[i].x / d, p.state.x[i].y / d, eps.map_or(0.0, |e| e[i]), p.body[i]))
                .collect(),
        });
    };
    loop {
        if sim.time_s >= next * (1.0 - 1e-9) {
            sample(&sim, &mut rows, &mut frames);
            next += interval_s;
        }
        if sim.finished() {
            break;
        }
        sim.step()?;
    }
    let e1 = diagnostics::energy(&sim);
    Ok(CaseA {
        energy_error: (e1.total_j_per_m - e0.total_j_per_m).abs() / e0.kinetic_j_per_m,
        steps: sim.step,
        wall_time_s: start.elapsed().as_secs_f64(),
        plan: sim.plan.clone(),
        rows,
        frames,
    })
}
