//! A splat floated on a viscous cushion at 900 m/s (fixed in `sph::contact`). Artificial viscosity
//! acted on every cross-body pair within the kernel support (2h ≈ 2.6 spacings). Viscosity acts
//! only on approaching pairs, so material sliding along the interface (jetting) felt the
//! approaching half of its pairs and not the receding half: a net lift that floated the splat
//! (seen in Al at 900 m/s; the contact module's header). Cross-body viscosity now acts only on
//! overlapping pairs (r < d_ij, the contact distance of the penalty). Here two blocks approach
//! with their facing rows 1.5 spacings apart (inside the support, outside contact): no cross-body
//! force of any kind may act, so each block keeps its momentum to round-off.

use super::super::common;
use coldspray::sph::Simulation;
use coldspray::sph::plan::Contact;
use coldspray::sph::tensor::Vec2;

#[test]
fn bodies_inside_the_support_but_apart_feel_no_viscosity() {
    let dp = 1e-6;
    let contact = Some(Contact { viscosity: true, cohesive_zone: None });
    let mut plan = common::two_blocks("al_pure", 8, 4, 4, 0, dp, Vec2::new(0.0, -300.0), contact, 1.0);
    // Lift the top block by half a spacing: facing rows 1.5 dp apart, support 2h = 2.6 dp.
    for x in &mut plan.bodies[0].lattice.positions {
        x.y += 0.5 * dp;
    }
    let mut sim = Simulation::new(plan);
    let top = sim.particles.bodies[0].range.clone();
    let momentum = |sim: &Simulation| {
        top.clone().fold(Vec2::zeros(), |acc, i| acc + sim.particles.state.v[i] * sim.particles.m[i])
    };
    let p0 = momentum(&sim);
    for _ in 0..5 {
        sim.step().unwrap();
    }
    assert!(sim.counters.cross_pair_visits > 0, "the facing rows must be cross-body neighbours");
    let dp_top = (momentum(&sim) - p0).norm();
    assert!(dp_top <= 1e-12 * p0.norm(), "the top block's momentum changed by {dp_top:e} of {:e}", p0.norm());
}
