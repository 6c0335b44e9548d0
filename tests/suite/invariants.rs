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
        judgement: impact::Judgement::ReboundDistance,
        observe_after_contact_s: 100e-9,
        threshold_spacings: 0.25,
        early_stop: true,
        skip_free_flight: true,
        ..Criteria::default()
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

/// Restitution without adhesion converges with resolution. On the old contact it fell 2.6× from
/// 10 to 20 cells (0.281 / 0.135 / 0.109 at 10 / 14 / 20) because the spurious interface work
/// was of the order of KE0 while the rebound energy is 0.01–0.08 KE0. The CI ladder is the three
/// finest levels at 300 m/s, 14 / 20 / 28 cells (the full ladder from 10 cells and 700 m/s are in
/// `reports/al-steel-restitution-*-converge/`; from 10 to 14 cells the restitution still moves up
/// before it settles, so 10 / 14 / 20 shows no order): the differences must shrink (observed
/// order > 0) and the finest level must lie within 5 % of the Richardson estimate.
#[test]
fn restitution_converges_with_resolution() {
    use coldspray::study::{converge, observables};
    let restitution = observables::named("restitution").unwrap();
    let c = converge::run(&[14, 20, 28], 100e-9, &[restitution], &|n| {
        common::plan("studies/al-steel-restitution.toml", &[&format!("resolution.particles_per_diameter={n}")])
    })
    .unwrap();
    let k = 0;
    let e = &c.estimates[k];
    let values: Vec<f64> = c.levels.iter().map(|l| l.values[k]).collect();
    eprintln!(
        "restitution at 14/20/28 cells: {values:?}, order {:?}, estimate {:?} {}",
        e.observed_order, e.richardson, e.note
    );
    let p = e.observed_order.expect("an observed order");
    assert!(p > 0.0, "observed order {p}");
    let est = e.richardson.expect("a Richardson estimate");
    let err = (values[2] - est).abs() / est.abs();
    assert!(err < 0.05, "finest level {:.4} is {:.1} % from the estimate {est:.4}", values[2], 100.0 * err);
    assert!(values.iter().all(|r| *r > 0.0), "every level rebounds: {values:?}");
}

/// The artificial stress acts only where pairs clump, so the restitution at the default
/// resolution (16 cells) does not depend on it: within 10 % between ε = 0.3 and ε = 0 at 700 m/s,
/// where the jetting rim is in tension (on Gray et al.'s form, which acted on 96 % of the
/// particles, ε moved the restitution at 300 m/s by 70 %).
#[test]
fn restitution_is_insensitive_to_the_artificial_stress() {
    let criteria = Criteria {
        judgement: impact::Judgement::ReboundDistance,
        observe_after_contact_s: 100e-9,
        threshold_spacings: 0.25,
        early_stop: true,
        skip_free_flight: true,
        ..Criteria::default()
    };
    let restitution = |eps: &str| {
        let plan = common::plan(
            "studies/al-steel-restitution.toml",
            &["particle.velocity_m_per_s=700", &format!("artificial_stress.epsilon={eps}")],
        );
        impact::run(plan, &criteria).unwrap().restitution
    };
    let (with, without) = (restitution("0.3"), restitution("0"));
    eprintln!("restitution at 700 m/s, 16 cells: {with:.4} with ε = 0.3, {without:.4} without");
    assert!((with - without).abs() < 0.1 * without, "ε = 0.3: {with}, ε = 0: {without}");
}
