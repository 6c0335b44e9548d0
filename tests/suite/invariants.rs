//! The solver's invariants on the impact they were found broken on: 25 µm Al on AISI 304 at
//! 300 m/s without adhesion (studies/al-steel-restitution.toml), at 10, 14 and 20 cells across.
//!
//! The story: an independent review measured, on the old contact (a pressure pair term over the
//! whole kernel support whose work went into e while the density rate saw same-body pairs only),
//! min e = −8.1e5 / −8.9e5 / −3.1e6 J/kg, kinetic energy 1.13–1.21 KE0 a few ns after contact, and
//! cross-body pressure work of −1.4 to −2.4 KE0 drained from e — while the total budget closed to
//! 2e-3, because any antisymmetric pair scheme closes by construction. The invariants below are
//! what can fail: e ≥ −1e-3 of the specific initial kinetic energy, kinetic energy ≤ KE0 within
//! 1e-3, plastic + viscous work within the energy supplied, stored contact energy ≥ 0. The solver
//! checks them after every step and stops with a diagnosis when one breaks; here they are read
//! back from a completed judged run.

use super::common;
use coldspray::sph::integrate::{MAX_KINETIC_ENERGY_TOLERANCE, MIN_INTERNAL_ENERGY_TOLERANCE};
use coldspray::study::impact::{self, Criteria};

fn al_on_steel(cells: u32, speed: f64) -> coldspray::sph::Simulation {
    let plan = common::plan(
        "studies/al-steel-restitution.toml",
        &[&format!("resolution.particles_per_diameter={cells}"), &format!("particle.velocity_m_per_s={speed}")],
    );
    let criteria = Criteria {
        observe_after_contact_s: 100e-9,
        threshold_spacings: 0.25,
        early_stop: true,
        skip_free_flight: true,
    };
    let (sim, _) = impact::run_with_simulation(plan, &criteria).unwrap_or_else(|e| panic!("{cells} cells: {e}"));
    sim
}

#[test]
fn invariants_hold_for_al_on_steel_at_300_m_per_s_without_adhesion() {
    for cells in [10, 14, 20] {
        let sim = al_on_steel(cells, 300.0);
        let inv = sim.invariants;
        eprintln!("{cells} cells: {inv:?}");
        assert!(
            inv.min_internal_energy_over_initial_specific_kinetic >= -MIN_INTERNAL_ENERGY_TOLERANCE,
            "{cells} cells: min e {:e} J/kg",
            inv.min_internal_energy_j_per_kg
        );
        assert!(inv.max_kinetic_energy_over_initial <= 1.0 + MAX_KINETIC_ENERGY_TOLERANCE, "{cells} cells: {inv:?}");
        assert!(inv.max_dissipation_over_supplied <= 1.0, "{cells} cells: {inv:?}");
        assert!(inv.min_contact_energy_j_per_m >= 0.0, "{cells} cells: {inv:?}");
    }
}
