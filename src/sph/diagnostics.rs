//! Global diagnostics of a simulation: energy budget, momentum, extremes. Sums run in index order,
//! so they are bit-identical at any thread count.

use super::integrate::Simulation;
use super::tensor::Vec2;
use serde::{Deserialize, Serialize};

/// Energy budget (J per metre of depth).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Energy {
    pub kinetic_j_per_m: f64,
    /// Σ m e: elastic, plastic and viscous parts together.
    pub internal_j_per_m: f64,
    /// Plastic work done so far (included in internal).
    pub plastic_work_j_per_m: f64,
    /// Artificial-viscosity dissipation so far (included in internal).
    pub viscous_dissipation_j_per_m: f64,
    /// Energy stored in the contact penalty now (0 once the bodies have separated).
    pub contact_j_per_m: f64,
    /// Work of the interface forces on the motion so far (≈ −(contact + contact viscous heat)).
    pub interface_work_j_per_m: f64,
    /// Viscous heat of contact pairs so far (included in the viscous dissipation).
    pub contact_viscous_heat_j_per_m: f64,
    /// Work done against cohesive bonds (held by open bonds, spent on broken ones).
    pub adhesion_work_j_per_m: f64,
    /// Energy absorbed by the artificial-stress pair forces (not part of e).
    pub artificial_stress_energy_j_per_m: f64,
    /// Net work drawn from e by its Grüneisen pressure (heat turned back into motion).
    pub thermal_pressure_work_j_per_m: f64,
    /// kinetic + internal + contact + adhesion + artificial stress; conserved by the equations.
    pub total_j_per_m: f64,
}

/// Energy budget of the current state.
pub fn energy(sim: &Simulation) -> Energy {
    let p = &sim.particles;
    let [kinetic, internal] = super::sums::blocked(p.len(), |i| {
        let m = p.m[i];
        [0.5 * m * p.state.v[i].norm_squared(), m * p.state.e[i]]
    });
    let contact = sim.contact_stored_energy();
    let adhesion = sim.ledger.adhesion_work_j_per_m;
    Energy {
        kinetic_j_per_m: kinetic,
        internal_j_per_m: internal,
        plastic_work_j_per_m: sim.ledger.plastic_work_j_per_m,
        viscous_dissipation_j_per_m: sim.ledger.viscous_dissipation_j_per_m,
        contact_j_per_m: contact,
        interface_work_j_per_m: sim.ledger.interface_work_j_per_m,
        contact_viscous_heat_j_per_m: sim.ledger.contact_viscous_heat_j_per_m,
        adhesion_work_j_per_m: adhesion,
        thermal_pressure_work_j_per_m: sim.ledger.thermal_pressure_work_j_per_m,
        artificial_stress_energy_j_per_m: sim.ledger.artificial_stress_energy_j_per_m,
        total_j_per_m: kinetic + internal + contact + adhesion + sim.ledger.artificial_stress_energy_j_per_m,
    }
}

/// Total linear momentum (kg m/s per metre of depth), fixed particles included (they carry none).
pub fn momentum(sim: &Simulation) -> Vec2 {
    let p = &sim.particles;
    p.m.iter().zip(&p.state.v).fold(Vec2::zeros(), |acc, (m, v)| acc + v * *m)
}

/// Elastic energy stored in one body now, (shear, volume) in J per metre of depth (J in RZ):
/// Σ m_i/ρ_i s_i:s_i/(4G) for the deviatoric stress (exact for linear elasticity; s_zz, the
/// out-of-plane or hoop component, from the zero trace) and Σ m_i/ρ_i p_i²/(2K0) for the
/// pressure of the last rate evaluation, K0 = ρ0 c0². The second is a linear thermoelastic
/// ESTIMATE: heated material free to expand has p ≈ 0 and stores nothing, heated material held
/// at its volume stores its thermal pressure's p²/(2K0) as a confined solid does (reading the
/// compression from the density alone would count thermal expansion as stored tension). The
/// first is zero for a body without strength. Failed particles are left out: they carry no
/// tension and no deviatoric stress. A diagnostic of where the spring-back's energy is kept,
/// not part of the energy budget (e holds both).
pub fn elastic_energy(sim: &Simulation, body: usize) -> (f64, f64) {
    let p = &sim.particles;
    let b = &p.bodies[body];
    let g = b.material.shear_modulus();
    let k = b.material.bulk_modulus();
    let (mut shear, mut volume) = (0.0, 0.0);
    for i in b.range.clone() {
        if p.state.is_failed(i) {
            continue;
        }
        let s = p.state.s[i];
        let zz = -(s.xx + s.yy);
        let ss = s.xx * s.xx + s.yy * s.yy + zz * zz + 2.0 * s.xy * s.xy;
        let vol = p.m[i] / p.state.rho[i];
        if g > 0.0 {
            shear += vol * ss / (4.0 * g);
        }
        volume += vol * p.p[i] * p.p[i] / (2.0 * k);
    }
    (shear, volume)
}

/// Largest temperature (K), if temperature is tracked.
pub fn max_temperature(sim: &Simulation) -> Option<f64> {
    sim.particles.state.temperature.as_ref().map(|t| t.iter().copied().fold(f64::NEG_INFINITY, f64::max))
}

/// Largest equivalent plastic strain (0 without plasticity).
pub fn max_plastic_strain(sim: &Simulation) -> f64 {
    sim.particles.state.eps_p.as_ref().map_or(0.0, |e| e.iter().copied().fold(0.0, f64::max))
}

/// Mass-weighted centre and velocity of one body (m, m/s).
pub fn body_centre(sim: &Simulation, body: usize) -> (Vec2, Vec2) {
    let p = &sim.particles;
    let r = p.bodies[body].range.clone();
    let (mut mx, mut mv, mut mt) = (Vec2::zeros(), Vec2::zeros(), 0.0);
    for i in r {
        mx += p.state.x[i] * p.m[i];
        mv += p.state.v[i] * p.m[i];
        mt += p.m[i];
    }
    (mx / mt, mv / mt)
}

/// Axis-aligned extent of one body: (min, max) corners (m).
pub fn body_extent(sim: &Simulation, body: usize) -> (Vec2, Vec2) {
    let p = &sim.particles;
    let r = p.bodies[body].range.clone();
    let mut lo = Vec2::repeat(f64::INFINITY);
    let mut hi = Vec2::repeat(f64::NEG_INFINITY);
    for i in r {
        lo = lo.inf(&p.state.x[i]);
        hi = hi.sup(&p.state.x[i]);
    }
    (lo, hi)
}

/// Smallest same-body pair distance over the lattice spacing (clumping indicator).
pub fn min_pair_distance_over_spacing(sim: &Simulation) -> f64 {
    let p = &sim.particles;
    let list = &sim.neighbours.same;
    let mut best = f64::INFINITY;
    for b in &p.bodies {
        for i in b.range.clone() {
            for k in list.range(i) {
                let j = list.j()[k] as usize;
                best = best.min((p.state.x[i] - p.state.x[j]).norm() / b.spacing_m);
            }
        }
    }
    best
}
