//! Two elastic bodies collide (tests/fixtures/elastic-collision.toml): a copper disc hits a free
//! steel block at 100 m/s and bounces off. The block is free (no fixed rows), so momentum has
//! nowhere to go.

use super::common;
use coldspray::sph::diagnostics;
use coldspray::study::observables;

#[test]
fn elastic_collision_conserves_momentum_and_energy_and_separates() {
    let plan = common::plan("tests/fixtures/elastic-collision.toml", &[]);
    let mut sim = coldspray::sph::Simulation::new(plan);
    let p0 = diagnostics::momentum(&sim);
    let e0 = diagnostics::energy(&sim);
    let mut max_contact_pairs = 0;
    let mut max_drift: f64 = 0.0;
    while !sim.finished() {
        sim.step().expect("the collision runs");
        max_contact_pairs = max_contact_pairs.max(sim.neighbours.cross.len());
        let e = diagnostics::energy(&sim);
        max_drift = max_drift.max((e.total_j_per_m - e0.total_j_per_m).abs() / e0.kinetic_j_per_m);
    }
    let p1 = diagnostics::momentum(&sim);
    let e1 = diagnostics::energy(&sim);
    // Linear momentum: every pair force is antisymmetric, so only round-off moves it. The scale is
    // |p0| times the number of steps times machine epsilon, far below 1e-10 |p0|.
    assert!((p1 - p0).norm() < 1e-10 * p0.norm(), "momentum {p0} → {p1}");
    // Total energy (kinetic + internal + contact): conserved by the semi-discrete equations; the
    // midpoint integrator's error over the run is what remains. Bound: 0.5 % of the initial
    // kinetic energy at every step.
    assert!(max_drift < 5e-3, "energy drift {max_drift:.3e} of initial kinetic energy");
    // They met …
    assert!(max_contact_pairs > 0, "the bodies never came into contact");
    // … and separated: no cross-body pair is left within the kernel support, and the disc moves up.
    let o = observables::impact(&sim);
    let h2 = 2.0 * sim.kernel.h;
    let cross_close = (0..sim.particles.len()).any(|i| {
        sim.neighbours.cross.range(i).any(|k| {
            let j = sim.neighbours.cross.j()[k] as usize;
            (sim.particles.state.x[i] - sim.particles.state.x[j]).norm() < h2
        })
    });
    assert!(!cross_close, "bodies still in contact at the end");
    // The block is free, so "separate" means the relative velocity has reversed: the disc now
    // moves up relative to the block's centre of mass.
    let (_, v_block) = diagnostics::body_centre(&sim, observables::SUBSTRATE);
    let v_rel = o.particle_velocity_m_per_s[1] - v_block.y;
    assert!(v_rel > 0.0, "relative velocity {v_rel} m/s: the bodies do not move apart");
    // Elastic bodies: no plastic work, and most of the energy is back in motion (the rest is
    // vibration of both bodies and viscous heating); the rebound is not trivial.
    assert_eq!(e1.plastic_work_j_per_m, 0.0);
    eprintln!(
        "elastic collision: drift {max_drift:.3e}, restitution (relative) {:.3}, KE1/KE0 {:.3}",
        v_rel / 100.0,
        e1.kinetic_j_per_m / e0.kinetic_j_per_m
    );
}

/// The same collision frictionless and without artificial viscosity at the contact (plasticity
/// off): the only force between the bodies is the contact penalty. The old contact (a pressure pair term over
/// the kernel support, its work booked into e while the density never saw the other body) drained
/// e below zero and pushed kinetic energy above its start. Now the ledgers show term by term that
/// the work of the interface forces on the motion is what the contact stores (there is no contact
/// heat without viscosity), that the contact holds nothing once the bodies have separated, that e
/// stays ≥ 0 everywhere, and that kinetic + internal energy returns to KE0 within the integrator's
/// error. Viscosity stays on inside the bodies: without it the grid-scale ringing of an inviscid
/// elastic body integrates e and the elastic state apart by the midpoint rule's (ωΔt)³ per step
/// (measured: e = −41 J/kg, −8e-3 of the specific initial kinetic energy, at C = 0.3; −1.9e-3
/// at C = 0.1), a time-integration error that has nothing to do with the interface.
#[test]
fn frictionless_elastic_collision_stores_and_returns_contact_energy() {
    let mut plan = common::plan("tests/fixtures/elastic-collision.toml", &[]);
    plan.contact.as_mut().unwrap().viscosity = false;
    let mut sim = coldspray::sph::Simulation::new(plan);
    let e0 = diagnostics::energy(&sim);
    let ke0 = e0.kinetic_j_per_m;
    let (mut max_stored, mut max_ledger_gap): (f64, f64) = (0.0, 0.0);
    while !sim.finished() {
        sim.step().expect("the collision runs");
        let e = diagnostics::energy(&sim);
        max_stored = max_stored.max(e.contact_j_per_m);
        // Work on the motion = −(stored + heat), to the integrator's error.
        let gap = (e.interface_work_j_per_m + e.contact_j_per_m + e.contact_viscous_heat_j_per_m).abs() / ke0;
        max_ledger_gap = max_ledger_gap.max(gap);
    }
    let e1 = diagnostics::energy(&sim);
    eprintln!(
        "frictionless collision: peak stored {:.3e} KE0, ledger gap {max_ledger_gap:.2e} KE0, final stored {:.2e} KE0, (KE+IE)/KE0 {:.5}, min e {:.3e} J/kg",
        max_stored / ke0,
        e1.contact_j_per_m / ke0,
        (e1.kinetic_j_per_m + e1.internal_j_per_m) / ke0,
        sim.invariants.min_internal_energy_j_per_kg
    );
    assert!(max_stored > 1e-3 * ke0, "the contact stored energy during the impact");
    assert_eq!(e1.contact_viscous_heat_j_per_m, 0.0, "no viscosity, no contact heat");
    assert!(max_ledger_gap < 2e-3, "interface work and stored energy disagree by {max_ledger_gap:e} KE0");
    assert!(e1.contact_j_per_m < 1e-2 * ke0, "contact still holds {:e} KE0 after separation", e1.contact_j_per_m / ke0);
    assert!(
        sim.invariants.min_internal_energy_j_per_kg >= 0.0,
        "e fell to {:e} J/kg",
        sim.invariants.min_internal_energy_j_per_kg
    );
    let closing = (e1.kinetic_j_per_m + e1.internal_j_per_m - ke0).abs() / ke0;
    assert!(closing < 5e-3, "KE + IE differs from KE0 by {closing:e} KE0");
    assert!(sim.invariants.max_kinetic_energy_over_initial <= 1.0 + 1e-3);
}
