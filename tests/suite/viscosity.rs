//! Balsara's switch on the artificial viscosity (`terms::artificial_viscosity`): off in shear, on
//! in compression. An elastic aluminium block is given an affine velocity field, which the
//! corrected velocity gradient reproduces exactly, and the viscous dissipation of one step is
//! compared with and without the switch.

use super::common;
use coldspray::scene::geometry;
use coldspray::sph::Simulation;
use coldspray::sph::plan::{BodyPlan, Geometry};
use coldspray::sph::tensor::Vec2;

/// Viscous dissipation (J/m) of one step of a 16 × 16 block whose velocity is `field` of the
/// position relative to the block's centre, and the block's h (m) and mean sound speed (m/s).
fn one_step_dissipation(balsara: bool, field: impl Fn(Vec2) -> Vec2) -> (f64, f64, f64) {
    let (dp, n) = (1e-6, 16usize);
    let half = 0.5 * n as f64 * dp;
    let lattice = geometry::rectangle(Vec2::new(-half, -half), n, n, dp, 0);
    let body = BodyPlan::new("block", common::material("al_pure", true), dp, lattice, Vec2::zeros(), 293.0);
    let mut plan = common::single_body_plan("switch", Geometry::PlaneStrain, body, 1.3 * dp, 1.0);
    plan.artificial_viscosity.as_mut().expect("the suite's plans carry viscosity").balsara = balsara;
    let mut sim = Simulation::new(plan);
    for (x, v) in sim.particles.state.x.iter().zip(sim.particles.state.v.iter_mut()) {
        *v = field(*x);
    }
    let c = sim.particles.c.iter().sum::<f64>() / sim.particles.len() as f64;
    sim.step().expect("one step");
    (sim.ledger.viscous_dissipation_j_per_m, sim.kernel.h, c)
}

#[test]
fn balsaras_switch_turns_the_viscosity_off_in_shear_and_keeps_it_in_compression() {
    // Simple shear, v = (γ y, 0): ∇·v = 0 and |∇×v| = γ, so f = 0 and no pair dissipates.
    let gamma = 1e7;
    let shear = |x: Vec2| Vec2::new(gamma * x.y, 0.0);
    let (plain, _, _) = one_step_dissipation(false, shear);
    let (switched, _, _) = one_step_dissipation(true, shear);
    assert!(plain > 0.0, "shear must dissipate without the switch (the approaching half of the pairs)");
    assert!(switched.abs() < 1e-9 * plain, "shear dissipates {switched:e} J/m with the switch, {plain:e} without");
    // Uniform compression, v = −ε̇ x: ∇·v = −2ε̇, ∇×v = 0, so every particle has the same
    // f = 2ε̇ / (2ε̇ + 10⁻⁴ c/h) and the dissipation is f times Monaghan's.
    let rate = 1e7;
    let squeeze = |x: Vec2| -x * rate;
    let (plain, h, c) = one_step_dissipation(false, squeeze);
    let (switched, _, _) = one_step_dissipation(true, squeeze);
    let f = 2.0 * rate / (2.0 * rate + 1e-4 * c / h);
    assert!(plain > 0.0, "compression must dissipate");
    assert!(
        (switched / plain - f).abs() < 1e-3,
        "compression: dissipation ratio {:.5} with the switch, expected f = {f:.5}",
        switched / plain
    );
}
